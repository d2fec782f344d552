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
def implicit_orifice_flow(cda, p_a, p_b, rho_a, rho_b, dp_lin, dt, c_a, c_b):
    """Backward-Euler mass flow [kg/s] a → b over dt through C_d·A between two liquid volumes of compliance
    c = dp/dm = a²/V (0 for a reservoir): the flow of ``orifice_flow`` at the end-of-step pressure
    difference Δp₁, which the flow itself sets, Δp₁ = Δp₀ − dt (c_a + c_b) ṁ(Δp₁).  With ṁ = k sqrt(Δp)
    (k = C_d A sqrt(2ρ_up)) that is a quadratic in sqrt(Δp₁), solved in closed form; below ``dp_lin`` the law
    is linear and so is the solution.  Unlike the tangent linearisation ``implicit_flux``, whose Δp₁ tends to
    −Δp₀ once dt (c_a + c_b) dṁ/dΔp ≫ 1 (a sawtooth about the equilibrium, e.g. a pump chamber at its vapour
    pressure while its wide-open port faces a 2 bar gallery), this keeps the sign of Δp₀ and tends to the
    quasi-steady flow: the pump chamber and the port of a few mm² have a time constant of a few µs against
    the pipe's Courant step of ≈ 20 µs."""
    dp0 = p_a - p_b
    if cda <= 0.0 or dp0 == 0.0:
        return 0.0
    rho = rho_a if dp0 > 0.0 else rho_b
    k = cda * math.sqrt(2.0 * rho)
    x = dt * (c_a + c_b)
    if x <= 0.0:
        f, _ = orifice_flow(cda, p_a, p_b, rho_a, rho_b, dp_lin)
        return f
    a0 = abs(dp0)
    g_lin = k / math.sqrt(dp_lin)                 # the linear law's conductance, continuous at dp_lin
    if a0 <= dp_lin * (1.0 + x * g_lin):          # the end-of-step Δp is in the linear part
        f = g_lin * a0 / (1.0 + x * g_lin)
    else:                                         # s = sqrt(Δp₁):  s² + x k s − Δp₀ = 0
        xk = x * k
        f = k * 2.0 * a0 / (xk + math.sqrt(xk * xk + 4.0 * a0))
    return f if dp0 > 0.0 else -f


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def reservoir_orifice_flow(F, cda, mass, volume, p0, rho0, c0, p_res, rho_res, dp_lin, dt):
    """Backward-Euler mass flow [kg/s] out of a liquid volume (``mass`` at ``volume``, the volume already at
    the step's end; p0, rho0, c0 = a²/V its ``volume_state``) into a reservoir at p_res through C_d·A:
    ``implicit_orifice_flow`` with the volume's compliance taken as the secant of the equation of state
    between its pressure before and after the flow (two corrections of the tangent c0), since one step of a
    plunger can compress a small pump chamber by tens of bar, over which a²/V changes by a few per cent."""
    f = implicit_orifice_flow(cda, p0, p_res, rho0, rho_res, dp_lin, dt, c0, 0.0)
    for _ in range(2):
        if f == 0.0:
            break
        p1 = volume_state(F, mass - dt * f, volume)[0]
        if (p0 - p1) * f <= 0.0:
            break
        f = implicit_orifice_flow(cda, p0, p_res, rho0, rho_res, dp_lin, dt, (p0 - p1) / (dt * f), 0.0)
    return f


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def implicit_flux(f, g, dt, c_a, c_b):
    """Linearised backward-Euler form of an explicit orifice flux f between two liquid volumes:
    f / (1 + dt g (c_a + c_b)), g = dṁ/dΔp, c = dp/dm = a²/V of each volume (0 for a reservoir).  The same
    flux leaves one volume and enters the other (conservative) and stays bounded for any step, but for a
    square-root law the end-of-step Δp is Δp₀ (1 − y)/(1 + y), y = dt g (c_a + c_b): it changes sign once
    y > 1 and tends to −Δp₀ (``implicit_orifice_flow`` does not).  Used for the injector's seat, where y stays
    below ≈ 0.5 (the 200 mm³ nozzle chamber behind the seat and the hole in series)."""
    return f / (1.0 + dt * g * (c_a + c_b))
