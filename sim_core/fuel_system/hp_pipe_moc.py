"""High-pressure pipe: 1-D compressible liquid flow by the method of characteristics on a fixed grid.

Equations (constant bore D, area A; p, u, ρ(p), a(p) from ``fuel_properties``; Darcy friction λ):

    ∂ρ/∂t + ∂(ρu)/∂x = 0,      ∂(ρu)/∂t + ∂(ρu² + p)/∂x = −ρ λ u|u| / (2D)

with the characteristic form  dp ± ρa du ± ρa λ u|u|/(2D) dt = 0  along  dx/dt = u ± a.

Grid: N cells of length Δx = L/N (cell masses m_i and momenta q_i = m_i u_i are the state, so the pipe's
fuel mass is conserved to round-off); the time step Δt = Δx/a_max · (Courant ≤ 1) is fixed by the line.
At every face the state is where the two characteristics meet: the C+ characteristic from the left cell
and the C− from the right cell give

    p* + B_L u* = p_L + B_L u_L,    p* − B_R u* = p_R − B_R u_R,     B = ρ a (characteristic impedance)

(a characteristic / Godunov acoustic face solution; at Courant 1 it transports the Riemann invariants
exactly, cell to cell, as the classical MOC on its characteristic grid).  Face fluxes: mass ρ* u* A (ρ* = ρ(p*) to first order from the upwind cell),
momentum (ρ(p*) u*² + p*) A.  Friction: λ from the local Reynolds number Re = |u| D/ν(p),
λ = max(64/Re, 0.316 Re^−0.25) (laminar, Blasius), applied implicitly to the cell velocity.

Boundary faces: a lumped volume at pressure p_v closes a characteristic from the adjacent cell with
p* = p_v (inflow/outflow limited by ``fuel_properties.implicit_flux`` for stability); a closed end has u* = 0
(p* = p_N + B_N u_N at the right end).
"""
from __future__ import annotations

import math

from numba import njit

from sim_core.fuel_system.fuel_properties import F_PVAP, bulk_modulus, density, pressure, viscosity


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def density_of_cell(F, rho, p):
    """The liquid density of a cell: its mass / volume, or ρ(p_vap) where it holds a vapour cavity."""
    if p <= F[F_PVAP]:
        return density(F, p)
    return rho


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def face_state(p_l, u_l, b_l, p_r, u_r, b_r):
    """(p*, u*) where the C+ characteristic from the left meets the C− from the right."""
    u = (p_l - p_r + b_l * u_l + b_r * u_r) / (b_l + b_r)
    return p_l + b_l * (u_l - u), u


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def friction_factor_times_u(F, u, p, d):
    """λ |u| [m/s]: laminar 64 ν/D, turbulent Blasius 0.316 Re^−0.25 |u|, whichever is larger."""
    nu = viscosity(F, p)
    lam = 64.0 * nu / d
    au = abs(u)
    if au > 0.0:
        re = au * d / nu
        turb = 0.316 * au / math.sqrt(math.sqrt(re))
        if turb > lam:
            return turb
    return lam


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def cell_pressures(F, m, q, v_cell, p, u, b):
    """Pressure, velocity and impedance ρa of every cell from its mass and momentum."""
    for i in range(m.shape[0]):
        rho = m[i] / v_cell
        p[i] = pressure(F, rho)
        u[i] = q[i] / m[i]
        b[i] = math.sqrt(bulk_modulus(F, p[i]) * density_of_cell(F, rho, p[i]))


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def pipe_step(F, m, q, p, u, b, fm, fq, area, d, dx, dt, p_left, c_left, p_right, c_right, closed_right):
    """Advance the pipe by dt with the lumped volumes at its ends at p_left / p_right (c = a²/V of each, for
    the implicit face limiter; closed_right: a closed right end).  p, u, b must hold the current cell values
    (``cell_pressures``); fm, fq (N+1) receive the face mass and momentum fluxes.  Returns the mass flows
    [kg/s] entering at the left face and leaving at the right face (what the end volumes must book)."""
    n = m.shape[0]
    v_cell = area * dx
    # left boundary face: volume at p_left, C- from cell 0
    ps = p_left
    us = u[0] + (p_left - p[0]) / b[0]
    r0 = m[0] / v_cell
    rs = r0 + (ps - p[0]) * r0 * r0 / (b[0] * b[0])      # ρ(p*) to first order, as at the interior faces
    f = rs * area * us
    f = f / (1.0 + dt * area * r0 / b[0] * c_left)       # 1/a = ρ/B
    us = f / (rs * area)
    fm[0] = f
    fq[0] = f * us + ps * area
    # interior faces
    for i in range(1, n):
        ps, us = face_state(p[i - 1], u[i - 1], b[i - 1], p[i], u[i], b[i])
        # ρ(p*) to first order from the upwind cell, dρ = dp/a² = dp ρ²/B² (any face density keeps the
        # scheme conservative: the same flux leaves one cell and enters the other)
        j = i - 1 if us >= 0.0 else i
        rj = m[j] / v_cell
        rs = rj + (ps - p[j]) * rj * rj / (b[j] * b[j])
        fm[i] = rs * us * area
        fq[i] = fm[i] * us + ps * area
    # right boundary face
    if closed_right:
        fm[n] = 0.0
        fq[n] = (p[n - 1] + b[n - 1] * u[n - 1]) * area
    else:
        ps = p_right
        us = u[n - 1] + (p[n - 1] - p_right) / b[n - 1]
        rn = m[n - 1] / v_cell
        rs = rn + (ps - p[n - 1]) * rn * rn / (b[n - 1] * b[n - 1])
        f = rs * area * us
        f = f / (1.0 + dt * area * rn / b[n - 1] * c_right)
        us = f / (rs * area)
        fm[n] = f
        fq[n] = f * us + ps * area
    # conservative update, then friction (implicit in u) on each cell
    for i in range(n):
        m[i] += dt * (fm[i] - fm[i + 1])
        q[i] += dt * (fq[i] - fq[i + 1])
        ui = q[i] / m[i]
        ui = ui / (1.0 + dt * friction_factor_times_u(F, ui, p[i], d) / (2.0 * d))   # ν at the step's start p
        q[i] = m[i] * ui
    return fm[0], fm[n]


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def courant_steps(seconds, dx, a_max, courant):
    """Number of equal pipe steps over ``seconds`` keeping a_max Δt/Δx ≤ courant."""
    return max(1, int(math.ceil(seconds * a_max / (courant * dx))))
