"""Quasi-steady compressible flow through a restriction (valves, prechamber throat), MODEL.md 3.

Isentropic nozzle from upstream stagnation state (p0, T0) to the downstream static pressure pT
[Heywood 1988, App. C; Benson & Whitehouse 1979]:

    ṁ = C_D A p0 / √(R T0) · (pT/p0)^(1/γ) · √{ 2γ/(γ−1) · [1 − (pT/p0)^((γ−1)/γ)] }

choked (pT/p0 replaced by the critical ratio (2/(γ+1))^(γ/(γ−1))) when pT/p0 is below it.  Reverse flow
uses the same law with the roles exchanged, so the upstream state is always the one carried across.

Near pT/p0 = 1 the law has an infinite slope dṁ/dΔp, which makes any explicit integrator chatter when two
volumes equalise.  Below a small pressure difference Δp < ε p0 (``linear_fraction`` ε, e.g. 0.01) the flow
is therefore taken linear in Δp, matching the isentropic value at Δp = ε p0 (a laminar-like blend; a
numerical regularisation, not physics — it changes the flow only where it is tiny).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from numba import njit


@dataclass(frozen=True)
class ThroatParams:
    """Prechamber throat (``throat:`` section); hole size and count are in ``engine:`` (Table 1)."""

    discharge_coefficient: float = field(default=0.8, metadata={"gt": 0.0, "max": 1.0})  # MODEL.md 3 [A]
    # turbulent exchange [A]: besides the net (pressure-driven) flow, equal and opposite flows of this
    # fraction of the prechamber's gas mass per degree swap gas and fuel between the chambers, each carrying
    # what its chamber holds (the jet's and the swirl's mixing across the throat, which a single-zone model
    # with one net flow lacks); from the start of combustion to EVO only. 0 = net flow only.
    exchange_per_deg: float = field(default=0.0, metadata={"min": 0.0, "max": 0.2})


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def nozzle_flux(pr, gamma):
    """Dimensionless flux Ψ(pr, γ) = ṁ √(R T0) / (C_D A p0) for pressure ratio pr = pT/p0 in (0, 1].

    Ψ = pr^(1/γ) √(2γ/(γ−1) (1 − pr^((γ−1)/γ))); choked (Ψ constant) when pr^((γ−1)/γ) ≤ 2/(γ+1).
    """
    if pr >= 1.0:
        return 0.0
    c = 2.0 * gamma / (gamma - 1.0)
    bc = 2.0 / (gamma + 1.0)            # critical value of pr^((γ−1)/γ)
    if pr > 0.0:
        a = math.exp(math.log(pr) / gamma)  # pr^(1/γ)
        b = pr / a                          # pr^((γ−1)/γ)
        if b > bc:
            return a * math.sqrt(c * (1.0 - b))
    ac = bc ** (1.0 / (gamma - 1.0))        # critical pr^(1/γ)
    return ac * math.sqrt(c * (1.0 - bc))


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def nozzle_mass_flow(cd_area, p_up, t_up, r_up, gamma, p_down):
    """Isentropic mass flow [kg/s] ≥ 0 from (p_up, t_up) to p_down ≤ p_up, choked when appropriate."""
    if cd_area <= 0.0 or p_down >= p_up:
        return 0.0
    return cd_area * p_up / math.sqrt(r_up * t_up) * nozzle_flux(p_down / p_up, gamma)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def restriction_flow(cd_area, pa, ta, ra, ga, pb, tb, rb, gb, linear_fraction):
    """Signed mass flow a → b [kg/s] through a restriction of effective area C_D A between two states.

    Positive when pa > pb (upstream state a carried), negative for reverse flow (upstream b).  For
    |pa − pb| < linear_fraction · max(pa, pb) the flow is linear in Δp (see module docstring).
    """
    if cd_area <= 0.0:
        return 0.0
    if pa >= pb:
        sign = 1.0
        pu, tu, ru, gu, pd = pa, ta, ra, ga, pb
    else:
        sign = -1.0
        pu, tu, ru, gu, pd = pb, tb, rb, gb, pa
    dp = pu - pd
    dp_lin = linear_fraction * pu
    if dp < dp_lin:
        m_lin = cd_area * pu / math.sqrt(ru * tu) * nozzle_flux(1.0 - linear_fraction, gu)
        return sign * m_lin * dp / dp_lin
    return sign * cd_area * pu / math.sqrt(ru * tu) * nozzle_flux(pd / pu, gu)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def linear_conductance(cd_area, p_up, t_up, r_up, gamma, linear_fraction):
    """Largest slope dṁ/dΔp [kg/(s Pa)] of ``restriction_flow`` (its linear region): a stiffness bound."""
    if cd_area <= 0.0:
        return 0.0
    m_lin = cd_area * p_up / math.sqrt(r_up * t_up) * nozzle_flux(1.0 - linear_fraction, gamma)
    return m_lin / (linear_fraction * p_up)
