"""Numba kernel of the two-chamber cylinder: integrates one block of K degrees in one call.

Physics (MODEL.md 3; paper first-law section): two single-zone control volumes, main chamber m (volume from
the slider crank) and prechamber p (constant volume), each with the 4 species masses and the absolute
internal energy U as state, plus fuel pools per chamber (liquid = injected/carried but unprepared, and
prepared-unburned) for Whitehouse–Way.  Conservative form:

    dm_m,i/dt = ṁ_in y_in,i − ṁ_ex y_ex,i + ṁ_th y_th,i + ν_i ṁ_fb,m
    dU_m/dt   = ṁ_in h_in − ṁ_ex h_ex + ṁ_th h_th − Q̇_m − p_m dV_m/dt + h_f ṁ_fb,m
    dm_p,i/dt = −ṁ_th y_th,i + ν_i ṁ_fb,p
    dU_p/dt   = −ṁ_th h_th − Q̇_p + h_f ṁ_fb,p

(absolute enthalpies, so no explicit heat-release term; y, h the upstream state of each flow; throat
positive prechamber → main; ν = FUEL_STOICH_KG_PER_KG, h_f = FUEL_H_J_PER_KG).  T follows from U by Newton.

Scheme: per sub-step, explicit midpoint (RK2) for flows, heat and work, then an operator-split exact step
for injection, preparation and burning (combustion.py).  Every increment applied to the state is the one
added to the record, so mass and energy close to round-off by construction.  The number of sub-steps per
degree adapts to the flow stiffness (largest linearised restriction conductance × γ p / m).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from sim_core.cylinder.combustion import hiroyasu_smd_um, k1_scale, prepare_step, react_step, reaction_rate_constant
from sim_core.cylinder.flow import restriction_flow
from sim_core.cylinder.friction import friction_torque_parts
from sim_core.cylinder.geometry import piston_kinematics, valve_effective_area, valve_lift
from sim_core.cylinder.heat_transfer import annand_coefficient, surface_heat_rate
from sim_core.fuel_system import fuel_line as fl
from sim_core.fuel_system.injection_shape import injected_fraction
from sim_core.properties.thermo import FUEL_H_J_PER_KG, FUEL_STOICH_KG_PER_KG, R_SPECIES_J_PER_KG_K
from sim_core.properties.thermo import mix_r, mix_s, mix_u_cv

from sim_core.cylinder.kernel_layout import *  # noqa: E402,F401,F403 (the layouts, compile-time constants)
from sim_core.cylinder.substeps import substeps as _substeps  # noqa: E402

DEG = math.pi / 180.0


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _temperature(u_tot, m, t_guess, iters):
    """Newton for T with Σ m_i u_i(T) = U; returns (T, cv_total at the last iterate)."""
    t = t_guess
    cv = 1.0
    for _ in range(iters):
        u, cv = mix_u_cv(t, m)
        t += (u_tot - u) / cv
    return t, cv


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _slope(f, pa, pb, lin):
    """|df/dΔp| of a restriction flux f between pressures pa, pb (its linear region: f/Δp; beyond: f/(2Δp))."""
    dp = abs(pa - pb)
    if dp <= 0.0 or f == 0.0:
        return 0.0
    if dp < lin * max(pa, pb):
        return abs(f) / dp
    return 0.5 * abs(f) / dp


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _damp(f, z, z_free):
    """Flux f divided by 1 + max(0, z − z_free) (see _rates)."""
    if z > z_free:
        return f / (1.0 + z - z_free)
    return f


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _rates(P, phi, omega, st, man_i, man_e, rad_on, k, mm, mp, hc, new_hc, dt_lim):
    """Flow, heat and work rates [per s] at cylinder angle phi [deg] for state st; fills k (see K_*).

    The Annand coefficients hc[0] (main), hc[1] (pre) are recomputed only when new_hc (once per sub-step:
    they vary slowly; the temperature differences are always current).

    Flux limiter (when P_THRLIM and dt_lim > 0), for the throat and both valves: with z = dt_lim ·
    Σ |dṁ/dΔp| · γ p/m (a Gershgorin bound of the explicit step's eigenvalue of the pressure equalisation:
    the main chamber's row sums all three restrictions, the throat adds the prechamber's row; a manifold
    counts as infinite), the flow is divided by 1 + max(0, z − z_s)
    (z_s = stability factor): left explicit where the step resolves it (compression, combustion,
    most of the gas exchange) and made linearised-implicit only where the step would be unstable
    (volumes nearly equalised, e.g. the small main chamber in the valve overlap).  The same flux leaves
    one volume and enters the other, so conservation is unaffected."""
    for i in range(4):
        mm[i] = st[S_MM + i]
        mp[i] = st[S_MP + i]
    s, ds, d2s = piston_kinematics(phi, P[P_RCRANK], P[P_ROD])
    k[K_DS] = ds
    k[K_D2S] = d2s
    vm = P[P_VCM] + P[P_APIST] * s
    k[K_VM] = vm
    vp = P[P_VPRE]
    tm, cvm = _temperature(st[S_UM], mm, st[S_TM], 1)
    tp, cvp = _temperature(st[S_UP], mp, st[S_TP], 1)
    rm = mix_r(mm)
    rp = mix_r(mp)
    Mm = mm[0] + mm[1] + mm[2] + mm[3]
    Mp = mp[0] + mp[1] + mp[2] + mp[3]
    pm = rm * tm / vm
    pp = rp * tp / vp
    gm = (cvm + rm) / cvm
    gp = (cvp + rp) / cvp
    hm = (st[S_UM] + rm * tm) / Mm     # h = u + R T, exact for the state's U
    hp = (st[S_UP] + rp * tp) / Mp
    k[K_TM] = tm
    k[K_TP] = tp
    k[K_PM] = pm
    k[K_PP] = pp
    k[K_CVM] = cvm
    k[K_CVP] = cvp
    k[K_RM] = rm
    k[K_RP] = rp
    lin = P[P_LIN]
    cam = P[P_CAM:P_CAM + NCAM]   # intake (manifold -> main +), exhaust (main -> manifold +), throat (pre -> main +)
    li = valve_lift(phi, P[P_IVO], P[P_IVC], P[P_LI], cam)
    k[K_LI] = li
    a_i = valve_effective_area(li, P[P_DI], P[P_NI], P[P_CDI:P_CDI + CDN], P[P_CDI + CDN:P_CDI + 2 * CDN],
                               P[P_CDI + 2 * CDN])
    fi = restriction_flow(a_i, man_i[M_P], man_i[M_T], man_i[M_R], man_i[M_G], pm, tm, rm / Mm, gm, lin)
    le = valve_lift(phi, P[P_EVO], P[P_EVC], P[P_LE], cam)
    k[K_LE] = le
    a_e = valve_effective_area(le, P[P_DE], P[P_NE], P[P_CDE:P_CDE + CDN], P[P_CDE + CDN:P_CDE + 2 * CDN],
                               P[P_CDE + 2 * CDN])
    fe = restriction_flow(a_e, pm, tm, rm / Mm, gm, man_e[M_P], man_e[M_T], man_e[M_R], man_e[M_G], lin)
    ft = restriction_flow(P[P_CDA_THR], pp, tp, rp / Mp, gp, pm, tm, rm / Mm, gm, lin)
    if dt_lim > 0.0:
        # the main chamber's eigenvalue bound sums every restriction it is connected to (both valves are
        # open in the overlap, when the main chamber is smallest)
        si = _slope(fi, man_i[M_P], pm, lin)
        se = _slope(fe, pm, man_e[M_P], lin)
        s_t = _slope(ft, pp, pm, lin)
        z_main = dt_lim * gm * pm / Mm * (si + se + s_t)
        z_free = P[P_STAB]
        fi = _damp(fi, z_main, z_free)
        fe = _damp(fe, z_main, z_free)
        ft = _damp(ft, z_main + dt_lim * gp * pp / Mp * s_t, z_free)
    if fi >= 0.0:
        for i in range(4):
            k[K_MI + i] = fi * man_i[M_Y + i]
        k[K_HI] = fi * man_i[M_H]
    else:
        for i in range(4):
            k[K_MI + i] = fi * mm[i] / Mm
        k[K_HI] = fi * hm
    if fe >= 0.0:
        for i in range(4):
            k[K_ME + i] = fe * mm[i] / Mm
        k[K_HE] = fe * hm
    else:
        for i in range(4):
            k[K_ME + i] = fe * man_e[M_Y + i]
        k[K_HE] = fe * man_e[M_H]
    # throat: the fuel pools of the upstream chamber travel with its gas in proportion to what it holds
    # (the flow takes the fraction dm/M of the chamber's gas and of its pools)
    if ft >= 0.0:
        for i in range(4):
            k[K_MT + i] = ft * mp[i] / Mp
        k[K_HT] = ft * hp
        k[K_LIQ] = ft * st[S_LIQP] / Mp
        k[K_PREP] = ft * st[S_PREPP] / Mp
    else:
        for i in range(4):
            k[K_MT + i] = ft * mm[i] / Mm
        k[K_HT] = ft * hm
        k[K_LIQ] = ft * st[S_LIQM] / Mm
        k[K_PREP] = ft * st[S_PREPM] / Mm
    # turbulent exchange through the throat (ThroatParams.exchange_per_deg): equal and opposite flows of
    # x = c_x M_p per degree, each carrying its upstream chamber's gas and fuel in proportion to what it holds
    # (no net mass; the net species, enthalpy and fuel transfer is added to the throat flow); from the start of
    # combustion (the jet) to EVO only
    ph = phi % 720.0
    if P[P_XCH] > 0.0 and st[S_BURNC] > 0.0 and ph < P[P_EVO]:
        x = P[P_XCH] * Mp * omega / DEG
        for i in range(4):
            k[K_MT + i] += x * (mp[i] / Mp - mm[i] / Mm)
        k[K_HT] += x * (hp - hm)
        k[K_LIQ] += x * (st[S_LIQP] / Mp - st[S_LIQM] / Mm)
        k[K_PREP] += x * (st[S_PREPP] / Mp - st[S_PREPM] / Mm)
        k[K_XS] = x
    else:
        k[K_XS] = 0.0
    # Annand heat transfer (Eq. 4), Re with the mean piston speed
    sp = P[P_STROKE] * omega / math.pi
    crad = P[P_CRAD] if rad_on else 0.0
    tw = P[P_TW]
    if new_hc:
        hc[0] = annand_coefficient(Mm / vm, tm, (cvm + rm) / Mm, sp, P[P_BORE], P[P_AM], P[P_B])
        hc[1] = annand_coefficient(Mp / vp, tp, (cvp + rp) / Mp, sp, P[P_DPRE], P[P_AP], P[P_B])
    hcm = hc[0]
    hcp = hc[1]
    a_head = 0.25 * math.pi * P[P_BORE] ** 2
    a_liner = math.pi * P[P_BORE] * vm / P[P_APIST]
    k[K_QM] = (surface_heat_rate(hcm, crad, tm, a_liner, tw)
               + surface_heat_rate(hcm, crad, tm, a_head, tw + P[P_DTPIST])
               + surface_heat_rate(hcm, crad, tm, a_head, tw + P[P_DTHEAD]))
    k[K_QP] = surface_heat_rate(hcp, crad, tp, P[P_APREW], tw + P[P_DTPRE])
    # work p dV/dt of the main chamber
    k[K_W] = pm * P[P_APIST] * ds * omega


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _combustion(P, st, k, at, hdeg, dt, n_rpm, fp, fb, phi):
    """Fuel prepared fp[ch] and burned fb[ch] (ch 0 = pre, 1 = main) over hdeg °CA from the pools of st,
    with the rate constants (T from k, O2 partial pressure from the masses of state ``at``); Eqs. 1-2
    integrated exactly at fixed constants; burning capped by the O2 available (with a margin for the O2
    the flows of rate vector k remove during dt).

    Preparation and burning happen only in the closed part of the cycle, IVC < φ < EVO; the fuel still
    unburned at EVO leaves with the exhaust (run_block empties the pools there, O_FUEX), so no fuel is
    carried into the next cycle."""
    fb[0] = 0.0
    fb[1] = 0.0
    fp[0] = 0.0
    fp[1] = 0.0
    ph = phi % 720.0
    if ph <= P[P_IVC] or ph >= P[P_EVO]:
        return
    nu0 = -FUEL_STOICH_KG_PER_KG[0]
    r_o2 = R_SPECIES_J_PER_KG_K[0]
    for ch in range(2):
        fb[ch] = 0.0
        fp[ch] = 0.0
        if ch == 0:
            il, ip, imi, ims = S_LIQP, S_PREPP, S_MIP, S_MP
            tt, vv, k1r, k2r, act = k[K_TP], P[P_VPRE], P[P_K1P], P[P_K2P], P[P_ACTP]
            o2_out = dt * k[K_MT]
        else:
            il, ip, imi, ims = S_LIQM, S_PREPM, S_MIM, S_MM
            tt, vv, k1r, k2r, act = k[K_TM], k[K_VM], P[P_K1M], P[P_K2M], P[P_ACTM]
            o2_out = -dt * (k[K_MI] - k[K_ME] + k[K_MT])
        if st[il] <= 0.0 and st[ip] <= 0.0:
            continue
        mo2 = at[ims]
        if mo2 <= 0.0 or st[ims] <= 0.0:
            continue
        po2 = mo2 * r_o2 * tt / vv * 1e-5
        prep = prepare_step(st[il], st[imi], po2, k1r * st[S_K1S], P[P_X], P[P_M], hdeg)
        kr = reaction_rate_constant(po2, n_rpm, tt, k2r, act)
        burn = react_step(st[ip] + prep, kr, hdeg)
        cap = 0.999 * (st[ims] - 2.0 * max(o2_out, 0.0)) / nu0
        if burn > cap:
            burn = max(cap, 0.0)
        fp[ch] = prep
        fb[ch] = burn


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _spray_k1(P, st, dp_pa, mass_kg, rho_g):
    """K1 scale of the cycle from Hiroyasu's SMD (Eq. 3) with the mean nozzle Δp and the injected mass."""
    smd = hiroyasu_smd_um(max(dp_pa, 1e5) * 1e-6, rho_g, mass_kg / P[P_RHOF] * 1e9)
    st[S_K1S] = k1_scale(smd, P[P_SMDREF])


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _extrapolated(man0, dp, man):
    """man = man0 at the pressure p0 + dp (bounded to 0.5 ... 1.5 p0, a guard that smooth manifold pressures
    over a block never reach), its entropy shifted by -R ln(p / p0)."""
    p0 = man0[M_P]
    p = min(max(p0 + dp, 0.5 * p0), 1.5 * p0)
    man[M_P] = p
    man[M_S] = man0[M_S] - man0[M_R] * math.log(p / p0)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def run_block(P, FP, st, theta0, n_deg, offset, omega, man_i0, man_e0, dp_i, dp_e, horizon_deg, cmds, out, LP, ls,
              lwk):
    """Integrate n_deg degrees from engine angle theta0 (int deg); state st and cmds[:, C_DONE] updated in
    place; out[NOUT, n_deg] receives the per-degree record (states at the end, increments over the degree).

    Manifolds: the packed states man_i0 / man_e0 at the start of the block, their pressures extrapolated
    linearly by dp_i / dp_e [Pa per degree] to the middle of each degree, for at most horizon_deg degrees
    (then held); the entropy follows the pressure (s - R ln(p / p0)), T and composition are held.

    Injection: from the commands' half-sine (map), or, when LP is not empty (``fuel_pump.model: moc``), from
    the injection line (``fuel_line``, state ls, workspace lwk) advanced degree by degree against the
    prechamber pressure at the start of the degree; its mass of the degree enters in equal parts per
    sub-step.  Spray: the map sets K1 at the start of injection from the command's Δp and mass; the line
    sets it when the needle closes from this injection's mean Δp and mass (until then the previous
    injection's K1 applies)."""
    nu = FUEL_STOICH_KG_PER_KG
    hf = FUEL_H_J_PER_KG
    n_rpm = omega * 30.0 / math.pi
    k1 = np.zeros(NK)
    k2 = np.zeros(NK)
    mid = np.zeros(NSTATE)
    mm = np.zeros(4)
    mp = np.zeros(4)
    fparts = np.zeros(6)
    hc = np.zeros(2)
    fb = np.zeros(2)
    fp = np.zeros(2)
    ncmd = cmds.shape[0]
    moc = LP.shape[0] > 0
    man_i = man_i0.copy()
    man_e = man_e0.copy()
    for d in range(n_deg):
        for c in range(NOUT):
            out[c, d] = 0.0
        f_ext = min(d + 0.5, horizon_deg)
        if dp_i != 0.0:
            _extrapolated(man_i0, dp_i * f_ext, man_i)
        if dp_e != 0.0:
            _extrapolated(man_e0, dp_e * f_ext, man_e)
        th_a = theta0 + d
        phi_a = float((th_a - offset) % 720)
        injecting = False
        dm_line = 0.0
        if moc:
            was_active = ls[fl.LS_ACTIVE] > 0.0
            for i in range(4):
                mp[i] = st[S_MP + i]
            dm_line = fl.advance_degree(LP, ls, lwk, phi_a, omega, mix_r(mp) * st[S_TP] / P[P_VPRE])
            if not was_active and ls[fl.LS_ACTIVE] > 0.0:
                ls[fl.LS_WTH] = th_a
            injecting = dm_line > 0.0
        for c in range(ncmd):
            if not moc and cmds[c, C_DONE] < cmds[c, C_MASS] and cmds[c, C_TH] < th_a + 1.0:
                injecting = True
        nsub = _substeps(P, phi_a, omega, st, man_i, man_e, mm, mp, injecting)
        hdeg = 1.0 / nsub
        dt = hdeg * DEG / omega
        dt_lim = dt if P[P_THRLIM] > 0.0 else 0.0
        tq_f = 0.0
        for j in range(nsub):
            phi0 = phi_a + j * hdeg
            phim = phi0 + 0.5 * hdeg
            phi1 = phi0 + hdeg
            rad_on = st[S_BURNC] > 0.0 and phim < P[P_EVO]
            # ---- injection over the sub-step (exact cumulative half-sine), enters the prechamber liquid pool
            th1 = th_a + phi1 - phi_a
            if dm_line > 0.0:
                if j == 0 and ls[fl.LS_RHOG] < 0.0 and ls[fl.LS_CSTART] >= 0.0:
                    # start of injection (the needle's first lift in the window, not the sac's dribble
                    # when the window opens): the gas density of Hiroyasu's SMD, the pools' Mi from here
                    ls[fl.LS_RHOG] = (st[S_MP] + st[S_MP + 1] + st[S_MP + 2] + st[S_MP + 3]) / P[P_VPRE]
                    st[S_MIP] = st[S_LIQP]
                    st[S_MIM] = st[S_LIQM]
                dinj = dm_line * hdeg
                st[S_LIQP] += dinj
                st[S_MIP] += dinj
                out[O_INJ, d] += dinj
            for c in range(ncmd):
                if moc or cmds[c, C_MASS] <= 0.0 or cmds[c, C_DONE] >= cmds[c, C_MASS]:
                    continue
                target = cmds[c, C_MASS] * injected_fraction(th1 - cmds[c, C_TH], cmds[c, C_DUR])
                dinj = target - cmds[c, C_DONE]
                if dinj <= 0.0:
                    continue
                if cmds[c, C_DONE] == 0.0:
                    # start of injection: Hiroyasu SMD with the prechamber gas density -> K1 for this cycle
                    rho_g = (st[S_MP] + st[S_MP + 1] + st[S_MP + 2] + st[S_MP + 3]) / P[P_VPRE]
                    vol_mm3 = cmds[c, C_MASS] / P[P_RHOF] * 1e9
                    smd = hiroyasu_smd_um(max(cmds[c, C_DP], 1e5) * 1e-6, rho_g, vol_mm3)
                    st[S_K1S] = k1_scale(smd, P[P_SMDREF])
                    st[S_MIP] = st[S_LIQP]
                    st[S_MIM] = st[S_LIQM]
                st[S_LIQP] += dinj
                st[S_MIP] += dinj
                cmds[c, C_DONE] = target
                out[O_INJ, d] += dinj
            # ---- stage 1 rates at the start of the sub-step
            _rates(P, phi0, omega, st, man_i, man_e, rad_on, k1, mm, mp, hc, True, dt_lim)
            # ---- preparation and burning, half step at the start state (midpoint predictor)
            _combustion(P, st, k1, st, 0.5 * hdeg, 0.5 * dt, n_rpm, fp, fb, phi0)
            # ---- RK2 midpoint for flows, heat, work (+ the combustion sources)
            for c in range(NSTATE):
                mid[c] = st[c]
            h2 = 0.5 * dt
            for i in range(4):
                mid[S_MM + i] += h2 * (k1[K_MI + i] - k1[K_ME + i] + k1[K_MT + i]) + nu[i] * fb[1]
                mid[S_MP + i] += -h2 * k1[K_MT + i] + nu[i] * fb[0]
            mid[S_UM] += h2 * (k1[K_HI] - k1[K_HE] + k1[K_HT] - k1[K_QM] - k1[K_W]) + hf * fb[1]
            mid[S_UP] += -h2 * (k1[K_HT] + k1[K_QP]) + hf * fb[0]
            mid[S_LIQM] += h2 * k1[K_LIQ] - fp[1]
            mid[S_LIQP] += -h2 * k1[K_LIQ] - fp[0]
            mid[S_PREPM] += h2 * k1[K_PREP] + fp[1] - fb[1]
            mid[S_PREPP] += -h2 * k1[K_PREP] + fp[0] - fb[0]
            if mid[S_LIQM] < 0.0:
                mid[S_LIQM] = 0.0
            if mid[S_LIQP] < 0.0:
                mid[S_LIQP] = 0.0
            if mid[S_PREPM] < 0.0:
                mid[S_PREPM] = 0.0
            if mid[S_PREPP] < 0.0:
                mid[S_PREPP] = 0.0
            mid[S_TM] = k1[K_TM]
            mid[S_TP] = k1[K_TP]
            _rates(P, phim, omega, mid, man_i, man_e, rad_on, k2, mm, mp, hc, False, dt_lim)
            # ---- full-step preparation and burning from the start pools with midpoint rate constants
            _combustion(P, st, k2, mid, hdeg, dt, n_rpm, fp, fb, phim)
            # ---- apply the midpoint increments (and record exactly these)
            for i in range(4):
                dmi = dt * k2[K_MI + i]
                dme = dt * k2[K_ME + i]
                dmt = dt * k2[K_MT + i]
                st[S_MM + i] += dmi - dme + dmt + nu[i] * fb[1]
                st[S_MP + i] += -dmt + nu[i] * fb[0]
                out[O_MI + i, d] += dmi
                out[O_ME + i, d] += dme
                out[O_MT + i, d] += dmt
            dhi = dt * k2[K_HI]
            dhe = dt * k2[K_HE]
            dht = dt * k2[K_HT]
            dqm = dt * k2[K_QM]
            dqp = dt * k2[K_QP]
            dw = dt * k2[K_W]
            st[S_UM] += dhi - dhe + dht - dqm - dw + hf * fb[1]
            st[S_UP] += -dht - dqp + hf * fb[0]
            out[O_FBP, d] += fb[0]
            out[O_FBM, d] += fb[1]
            st[S_BURNC] += fb[0] + fb[1]
            # pools: preparation/burning, then transport with the throat flow
            st[S_LIQP] -= fp[0]
            st[S_LIQM] -= fp[1]
            st[S_PREPP] += fp[0] - fb[0]
            st[S_PREPM] += fp[1] - fb[1]
            dliq = dt * k2[K_LIQ]
            dprep = dt * k2[K_PREP]
            # the transported amount cannot exceed what the upstream chamber holds
            if dliq > st[S_LIQP]:
                dliq = st[S_LIQP]
            if -dliq > st[S_LIQM]:
                dliq = -st[S_LIQM]
            if dprep > st[S_PREPP]:
                dprep = st[S_PREPP]
            if -dprep > st[S_PREPM]:
                dprep = -st[S_PREPM]
            st[S_LIQM] += dliq
            st[S_LIQP] -= dliq
            st[S_PREPM] += dprep
            st[S_PREPP] -= dprep
            st[S_MIM] += dliq
            if st[S_MIM] < st[S_LIQM]:
                st[S_MIM] = st[S_LIQM]
            if st[S_MIP] < st[S_LIQP]:
                st[S_MIP] = st[S_LIQP]
            out[O_HI, d] += dhi
            out[O_HE, d] += dhe
            out[O_HT, d] += dht
            out[O_QM, d] += dqm
            out[O_QP, d] += dqp
            out[O_QTM, d] += dqm / k2[K_TM]
            out[O_QTP, d] += dqp / k2[K_TP]
            out[O_W, d] += dw
            # entropy carried by the flows (upstream state at the midpoint)
            for i in range(4):
                mm[i] = mid[S_MM + i]
                mp[i] = mid[S_MP + i]
            Mm = mm[0] + mm[1] + mm[2] + mm[3]
            Mp = mp[0] + mp[1] + mp[2] + mp[3]
            dmi_t = dt * (k2[K_MI] + k2[K_MI + 1] + k2[K_MI + 2] + k2[K_MI + 3])
            dme_t = dt * (k2[K_ME] + k2[K_ME + 1] + k2[K_ME + 2] + k2[K_ME + 3])
            dmt_t = dt * (k2[K_MT] + k2[K_MT + 1] + k2[K_MT + 2] + k2[K_MT + 3])
            s_main = 0.0
            if dmi_t < 0.0 or dme_t > 0.0 or dmt_t < 0.0:
                s_main = mix_s(k2[K_TM], k2[K_PM], mm) / Mm
            if dmi_t != 0.0:
                out[O_SI, d] += dmi_t * (man_i[M_S] if dmi_t > 0.0 else s_main)
            if dme_t != 0.0:
                out[O_SE, d] += dme_t * (s_main if dme_t > 0.0 else man_e[M_S])
            if dmt_t > 0.0:
                out[O_ST, d] += dmt_t * mix_s(k2[K_TP], k2[K_PP], mp) / Mp
            elif dmt_t < 0.0:
                out[O_ST, d] += dmt_t * s_main
            if k2[K_XS] > 0.0:
                # the turbulent exchange swaps equal masses at the throat, so both streams carry their entropy
                # at one pressure there (the chambers' mean): each chamber then books only the thermal and
                # composition mixing of what it receives (>= 0). At its own chamber's pressure, the stream that
                # goes against the pressure difference would bring more entropy than it can keep at the higher
                # pressure: a negative entropy generation there (up to 4 % of a chamber's I with a 60 mm
                # prechamber), the cylinder's sum unchanged
                p_x = 0.5 * (k2[K_PM] + k2[K_PP])
                out[O_ST, d] += dt * k2[K_XS] * (mix_s(k2[K_TP], p_x, mp) / Mp - mix_s(k2[K_TM], p_x, mm) / Mm)
            # ---- friction at the sub-step midpoint
            f_piston = (k2[K_PM] - P[P_PCC]) * P[P_APIST] - P[P_MREC] * omega * omega * k2[K_D2S]
            lir = k2[K_LI] / P[P_LI]
            ler = k2[K_LE] / P[P_LE]
            tq_f += hdeg * friction_torque_parts(FP, phim, omega, k2[K_PM], k2[K_DS], f_piston, lir, ler, fparts)
            # temperature guesses for the next sub-step: one Newton step from the midpoint values
            for i in range(4):
                mm[i] = st[S_MM + i]
                mp[i] = st[S_MP + i]
            st[S_TM], _ = _temperature(st[S_UM], mm, k2[K_TM], 1)
            st[S_TP], _ = _temperature(st[S_UP], mp, k2[K_TP], 1)
        # ---- end of degree: converged temperatures, states, torques
        phi_b = phi_a + 1.0
        for i in range(4):
            mm[i] = st[S_MM + i]
            mp[i] = st[S_MP + i]
        tm, _ = _temperature(st[S_UM], mm, st[S_TM], 3)
        tp, _ = _temperature(st[S_UP], mp, st[S_TP], 3)
        st[S_TM] = tm
        st[S_TP] = tp
        s_b, ds_b, _ = piston_kinematics(phi_b, P[P_RCRANK], P[P_ROD])
        _, ds_a, _ = piston_kinematics(phi_a, P[P_RCRANK], P[P_ROD])
        vm = P[P_VCM] + P[P_APIST] * s_b
        out[O_PM, d] = mix_r(mm) * tm / vm
        out[O_TM, d] = tm
        out[O_VM, d] = vm
        out[O_PP, d] = mix_r(mp) * tp / P[P_VPRE]
        out[O_TP, d] = tp
        out[O_VP, d] = P[P_VPRE]
        for i in range(4):
            out[O_MM + i, d] = mm[i]
            out[O_MP + i, d] = mp[i]
        out[O_LIQM, d] = st[S_LIQM]
        out[O_PREPM, d] = st[S_PREPM]
        out[O_LIQP, d] = st[S_LIQP]
        out[O_PREPP, d] = st[S_PREPP]
        out[O_TQG, d] = out[O_W, d] / DEG
        # reciprocating inertia: T = -m ω² s'' s' integrates exactly to -m ω² Δ(s'²/2)
        out[O_TQI, d] = -P[P_MREC] * omega * omega * 0.5 * (ds_b * ds_b - ds_a * ds_a) / DEG
        out[O_TQF, d] = tq_f
        out[O_NSUB, d] = nsub
        st[S_BURNLAST] = out[O_FBM, d] + out[O_FBP, d]
        if phi_a < P[P_EVO] <= phi_b:
            # EVO: the fuel not burned by now (both chambers, liquid and prepared) leaves with the exhaust
            # gas (counted here, its energy and availability are the exhaust's); nothing enters the next cycle
            out[O_FUEX, d] = st[S_LIQM] + st[S_PREPM] + st[S_LIQP] + st[S_PREPP]
            st[S_LIQM] = st[S_PREPM] = st[S_LIQP] = st[S_PREPP] = 0.0
            st[S_MIM] = st[S_MIP] = 0.0
            out[O_LIQM, d] = out[O_PREPM, d] = out[O_LIQP, d] = out[O_PREPP, d] = 0.0
        if moc and ls[fl.LS_CLOSED] > 0.0 and ls[fl.LS_COPEN] > 0.0 and ls[fl.LS_RHOG] > 0.0:
            _spray_k1(P, st, ls[fl.LS_CDPT] / ls[fl.LS_COPEN], ls[fl.LS_CM], ls[fl.LS_RHOG])
        if phi_b >= 720.0:
            st[S_BURNC] = 0.0


