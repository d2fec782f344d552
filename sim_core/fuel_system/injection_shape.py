"""Injection rate shape as integrated by the cylinder (numba kernel); the same half-sine as
``sim_core.fuel_system.fuel_pump.injection_rate`` / ``injected_mass`` (the pump's Python reference functions).

Shape [A]: a half-sine over the injection duration d starting at the needle opening φ_s (cylinder angle):

    dm/dφ = M π/(2d) · sin(π (φ − φ_s)/d)   for φ_s ≤ φ ≤ φ_s + d, 0 otherwise,

so that ∫ dm/dφ dφ = M exactly, and the cumulative injected mass is M (1 − cos(π (φ − φ_s)/d))/2.  The
cylinder integrates the cumulative form, so a command's mass is delivered exactly whatever the step size.
"""
from __future__ import annotations

import math

from numba import njit


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def injected_fraction(phi_since_start_deg, duration_deg):
    """Fraction of the command's mass injected φ − φ_s degrees after needle opening (0 … 1)."""
    if phi_since_start_deg <= 0.0:
        return 0.0
    if phi_since_start_deg >= duration_deg:
        return 1.0
    return 0.5 * (1.0 - math.cos(math.pi * phi_since_start_deg / duration_deg))

