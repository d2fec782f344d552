"""Sub-steps per degree of the cylinder kernel (kernel.run_block): from the flows' stiffness (the largest
linearised restriction conductance x gamma p / m against the RK2 stability bound), with a minimum while the
fuel is injected or burns (the throat's bursts are not converged below it: docs/validation.md)."""
from __future__ import annotations

import math

from numba import njit

from sim_core.cylinder.flow import linear_conductance
from sim_core.cylinder.geometry import piston_kinematics, valve_effective_area, valve_lift
from sim_core.cylinder.kernel_layout import *  # noqa: F401,F403 (the layouts, compile-time constants)
from sim_core.properties.thermo import mix_r

DEG = math.pi / 180.0


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _combustion_substeps(P, st, injecting):
    """Minimum sub-steps of the coming degree: min_substeps_combustion while injecting or burning at least
    BURN_FULL_KG_PER_DEG (last degree), in proportion to the burn rate between BURN_ACTIVE and BURN_FULL (the
    slow tail of a preparation-controlled burn), min_substeps_per_deg otherwise."""
    nmin = int(P[P_NMIN])
    b = st[S_BURNLAST]
    if injecting or b >= BURN_FULL_KG_PER_DEG:
        return max(nmin, int(P[P_NMINC]))
    if b > BURN_ACTIVE_KG_PER_DEG:
        return max(nmin, int(math.ceil(P[P_NMINC] * b / BURN_FULL_KG_PER_DEG)))
    return nmin


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def substeps(P, phi, omega, st, man_i, man_e, mm, mp, injecting):
    """Sub-steps for the coming degree from the flows' stiffness bound (deterministic). With the flux limiter
    on, the minimum (_combustion_substeps), except in the valve overlap, where the limiter would throttle the
    through-flow intake -> cylinder -> exhaust: there the stiffness bound with P_OVLALLOW x stability factor."""
    overlap_allow = 0.0
    if P[P_THRLIM] > 0.0:
        ph = phi % 720.0
        ovl = P[P_OVLALLOW] > 0.0 and (valve_lift(ph, P[P_IVO], P[P_IVC], 1.0, P[P_CAM:P_CAM + NCAM]) > 0.0
                                       and valve_lift(ph, P[P_EVO], P[P_EVC], 1.0, P[P_CAM:P_CAM + NCAM]) > 0.0)
        if not ovl:
            return _combustion_substeps(P, st, injecting)
        overlap_allow = P[P_OVLALLOW]
    for i in range(4):
        mm[i] = st[S_MM + i]
        mp[i] = st[S_MP + i]
    s, _, _ = piston_kinematics(phi, P[P_RCRANK], P[P_ROD])
    vm = P[P_VCM] + P[P_APIST] * s
    tm = st[S_TM]
    tp = st[S_TP]
    rm = mix_r(mm)
    rp = mix_r(mp)
    Mm = mm[0] + mm[1] + mm[2] + mm[3]
    Mp = mp[0] + mp[1] + mp[2] + mp[3]
    pm = rm * tm / vm
    pp = rp * tp / P[P_VPRE]
    lin = P[P_LIN]
    g = 1.4
    # largest lift over the degree is bounded by the lift at phi and phi + 1; take the larger
    cam = P[P_CAM:P_CAM + NCAM]
    li = max(valve_lift(phi, P[P_IVO], P[P_IVC], P[P_LI], cam),
             valve_lift(phi + 1.0, P[P_IVO], P[P_IVC], P[P_LI], cam))
    le = max(valve_lift(phi, P[P_EVO], P[P_EVC], P[P_LE], cam),
             valve_lift(phi + 1.0, P[P_EVO], P[P_EVC], P[P_LE], cam))
    a_i = valve_effective_area(li, P[P_DI], P[P_NI], P[P_CDI:P_CDI + CDN], P[P_CDI + CDN:P_CDI + 2 * CDN],
                               P[P_CDI + 2 * CDN])
    a_e = valve_effective_area(le, P[P_DE], P[P_NE], P[P_CDE:P_CDE + CDN], P[P_CDE + CDN:P_CDE + 2 * CDN],
                               P[P_CDE + 2 * CDN])
    gi = linear_conductance(a_i, max(pm, man_i[M_P]), min(tm, man_i[M_T]), rm / Mm, g, lin)
    ge = linear_conductance(a_e, max(pm, man_e[M_P]), min(tm, man_e[M_T]), rm / Mm, g, lin)
    gt = linear_conductance(P[P_CDA_THR], max(pm, pp), min(tm, tp), rm / Mm, g, lin)
    lam = g * pm / Mm * (gi + ge + gt) + g * pp / Mp * gt      # 1/s
    dt_deg = DEG / omega
    n = int(math.ceil(lam * dt_deg / (P[P_STAB] * overlap_allow if overlap_allow > 0.0 else P[P_STAB])))
    nmin = _combustion_substeps(P, st, injecting)     # combustion: ignition is stiff in T, resolve it
    nmax = int(P[P_NMAX])
    if n < nmin:
        n = nmin
    if n > nmax:
        n = nmax
    return n


from sim_core.cylinder import flow as _flow  # noqa: E402
from sim_core.cylinder import geometry as _geometry  # noqa: E402
from sim_core.cylinder import kernel_layout as _layout  # noqa: E402
from sim_core.numba_cache import guard as _guard  # noqa: E402
from sim_core.properties import thermo as _thermo  # noqa: E402

# the sub-step count inlines the jitted callees of these modules: a change there must recompile it
_guard("cylinder_substeps", [_combustion_substeps, substeps], [_flow, _geometry, _layout, _thermo])
