"""Wall heat transfer, Annand (1963) correlation per chamber and surface (paper Eq. 4).

    dQ_L/dt = Σ_k F_k [ a (λ_g/D) Re^b (T_g − T_w,k) + c (T_g⁴ − T_w,k⁴) ]

Re = ρ S̄_p D / μ with S̄_p the mean piston speed and D the characteristic length (bore for the main chamber,
prechamber diameter for the prechamber), μ = 3.3e-7 T^0.7 and λ_g = μ c_p / 0.7 (MODEL.md 2).  Surfaces
[paper]: main chamber liner πDx at T_w, piston crown πD²/4 at T_w + 50 K, head πD²/4 at T_w + 100 K;
prechamber sphere π D_p² at T_w + 100 K.  The radiation constant c applies only during combustion and
expansion (from the first burned fuel of the cycle until exhaust-valve opening), zero otherwise [Annand].
Positive Q means the gas loses heat.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from numba import njit

from sim_core.properties.thermo import conductivity, viscosity

POS = {"gt": 0.0}
_LN_MU0 = math.log(3.3e-7)  # μ = 3.3e-7 T^0.7 (thermo.viscosity)
_MU_EXP = 0.7


@dataclass(frozen=True)
class HeatTransferParams:
    """Annand constants and wall temperatures (``heat_transfer:`` section)."""

    a_main: float = field(metadata=POS)
    a_pre: float = field(metadata=POS)
    b: float = field(default=0.7, metadata={"gt": 0.0, "max": 1.0})
    c_radiation: float = field(default=3.3e-8, metadata={"min": 0.0})  # W/(m² K⁴)
    liner_t_k: float = field(default=420.0, metadata={"gt": 250.0, "max": 800.0})
    piston_dt_k: float = field(default=50.0)   # paper: piston crown at T_w + 50 K
    head_dt_k: float = field(default=100.0)    # paper: head at T_w + 100 K
    pre_dt_k: float = field(default=100.0)     # paper: prechamber wall at T_w + 100 K


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def annand_coefficient(rho, t_gas, cp_mass, piston_speed_mean, length, a, b):
    """Convective coefficient a (λ/D) Re^b [W/(m² K)], Re = ρ S̄_p D / μ(T), λ = μ c_p / 0.7.

    Evaluated in the equivalent closed form a c_p/(0.7 D) μ^(1−b) (ρ S̄_p D)^b (one exp, two logs).
    """
    g = rho * piston_speed_mean * length
    if g <= 0.0:
        return 0.0
    ln_mu = _LN_MU0 + _MU_EXP * math.log(t_gas)
    return a * cp_mass / (0.7 * length) * math.exp((1.0 - b) * ln_mu + b * math.log(g))


def annand_coefficient_reference(rho, t_gas, cp_mass, piston_speed_mean, length, a, b):
    """Plain-Python form a (λ/D) Re^b with thermo.viscosity / thermo.conductivity (for tests)."""
    mu = viscosity(t_gas)
    lam = conductivity(t_gas, cp_mass)
    return a * lam / length * (rho * piston_speed_mean * length / mu) ** b


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def surface_heat_rate(h_conv, c_rad, t_gas, area, t_wall):
    """Heat rate [W] from gas to one surface: area [h (T_g − T_w) + c (T_g⁴ − T_w⁴)]."""
    t2 = t_gas * t_gas
    w2 = t_wall * t_wall
    return area * (h_conv * (t_gas - t_wall) + c_rad * (t2 * t2 - w2 * w2))