from sim_core.cylinder import combustion as _combustion_mod  # noqa: E402
from sim_core.cylinder import flow as _flow  # noqa: E402
from sim_core.cylinder import friction as _friction  # noqa: E402
from sim_core.cylinder import geometry as _geometry  # noqa: E402
from sim_core.cylinder import heat_transfer as _heat_transfer  # noqa: E402
from sim_core.cylinder import kernel_layout as _layout  # noqa: E402
from sim_core.fuel_system import delivery_valve as _fdv  # noqa: E402
from sim_core.fuel_system import fuel_properties as _fprop  # noqa: E402
from sim_core.fuel_system import hp_pipe_moc as _fpipe  # noqa: E402
from sim_core.fuel_system import injection_shape as _fps  # noqa: E402
from sim_core.fuel_system import injector as _finj  # noqa: E402
from sim_core.fuel_system import pump_chamber as _fpc  # noqa: E402
from sim_core.cylinder import substeps as _substeps_mod  # noqa: E402
from sim_core.numba_cache import guard as _guard  # noqa: E402
from sim_core.properties import thermo as _thermo  # noqa: E402

# the kernels inline the jitted callees of these modules: a change there must recompile them
_guard("cylinder_kernel", [_temperature, _slope, _damp, _rates, _combustion, _spray_k1, _extrapolated, run_block],
       [_combustion_mod, _flow, _friction, _fps, _geometry, _heat_transfer, _layout, _thermo, fl, _fdv, _fprop, _fpipe,
        _finj, _fpc, _substeps_mod])
