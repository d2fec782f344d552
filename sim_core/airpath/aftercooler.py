"""Water aftercooler between the compressor and the intake manifold (quasi-steady, no volume of its own)."""
from __future__ import annotations

from dataclasses import dataclass, field

from numba import njit


@dataclass(frozen=True)
class AftercoolerParams:
    """Effectiveness epsilon, coolant temperature and the pressure drop at a reference flow."""

    effectiveness: float = field(metadata={"min": 0.0, "max": 1.0})
    coolant_t_k: float = field(metadata={"gt": 0.0})
    pressure_drop_ref_pa: float = field(metadata={"min": 0.0})
    mass_flow_ref_kg_s: float = field(metadata={"gt": 0.0})


@njit(cache=True)
def outlet_temperature(t_in, effectiveness, t_coolant):
    """Effectiveness model [L, e.g. Watson & Janota 1982]: T_out = T_in - eps (T_in - T_coolant)."""
    return t_in - effectiveness * (t_in - t_coolant)


@njit(cache=True)
def pressure_drop(mdot, dp_ref, mdot_ref):
    """Turbulent-flow pressure drop, dp = dp_ref (mdot / mdot_ref)^2 (density changes neglected)."""
    r = mdot / mdot_ref
    return dp_ref * r * r
