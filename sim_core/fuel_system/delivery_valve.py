"""Delivery valve with retraction collar (constant-volume unloading valve) between pump chamber and line.

Valve of mass m_v on a spring (preload F_0, rate k), pressed up by the pump-chamber pressure and down by the
delivery-chamber (line-side) pressure on the guide area A_v, viscously damped (c):

    m_v ÿ = (p_pc − p_dc) A_v − F_0 − k y − c ẏ,      0 ≤ y ≤ y_max (seat and lift stop: inelastic)

The retraction collar seals in its guide for y < y_r: fuel passes only for y > y_r, through
C_d π d_v (y − y_r) (capped at the holder passage area).  While the valve moves, its collar displaces A_v
dy out of the delivery chamber into the pump chamber, so closing from y_r to the seat *retracts* the volume
A_v y_r from the sealed line and lowers its residual pressure by ≈ K A_v y_r / V_line.  Integration:
semi-implicit Euler per line step (velocity from the new force, then position), stops applied after.
"""
from __future__ import annotations

import math

from numba import njit


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def valve_step(y, v, p_up, p_dn, dt, a_guide, mass, preload, rate, damping, y_max):
    """One step of the valve's motion; returns the new (y, ẏ)."""
    force = (p_up - p_dn) * a_guide - preload - rate * y
    if y <= 0.0 and force <= 0.0 and v <= 0.0:
        return 0.0, 0.0
    # damping implicit in the velocity (stable for any dt)
    v = (v + dt * force / mass) / (1.0 + dt * damping / mass)
    y = y + dt * v
    if y <= 0.0:
        return 0.0, 0.0
    if y >= y_max:
        return y_max, 0.0
    return y, v


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def valve_flow_area(y, y_retract, d_valve, cd, a_passage):
    """Effective flow area C_d A [m²] past the valve at lift y (zero while the collar seals, y ≤ y_r)."""
    if y <= y_retract:
        return 0.0
    a = math.pi * d_valve * (y - y_retract)
    if a > a_passage:
        a = a_passage
    return cd * a
