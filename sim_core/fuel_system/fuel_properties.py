"""Diesel fuel properties versus pressure for the injection-line model (``fuel_line``).

Equation of state: Murnaghan's, i.e. a tangent bulk modulus rising linearly with pressure,

    K(p) = K0 + K' p,      ρ(p) = ρ0 (1 + K' p / K0)^(1/K'),      p(ρ) = K0/K' ((ρ/ρ0)^K' − 1),

so that dρ/dp = ρ/K exactly, and the sound speed a(p) = sqrt(K(p)/ρ(p)).  Viscosity by Barus,
ν(p) = ν0 exp(α p).  The constants (``fuel_line`` section of config/engine.yaml) are assumed values inside
the range published for diesel fuel at ~40 °C: ρ0 ≈ 820–840 kg/m³, K0 ≈ 1.4–1.8 GPa, K' ≈ 5–11,
ν0 ≈ 2.5–3.5 mm²/s, α ≈ 10–25 GPa⁻¹.

Below the vapour pressure the liquid cannot take tension: ``pressure`` returns p_vap for ρ < ρ(p_vap) (the
missing mass is a vapour cavity in the volume; the mass stays the state, so conservation is unaffected).

Property vector (indices F_*): ρ0, K0, K', p_vap, ν0, α.
"""
from __future__ import annotations

import math

from numba import njit

F_RHO0, F_K0, F_KP, F_PVAP, F_NU0, F_ALPHA = range(6)
NFUEL = 6


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def density(F, p):
    """ρ(p) [kg/m³] (Murnaghan); p is clamped at the vapour pressure."""
    if p < F[F_PVAP]:
        p = F[F_PVAP]
    return F[F_RHO0] * (1.0 + F[F_KP] * p / F[F_K0]) ** (1.0 / F[F_KP])


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _power(x, e):
    """x**e, by repeated squaring when e is a small whole number (K' = 7: no transcendental call)."""
    n = int(e)
    if n == e and 0 < n < 32:
        r = 1.0
        b = x
        while n > 0:
            if n & 1:
                r *= b
            b *= b
            n >>= 1
        return r
    return x ** e


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def pressure(F, rho):
    """p(ρ) [Pa], the inverse of ``density``, floored at the vapour pressure (cavitation)."""
    p = F[F_K0] / F[F_KP] * (_power(rho / F[F_RHO0], F[F_KP]) - 1.0)
    if p < F[F_PVAP]:
        return F[F_PVAP]
    return p


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def bulk_modulus(F, p):
    """Tangent bulk modulus K = ρ dp/dρ [Pa]."""
    if p < F[F_PVAP]:
        p = F[F_PVAP]
    return F[F_K0] + F[F_KP] * p


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def sound_speed(F, p):
    """a = sqrt(K/ρ) [m/s]."""
    return math.sqrt(bulk_modulus(F, p) / density(F, p))


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def viscosity(F, p):
    """Kinematic viscosity ν(p) = ν0 exp(α p) [m²/s] (Barus)."""
    if p < 0.0:
        p = 0.0
    return F[F_NU0] * math.exp(F[F_ALPHA] * p)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def volume_state(F, mass, volume):
    """(p, ρ_liquid, a²) of a volume holding ``mass``: ρ = m/V and p(ρ), or, below the vapour pressure,
    p_vap with the liquid at ρ(p_vap) (the rest a cavity); a² = K/ρ.  One equation-of-state call."""
    rho = mass / volume
    p = pressure(F, rho)
    if p <= F[F_PVAP]:
        rho = density(F, p)
    return p, rho, bulk_modulus(F, p) / rho


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def orifice_flow(cda, p_a, p_b, rho_a, rho_b, dp_lin):
    """Mass flow [kg/s] a → b through an orifice of effective area C_d·A [m²] (Bernoulli, upstream density):
    ṁ = C_d A sqrt(2 ρ_up |Δp|) sign(Δp), linear in Δp below ``dp_lin`` (continuous there), so that the
    conductance stays finite at Δp → 0.  Returns (ṁ, dṁ/dΔp)."""
    dp = p_a - p_b
    if cda <= 0.0:
        return 0.0, 0.0
    rho = rho_a if dp >= 0.0 else rho_b
    adp = abs(dp)
    if adp < dp_lin:
        g = cda * math.sqrt(2.0 * rho * dp_lin) / dp_lin
        return g * dp, g
    m = cda * math.sqrt(2.0 * rho * adp)
    return (m if dp >= 0.0 else -m), 0.5 * m / adp


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def implicit_flux(f, g, dt, c_a, c_b):
    """Linearised backward-Euler form of an explicit orifice flux f between two liquid volumes:
    f / (1 + dt g (c_a + c_b)), g = dṁ/dΔp, c = dp/dm = a²/V of each volume (0 for a reservoir).  The same
    flux leaves one volume and enters the other (conservative); the pressure equalisation through the
    orifice is stable for any step (the small, stiff volumes of the pump chamber and the nozzle)."""
    return f / (1.0 + dt * g * (c_a + c_b))
