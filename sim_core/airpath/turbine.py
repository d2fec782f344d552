"""Radial turbine as an equivalent nozzle with a blade-speed-ratio efficiency."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from numba import njit


@dataclass(frozen=True)
class TurbineParams:
    """Equivalent nozzle (effective area C_d A) and the efficiency parabola in the blade speed ratio."""

    effective_area_m2: float = field(metadata={"gt": 0.0})
    wheel_diameter_m: float = field(metadata={"gt": 0.0})
    eta_max: float = field(metadata={"gt": 0.0, "max": 1.0})
    bsr_opt: float = field(metadata={"gt": 0.0})
    eta_min: float = field(metadata={"min": 0.0, "max": 1.0})


@njit(cache=True)
def nozzle_flow(p_in, t_in, r_gas, gamma, p_out, area):
    """Quasi-steady isentropic nozzle mass flow [kg/s] (Benson & Whitehouse; MODEL.md 3), choked below the
    critical pressure ratio; zero when p_out >= p_in (no reverse flow from the ambient)."""
    if p_in <= p_out:
        return 0.0
    pr = p_out / p_in
    pr_crit = (2.0 / (gamma + 1.0)) ** (gamma / (gamma - 1.0))
    if pr < pr_crit:
        pr = pr_crit
    psi = math.sqrt(2.0 * gamma / (gamma - 1.0) * (pr ** (2.0 / gamma) - pr ** ((gamma + 1.0) / gamma)))
    return area * p_in / math.sqrt(r_gas * t_in) * psi


@njit(cache=True)
def turbine_efficiency(bsr, eta_max, bsr_opt, eta_min):
    """eta_t = eta_max [2 (BSR/BSR_opt) - (BSR/BSR_opt)^2] (maximum eta_max at BSR_opt), floored at eta_min."""
    x = bsr / bsr_opt
    eta = eta_max * (2.0 * x - x * x)
    return eta if eta > eta_min else eta_min


@njit(cache=True)
def isentropic_drop(t_in, cp, gamma, p_in, p_out):
    """Isentropic enthalpy drop cp T_in [1 - (p_out/p_in)^((gamma-1)/gamma)] [J/kg] (0 if p_out >= p_in)."""
    if p_in <= p_out:
        return 0.0
    return cp * t_in * (1.0 - (p_out / p_in) ** ((gamma - 1.0) / gamma))
