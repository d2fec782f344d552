"""Fuel preparation and burning, Whitehouse–Way per chamber (paper Eqs. 1–2) and Hiroyasu SMD (Eq. 3).

Whitehouse & Way (1969/1971; Benson & Whitehouse 1979), applied separately to main chamber and prechamber:

    preparation  P = K1 · Mi^(1−x) · Mu^x · pO2^m                      [kg/°CA]   (Eq. 1)
    reaction     R = K2 · pO2 / (N √T) · exp(−act/T) · ∫(P − R) dθ       [kg/°CA]   (Eq. 2)

Mi is the fuel that has entered the chamber this cycle, Mu the part not yet prepared (liquid pool),
∫(P − R)dθ the prepared, unburned pool, pO2 the O2 partial pressure [bar], N [rpm], T [K].  R is the burn
rate.  Over one integration step with Mi, pO2, T held fixed both laws are integrated exactly, which keeps
the pools non-negative for any step size:

    Mu(θ+h)^(1−x) = Mu^(1−x) − (1−x) K1 Mi^(1−x) pO2^m h          (preparation, finite-time depletion)
    burned = prepared · (1 − exp(−k h)),  k = K2 pO2/(N √T) e^(−act/T)  (first-order reaction)

The preparation constant follows the spray (paper): K1 = K1_ref (SMD_ref/SMD)², SMD by Hiroyasu [Eq. 3]
SMD [µm] = 25.1 Δp[MPa]^−0.135 ρ_g[kg/m³]^0.12 V_tot[mm³/stroke]^0.131, evaluated per cylinder per cycle at
the start of injection (ρ_g the prechamber gas density there, Δp the pump's mean nozzle pressure drop).

Injection enters the prechamber's liquid pool (the injection rate vs crank angle comes from the pump's
command through ``sim_core.fuel_system.injection_shape.injected_fraction``: the cumulative injected fraction
of the command's mass is the only interface between the injection system and this preparation law; Mi of
the prechamber grows with it).  Unburned fuel (both pools) is carried through the throat with the gas, in
proportion to what the upstream chamber holds: a throat flow dm out of a chamber of gas mass M takes the
fraction dm/M of that chamber's liquid and prepared pools (no multiplier).  The burning prechamber's
pressure rise is what pushes its gas and fuel into the main chamber; there the same two laws act with the
main chamber's constants, Mi of the main chamber being the fuel that has arrived through the throat.

Both laws act only in the closed part of the cycle (IVC < φ < EVO, kernel._combustion).  The fuel still
unburned at EVO leaves with the exhaust: the kernel empties both chambers' pools at EVO into the record
field ``fuel_unburned_exhausted_kg`` (its chemical energy and availability leave with the exhaust gas), so
nothing is carried into the next cycle.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from numba import njit

POS = {"gt": 0.0}


@dataclass(frozen=True)
class CombustionParams:
    """Whitehouse–Way constants per chamber and the SMD reference (``combustion:`` section)."""

    pre_k1_ref: float = field(metadata=POS)        # 1/(°CA bar^m)
    pre_k2: float = field(metadata=POS)            # rpm K^0.5 / (bar °CA)
    pre_activation_t_k: float = field(metadata=POS)
    main_k1_ref: float = field(metadata=POS)
    main_k2: float = field(metadata=POS)
    main_activation_t_k: float = field(metadata=POS)
    exponent_x: float = field(default=0.5, metadata={"gt": 0.0, "max": 0.99})
    exponent_m: float = field(default=0.4, metadata={"min": 0.0, "max": 2.0})
    smd_ref_um: float = field(default=40.0, metadata=POS)
    fuel_density_kg_m3: float = field(default=830.0, metadata=POS)  # for V_tot (same as the pump model)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def hiroyasu_smd_um(dp_mpa, rho_gas, volume_mm3):
    """Sauter mean diameter [µm], Hiroyasu (paper Eq. 3): 25.1 Δp^−0.135 ρ_g^0.12 V^0.131."""
    return 25.1 * dp_mpa ** -0.135 * rho_gas ** 0.12 * volume_mm3 ** 0.131


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def k1_scale(smd_um, smd_ref_um):
    """K1 / K1_ref = (SMD_ref / SMD)² (paper: the preparation rate scales with droplet surface per mass)."""
    return (smd_ref_um / smd_um) ** 2


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def prepare_step(mu, mi, po2_bar, k1, x, m, h_deg):
    """Fuel prepared [kg] in a step of h_deg °CA by Eq. 1 integrated exactly at fixed Mi and pO2 (≤ Mu)."""
    if mu <= 0.0 or po2_bar <= 0.0 or k1 <= 0.0:
        return 0.0
    if mi < mu:
        mi = mu
    c = k1 * mi ** (1.0 - x) * po2_bar ** m
    e = 1.0 - x
    base = mu ** e - e * c * h_deg
    if base <= 0.0:
        return mu
    return mu - base ** (1.0 / e)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def reaction_rate_constant(po2_bar, n_rpm, t_k, k2, act_t_k):
    """k = K2 pO2 / (N √T) exp(−act/T) [1/°CA], so that R = k · prepared pool (Eq. 2)."""
    if po2_bar <= 0.0:
        return 0.0
    return k2 * po2_bar / (n_rpm * math.sqrt(t_k)) * math.exp(-act_t_k / t_k)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def react_step(prepared, k_per_deg, h_deg):
    """Fuel burned [kg] in h_deg °CA from a prepared pool decaying at rate k (Eq. 2 integrated exactly)."""
    if prepared <= 0.0 or k_per_deg <= 0.0:
        return 0.0
    return prepared * -math.expm1(-k_per_deg * h_deg)
