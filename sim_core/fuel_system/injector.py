"""Pintle injector: needle mass–spring–damper, nozzle pressure chamber, sac, pintle hole into the prechamber.

* Needle (mass m_n, spring preload F_0 and rate k, viscous damping c) between its seat and the lift stop:

      m_n ẍ = p_ch (A_g − A_s) + p_sac A_s − F_0 − k x − c ẋ,      0 ≤ x ≤ x_max

  A_g the guide area, A_s the seat area, p_ch the nozzle (pressure-chamber) pressure.  F_0 is set from the
  nozzle opening pressure p_op measured against atmospheric back pressure, F_0 = p_op (A_g − A_s) + p_atm A_s,
  so a closed needle lifts only when p_ch (A_g − A_s) + p_sac A_s > F_0 (p_sac = back pressure when closed).
* Nozzle chamber: volume V_ch + (A_g − A_s) x, mass the state (the pipe's right end volume).
* Seat passage C_d,s π d_s x and the pintle hole C_d,h A_h in series through the sac; the sac volume V_sac
  is small, so its pressure is quasi-steady: equal mass flow through both restrictions,
  p_sac = p_b + (p_ch − p_b) A_1²/(A_1² + A_2²) (A_1, A_2 the effective areas), flow into the sac through
  the seat at that p_sac.  The sac's mass follows ρ(p_sac) V_sac; what it does not keep leaves through the
  hole into the prechamber (at its instantaneous pressure p_b), so the injector's mass closes exactly; after
  the needle seats, the sac decompresses to p_b through the hole (the small post-injection dribble).
"""
from __future__ import annotations

import math

from numba import njit

from sim_core.fuel_system.fuel_properties import density, implicit_flux, orifice_flow
from sim_core.fuel_system.spring_mass import stop_limited_step

P_ATM_PA = 1.01325e5


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def needle_preload(p_open, a_guide, a_seat):
    """Spring preload F_0 [N] of the needle for the opening pressure p_op at atmospheric back pressure."""
    return p_open * (a_guide - a_seat) + P_ATM_PA * a_seat


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def needle_step(x, v, p_ch, p_sac, dt, a_guide, a_seat, mass, preload, rate, damping, x_max):
    """One step of the needle's motion (``spring_mass.stop_limited_step``); returns the new (x, ẋ)."""
    force = p_ch * (a_guide - a_seat) + p_sac * a_seat - preload - rate * x
    return stop_limited_step(x, v, force, dt, mass, damping, x_max)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def nozzle_flow(F, x, p_ch, rho_ch, p_b, m_sac, v_sac, cd_seat, d_seat, cda_hole, dp_lin, dt, c_ch):
    """Flow over dt through seat and hole: returns (sac pressure, mass in through the seat, mass out of
    the hole into the prechamber, new sac mass).  in − out = Δ(sac mass) exactly.  c_ch = a²/V of the
    nozzle chamber (implicit limiter of the seat flux), rho_ch its liquid density."""
    a1 = cd_seat * math.pi * d_seat * x
    a2 = cda_hole
    if x > 0.0 and p_ch > p_b:
        r = a1 * a1 / (a1 * a1 + a2 * a2)
        p_sac = p_b + (p_ch - p_b) * r
        f_in, g = orifice_flow(a1, p_ch, p_sac, rho_ch, rho_ch, dp_lin)     # flow from the chamber (upstream)
        f_in = implicit_flux(f_in, g * (1.0 - r), dt, c_ch, 0.0)
        if f_in < 0.0:
            f_in = 0.0
    else:
        p_sac = p_b
        f_in = 0.0
    m_in = f_in * dt
    target = density(F, p_sac) * v_sac
    m_out = m_sac + m_in - target
    if m_out < 0.0:           # sac filling up (needle just lifted): nothing leaves yet
        m_out = 0.0
        target = m_sac + m_in
    return p_sac, m_in, m_out, target
