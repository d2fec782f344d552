"""A spring-loaded moving part between its seat and a lift stop: the delivery valve and the injector needle.

    m ÿ = F(y) − c ẏ,      0 ≤ y ≤ y_max (seat and stop inelastic)

with F the net force of pressures, preload and spring rate at the present lift (the caller's). Semi-implicit
Euler per step: the velocity from the new force with the damping implicit (stable for any dt), then the
position; a part on its seat with no force lifting it stays there.
"""
from __future__ import annotations

from numba import njit


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def stop_limited_step(y, v, force, dt, mass, damping, y_max):
    """One step of the motion under ``force`` [N]; returns the new (y, ẏ)."""
    if y <= 0.0 and force <= 0.0 and v <= 0.0:
        return 0.0, 0.0
    v = (v + dt * force / mass) / (1.0 + dt * damping / mass)
    y = y + dt * v
    if y <= 0.0:
        return 0.0, 0.0
    if y >= y_max:
        return y_max, 0.0
    return y, v
