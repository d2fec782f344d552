"""Delivery valve with retraction collar (constant-volume unloading valve) between pump chamber and line.

Valve of mass m_v on a spring (preload F_0, rate k), pressed up by the pump-chamber pressure and down by the
delivery-chamber (line-side) pressure on the guide area A_v, viscously damped (c):

    m_v ÿ = (p_pc − p_dc) A_v − F_0 − k y − c ẏ,      0 ≤ y ≤ y_max (seat and lift stop: inelastic)

The retraction collar seals in its guide for y < y_r: fuel passes only for y > y_r, through
C_d π d_v (y − y_r) (capped at the holder passage area).  While the valve moves, its collar displaces A_v
dy out of the delivery chamber into the pump chamber, so closing from y_r to the seat *retracts* the volume
A_v y_r from the sealed line and lowers its residual pressure by ≈ K A_v y_r / V_line.  Integration:
semi-implicit Euler per line step (sim_core.fuel_system.spring_mass), stops applied after.
"""
from __future__ import annotations

import math

from numba import njit

from sim_core.fuel_system.spring_mass import stop_limited_step


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def valve_step(y, v, p_up, p_dn, dt, a_guide, mass, preload, rate, damping, y_max):
    """One step of the valve's motion (``spring_mass.stop_limited_step``); returns the new (y, ẏ)."""
    return stop_limited_step(y, v, (p_up - p_dn) * a_guide - preload - rate * y, dt, mass, damping, y_max)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def valve_flow_area(y, y_retract, d_valve, cd, a_passage):
    """Effective flow area C_d A [m²] past the valve at lift y (zero while the collar seals, y ≤ y_r)."""
    if y <= y_retract:
        return 0.0
    a = math.pi * d_valve * (y - y_retract)
    if a > a_passage:
        a = a_passage
    return cd * a
