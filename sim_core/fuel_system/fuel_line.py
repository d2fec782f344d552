"""One pump element's injection line — pump chamber, delivery valve, high-pressure pipe, injector — advanced
in time in numba (``fuel_pump.model: moc``; the paper's pump model [P, ref. 33]).

Components (one module each, the physics in their docstrings): ``fuel_properties`` (Murnaghan equation of
state, sound speed, Barus viscosity), ``pump_chamber`` (cam, plunger, fill/spill port and helix),
``delivery_valve`` (mass–spring valve with retraction collar), ``hp_pipe_moc`` (1-D pipe by characteristics on
a fixed grid), ``injector`` (needle mass–spring–damper, sac, pintle hole into the prechamber).

Every volume carries its fuel *mass* as the state (pressure from the equation of state at the current
volume), and every flow is booked with the same value on both sides, so pump + pipe + injector conserve
mass to round-off: m_pc + m_dc + Σ m_cells + m_ch + m_sac + (spilled to the gallery) + (injected) = const.

Time step: the pipe's Courant condition Δt ≤ C Δx / a_max (a_max the sound speed at ``max_pressure_pa``),
an integer number of equal steps per crank degree at the current speed.  One step: pressures of all
volumes; port flow (pump chamber ↔ gallery) and delivery-valve flow (pump chamber → delivery chamber),
each backward-Euler (``fuel_properties.reservoir_orifice_flow``, ``implicit_orifice_flow``); the pipe step
between the delivery chamber and the nozzle chamber; seat + hole flow into the prechamber at its current
pressure p_b; then the valve's motion (from the chambers' pressures after the flows) and the needle's.

Activity window: the line is integrated from ``window_start_deg`` to ``window_end_deg`` (cylinder angle,
covering port closure … needle closing; extended while the needle is still open, at most
``WINDOW_EXTENSION_DEG``), and held (frozen) over the rest of the cycle.  When the window closes, the
delivery valve and the needle are seated and the line between them is sealed; with
``settle_between_injections`` it is set to one density holding its mass, at rest (``_settle_line``): its
waves would damp in ~10 ms (the Stokes layer of a 2 mm bore at the pipe's ~1 kHz; the quasi-steady friction
of ``hp_pipe_moc`` alone would take ~80 ms), and the frozen rest of the cycle lasts ≥ 40 ms.  So the next
injection starts from the residual pressure, which the mass carries from cycle to cycle, not from waves
frozen mid-flight (which made the delivery depend on where the window ends and scatter from cycle to cycle,
by up to 3 % at low racks).  At the window start the pump chamber is refilled to the gallery pressure
at its current volume (its port is open for the whole frozen part; the refill is booked as gallery flow).

Per window (one injection) the line records: the start of delivery (first flow past the delivery valve),
injected mass, needle opening and closing angles, the mean
nozzle pressure drop (time mean of p_ch − p_b while the needle is open: Hiroyasu's Δp) and the peak nozzle
pressure (``LS_LAST_*``, read by the cylinder after the block).  Angles and mean Δp are the main
injection's, up to the needle's first closing: a reflected wave that lifts the needle again later in the
window (a secondary injection) adds its mass to the injection, not its time.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from sim_core.fuel_system.delivery_valve import valve_flow_area, valve_step
from sim_core.fuel_system.fuel_properties import (NFUEL, density, implicit_orifice_flow, reservoir_orifice_flow,
                                                  volume_state)
from sim_core.fuel_system.hp_pipe_moc import cell_pressures, courant_steps, pipe_step
from sim_core.fuel_system.injector import needle_step, nozzle_flow
from sim_core.fuel_system.pump_chamber import chamber_volume, effective_stroke, plunger_lift, port_area

DEG = math.pi / 180.0
WINDOW_EXTENSION_DEG = 60.0

# ---- packed parameters: fuel properties (fuel_properties.F_*) first, then these -----------------------
(LP_PHI0, LP_RISE, LP_LIFT, LP_APL, LP_HPC, LP_DPORT, LP_CDPORT, LP_PGAL, LP_Z0, LP_DSDZ, LP_V0,
 LP_AV, LP_DV, LP_MV, LP_FV, LP_KV, LP_CV, LP_YMAX, LP_YR, LP_CDV, LP_APASS, LP_VDC,
 LP_L, LP_D, LP_N, LP_COUR, LP_AMAX,
 LP_AG, LP_AS, LP_MN, LP_FN, LP_KN, LP_CN, LP_XMAX, LP_CDS, LP_DS, LP_CDAH, LP_VCH, LP_VSAC,
 LP_DPLIN, LP_W0, LP_W1, LP_RHOGAL, LP_SETTLE, LP_NPORT, NLP_TAIL) = range(NFUEL, NFUEL + 46)
NLP = NLP_TAIL

# ---- state: lumped masses, valve and needle, bookkeeping, window records, then the pipe cells ----------
(LS_MPC, LS_Y, LS_VY, LS_MDC, LS_MCH, LS_X, LS_VX, LS_MSAC, LS_SPILL, LS_INJ,
 LS_ACTIVE, LS_CM, LS_CSTART, LS_CEND, LS_CDPT, LS_COPEN, LS_CPEAK, LS_NWIN,
 LS_LAST_M, LS_LAST_START, LS_LAST_DUR, LS_LAST_DP, LS_LAST_PEAK, LS_LAST_RACK,
 LS_RACK, LS_CLOSED, LS_PB, LS_PHIW, LS_RHOG, LS_WTH, LS_LAST_WTH, LS_MAIN_DONE,
 LS_VM, LS_DSTART, LS_LAST_DSTART, NLS_HEAD) = range(36)


def state_size(n_cells: int) -> int:
    return NLS_HEAD + 2 * n_cells


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def line_mass(LP, ls):
    """Fuel mass held in the line plus what it has spilled and injected (constant: the closure check)."""
    n = int(LP[LP_N])
    tot = ls[LS_MPC] + ls[LS_MDC] + ls[LS_MCH] + ls[LS_MSAC] + ls[LS_SPILL] + ls[LS_INJ]
    for i in range(n):
        tot += ls[NLS_HEAD + i]
    return tot


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def lumped_volumes(LP, ls, h):
    """Volumes [m³] of the pump chamber (plunger at lift h, delivery valve at its lift), the delivery chamber
    and the nozzle chamber (needle at its lift)."""
    y = ls[LS_Y]
    return (chamber_volume(LP[LP_V0], LP[LP_APL], h, LP[LP_AV], y), LP[LP_VDC] - LP[LP_AV] * y,
            LP[LP_VCH] + (LP[LP_AG] - LP[LP_AS]) * ls[LS_X])


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def line_step(LP, ls, wk, h, dt, p_b, closed_right):
    """One time step dt of the line at plunger lift h [m] and prechamber pressure p_b; returns the mass
    injected [kg] (out of the hole) in the step.  wk: workspace of 5 N + 2 floats."""
    F = LP
    n = int(LP[LP_N])
    m = ls[NLS_HEAD:NLS_HEAD + n]
    q = ls[NLS_HEAD + n:NLS_HEAD + 2 * n]
    p = wk[0:n]
    u = wk[n:2 * n]
    b = wk[2 * n:3 * n]
    fm = wk[3 * n:4 * n + 1]
    fq = wk[4 * n + 1:5 * n + 2]
    area = 0.25 * math.pi * LP[LP_D] ** 2
    dx = LP[LP_L] / n
    y = ls[LS_Y]
    x = ls[LS_X]
    # pressures of the lumped volumes at their current volumes
    v_pc, v_dc, v_ch = lumped_volumes(LP, ls, h)
    p_pc, rho_pc, a2 = volume_state(F, ls[LS_MPC], v_pc)
    c_pc = a2 / v_pc
    p_dc, rho_dc, a2 = volume_state(F, ls[LS_MDC], v_dc)
    c_dc = a2 / v_dc
    p_ch, rho_ch, a2 = volume_state(F, ls[LS_MCH], v_ch)
    c_ch = a2 / v_ch
    cell_pressures(F, m, q, dx * area, p, u, b)
    # port: pump chamber <-> gallery, then the delivery valve from the chamber's pressure after the port
    s_eff = effective_stroke(ls[LS_RACK], LP[LP_Z0], LP[LP_DSDZ])
    cda = LP[LP_CDPORT] * port_area(h, LP[LP_HPC], s_eff, LP[LP_DPORT], LP[LP_NPORT])
    f_port = reservoir_orifice_flow(F, cda, ls[LS_MPC], v_pc, p_pc, rho_pc, c_pc, LP[LP_PGAL], LP[LP_RHOGAL],
                                    LP[LP_DPLIN], dt)
    if f_port != 0.0:
        p_pc, rho_pc, a2 = volume_state(F, ls[LS_MPC] - dt * f_port, v_pc)
        c_pc = a2 / v_pc
    # delivery valve: pump chamber -> delivery chamber
    cdv = valve_flow_area(y, LP[LP_YR], LP[LP_DV], LP[LP_CDV], LP[LP_APASS])
    f_v = implicit_orifice_flow(cdv, p_pc, p_dc, rho_pc, rho_dc, LP[LP_DPLIN], dt, c_pc, c_dc)
    # pipe between the delivery chamber and the nozzle chamber
    f_in, f_out = pipe_step(F, m, q, p, u, b, fm, fq, area, LP[LP_D], dx, dt, p_dc, c_dc, p_ch, c_ch,
                            closed_right)
    # needle seat + pintle hole into the prechamber
    p_sac, m_seat, m_out, m_sac = nozzle_flow(F, x, p_ch, rho_ch, p_b, ls[LS_MSAC], LP[LP_VSAC], LP[LP_CDS],
                                              LP[LP_DS], LP[LP_CDAH], LP[LP_DPLIN], dt, c_ch)
    # book the masses (every flow on both sides)
    ls[LS_MPC] += -dt * (f_port + f_v)
    ls[LS_MDC] += dt * (f_v - f_in)
    ls[LS_VM] += dt * f_v
    ls[LS_MCH] += dt * f_out - m_seat
    ls[LS_MSAC] = m_sac
    ls[LS_SPILL] += dt * f_port
    ls[LS_INJ] += m_out
    # valve motion from the two chambers' pressures after the step's flows (backward Euler: the pressure the
    # plunger's displacement would reach before the port relieves it is not a force on the valve); the
    # needle's from the pressures at the start of the step
    p_pc_end = volume_state(F, ls[LS_MPC], v_pc)[0]
    p_dc_end = volume_state(F, ls[LS_MDC], v_dc)[0]
    ls[LS_Y], ls[LS_VY] = valve_step(y, ls[LS_VY], p_pc_end, p_dc_end, dt, LP[LP_AV], LP[LP_MV], LP[LP_FV],
                                     LP[LP_KV], LP[LP_CV], LP[LP_YMAX])
    ls[LS_X], ls[LS_VX] = needle_step(x, ls[LS_VX], p_ch, p_sac, dt, LP[LP_AG], LP[LP_AS], LP[LP_MN], LP[LP_FN],
                                      LP[LP_KN], LP[LP_CN], LP[LP_XMAX])
    if p_ch > ls[LS_CPEAK]:
        ls[LS_CPEAK] = p_ch
    if x > 0.0 and ls[LS_MAIN_DONE] == 0.0:       # the main injection's mean Δp (not a later re-opening)
        ls[LS_CDPT] += dt * (p_ch - p_b)
        ls[LS_COPEN] += dt
    return m_out


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _open_window(LP, ls, phi):
    """Window start: refill the pump chamber to the gallery pressure, reset the injection record."""
    h, _ = plunger_lift(phi, LP[LP_PHI0], LP[LP_RISE], LP[LP_LIFT])
    v_pc = chamber_volume(LP[LP_V0], LP[LP_APL], h, LP[LP_AV], ls[LS_Y])
    m_new = density(LP, LP[LP_PGAL]) * v_pc
    ls[LS_SPILL] -= m_new - ls[LS_MPC]
    ls[LS_MPC] = m_new
    ls[LS_ACTIVE] = 1.0
    ls[LS_CM] = 0.0
    ls[LS_CSTART] = -1.0
    ls[LS_CEND] = -1.0
    ls[LS_RHOG] = -1.0    # the spray's gas density: set by the cylinder at the needle's first lift
    ls[LS_CDPT] = 0.0
    ls[LS_COPEN] = 0.0
    ls[LS_CPEAK] = 0.0
    ls[LS_MAIN_DONE] = 0.0
    ls[LS_VM] = 0.0
    ls[LS_DSTART] = -1.0
    ls[LS_PHIW] = phi


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _settle_line(LP, ls):
    """The sealed line (delivery chamber, pipe cells, nozzle chamber) at one density holding its mass, at rest:
    the state the frozen part of the cycle starts from (see the module docstring)."""
    n = int(LP[LP_N])
    v_cell = 0.25 * math.pi * LP[LP_D] ** 2 * LP[LP_L] / n
    _, v_dc, v_ch = lumped_volumes(LP, ls, 0.0)
    mass = ls[LS_MDC] + ls[LS_MCH]
    for i in range(n):
        mass += ls[NLS_HEAD + i]
    rho = mass / (v_dc + v_ch + n * v_cell)
    ls[LS_MDC] = rho * v_dc
    ls[LS_MCH] = rho * v_ch
    for i in range(n):
        ls[NLS_HEAD + i] = rho * v_cell
        ls[NLS_HEAD + n + i] = 0.0
    ls[LS_MDC] += mass - (ls[LS_MDC] + ls[LS_MCH] + n * rho * v_cell)   # round-off: the mass stays exact


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _close_window(LP, ls):
    if LP[LP_SETTLE] > 0.0:
        _settle_line(LP, ls)
    ls[LS_ACTIVE] = 0.0
    ls[LS_NWIN] += 1.0
    ls[LS_LAST_M] = ls[LS_CM]
    ls[LS_LAST_START] = ls[LS_CSTART]
    ls[LS_LAST_DSTART] = ls[LS_DSTART]
    ls[LS_LAST_DUR] = ls[LS_CEND] - ls[LS_CSTART] if ls[LS_CSTART] >= 0.0 else 0.0
    ls[LS_LAST_DP] = ls[LS_CDPT] / ls[LS_COPEN] if ls[LS_COPEN] > 0.0 else 0.0
    ls[LS_LAST_PEAK] = ls[LS_CPEAK]
    ls[LS_LAST_RACK] = ls[LS_RACK]
    ls[LS_LAST_WTH] = ls[LS_WTH]


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def advance_degree(LP, ls, wk, phi_a, omega, p_b):
    """Advance the line over the crank degree [φ_a, φ_a + 1) (cylinder angle) at ω [rad/s] with the
    prechamber at p_b; returns the mass injected in that degree [kg].  Sets ls[LS_CLOSED] = 1 when the
    injection of this window ended in the degree (needle seated after having injected)."""
    ls[LS_CLOSED] = 0.0
    ph = phi_a % 720.0
    w0 = LP[LP_W0]
    w1 = LP[LP_W1]
    if ls[LS_ACTIVE] <= 0.0:
        if ph < w0 or ph >= w1:
            return 0.0
        _open_window(LP, ls, ph)
    elif ph >= w1 or ph < w0:
        quiet = ls[LS_X] <= 0.0
        if quiet or (ph - w1) % 720.0 >= WINDOW_EXTENSION_DEG:
            _close_window(LP, ls)
            return 0.0
    ls[LS_PB] = p_b
    n = int(LP[LP_N])
    nstep = courant_steps(DEG / omega, LP[LP_L] / n, LP[LP_AMAX], LP[LP_COUR])
    dt = DEG / omega / nstep
    hdeg = 1.0 / nstep
    dm = 0.0
    was_open = ls[LS_X] > 0.0
    for j in range(nstep):
        phi1 = ph + (j + 1) * hdeg
        h, _ = plunger_lift(phi1, LP[LP_PHI0], LP[LP_RISE], LP[LP_LIFT])
        open_before = ls[LS_X] > 0.0
        mo = line_step(LP, ls, wk, h, dt, p_b, False)
        if ls[LS_DSTART] < 0.0 and ls[LS_VM] > 0.0:         # start of delivery: first flow past the valve
            ls[LS_DSTART] = ph + j * hdeg
        if mo > 0.0 and (open_before or ls[LS_X] > 0.0):     # needle off its seat (not the sac's dribble)
            if ls[LS_CSTART] < 0.0:
                ls[LS_CSTART] = ph + j * hdeg
            if ls[LS_MAIN_DONE] == 0.0:
                ls[LS_CEND] = phi1
        dm += mo
        if was_open and ls[LS_X] <= 0.0 and ls[LS_CM] + dm > 0.0 and ls[LS_MAIN_DONE] == 0.0:
            ls[LS_CLOSED] = 1.0       # the main injection ended (a re-opening later adds mass, not a record)
            ls[LS_MAIN_DONE] = 1.0
        was_open = ls[LS_X] > 0.0
    ls[LS_CM] += dm
    return dm


def workspace(n_cells: int) -> np.ndarray:
    return np.zeros(5 * n_cells + 2)


from sim_core.fuel_system import delivery_valve as _dv  # noqa: E402
from sim_core.fuel_system import fuel_properties as _fprop  # noqa: E402
from sim_core.fuel_system import hp_pipe_moc as _pipe  # noqa: E402
from sim_core.fuel_system import injector as _inj  # noqa: E402
from sim_core.fuel_system import pump_chamber as _pc  # noqa: E402
from sim_core.numba_cache import guard as _guard  # noqa: E402

_guard("fuel_line", [line_mass, lumped_volumes, line_step, _open_window, _settle_line, _close_window, advance_degree],
       [_dv, _fprop, _pipe, _inj, _pc])
