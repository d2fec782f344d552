"""Analysis of measured indicated pressure: per cycle, burned fuel, heat release, mean gas temperature,
MFB 10/50/90, imep and the second-law terms that follow (docs/labdata.md §4 states the assumptions).

Closed system from IVC to EVO: the gas of both chambers (main, volume V_m(φ) of the slider crank, and the
prechamber V_p when its pressure is given; without it the main pressure stands for both), with one mean
temperature T = (p_m V_m + p_p V_p) / (m R(Y)). Trapped mass m at IVC, unless given: by the gas-exchange
analysis of bench_labdata.gas_exchange when the cylinder's intake and exhaust port pressures are measured
(iterated with this closed part for the mass at EVO; a cycle whose pressures it cannot integrate falls back to
the air flow, saying so); otherwise fresh air per cylinder and cycle (measured
air flow / (n_cyl N/120)) + residual gas p V / (R T_exh) at EVC (the exhaust manifold temperature), which
ignores the air blown through in the valve overlap and overstates m on a scavenged engine. Species masses
start as air and change as fuel burns by the stoichiometry of sim_core.properties.thermo (C12H26), which
also supplies u(T, Y) (NASA polynomials, formation included).
Per degree the first law of the closed system

    U(T_k+1, M_k+1) − U(T_k, M_k) = h_f Δm_fb − p̄_m ΔV_m − ΔQ_w,      M_k+1 = M_k + ν Δm_fb

is solved for the burned fuel Δm_fb (h_f: the fuel's enthalpy, so that burning releases LHV); the heat
release is LHV m_fb. Wall heat ΔQ_w by Annand (sim_core.cylinder.heat_transfer, the constants of the
engine config's ``heat_transfer`` section, surfaces as the plant's, radiation from the start of combustion,
MFB 1 % of a first pass, to EVO) at the mean temperature. MFB is m_fb referred to its minimum before its
maximum. Second law (sim_core.second_law.terms, dead state 1 bar, 298.15 K): work W, heat-loss
availability Σ (1 − T0/T) ΔQ_w, charge availability at IVC and EVO, the combustion irreversibility estimate
Σ Δm_fb [a_fch − LHV (1 − T0/T)] (docs/second_law.md §8), and the total irreversibility by balance
I = a_fch m_fb + A_IVC − A_EVO − W − A_Q; all as % of the burned fuel's chemical availability a_fch m_fb.

Optional pre-processing: a zero-phase Savitzky-Golay filter (``filter_deg`` samples, cubic) and pegging
(the trace shifted so that its mean over IVC ± 2° equals ``peg_bar``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bench_labdata import pressure
from bench_labdata.channels import CrankChannel
from bench_labdata.errors import GasExchangeError, LabDataError

TDC_DEG = 180.0


@dataclass(frozen=True)
class Conditions:
    """What the analysis needs besides the traces: engine speed, and the trapped mass or what estimates it."""

    speed_rpm: float
    trapped_mass_kg: float | None = None
    air_flow_kg_s: float | None = None
    exhaust_t_k: float | None = None
    filter_deg: int = 0
    peg_bar: float | None = None
    intake_t_k: float | None = None


@dataclass(frozen=True)
class GasExchange:
    """Measured pressures [bar] over the gas exchange before a cycle's IVC: increasing crank angles from EVO
    of the cycle before (phi − 720) to IVC, the cylinder's (main chamber) and its intake and exhaust ports'."""

    phi_deg: np.ndarray
    cylinder_bar: np.ndarray
    intake_bar: np.ndarray
    exhaust_bar: np.ndarray


def heat_params(engine_file):
    """The Annand constants (``heat_transfer`` section) of the engine config."""
    from sim_core.config import CONFIG_DIR
    from sim_core.run.engine_config import EngineConfig

    return EngineConfig.load(engine_file or CONFIG_DIR / "engine.yaml").heat_transfer


def _prepare(phi, p_bar, cond: Conditions, ivc: float, mode: str = "wrap", peg_shift_bar=None) -> np.ndarray:
    """The trace filtered and pegged, in Pa; ``peg_shift_bar`` (else computed from this trace) is the shift."""
    p = _filtered(p_bar, cond, mode)
    if cond.peg_bar is not None:
        p += _peg_shift_bar(phi, p, cond, ivc) if peg_shift_bar is None else peg_shift_bar
    return p * 1e5


def _filtered(p_bar, cond: Conditions, mode: str) -> np.ndarray:
    p = np.asarray(p_bar, dtype=float).copy()
    if cond.filter_deg and cond.filter_deg > 3:
        from scipy.signal import savgol_filter

        p = savgol_filter(p, int(cond.filter_deg) | 1, 3, mode=mode)
    return p


def _peg_shift_bar(phi, p_bar, cond: Conditions, ivc: float) -> float:
    """The shift that makes the mean over IVC ± 2 degCA equal ``peg_bar`` (0 without pegging)."""
    if cond.peg_bar is None:
        return 0.0
    return float(cond.peg_bar - p_bar[np.abs(phi - ivc) <= 2.0].mean())


def trapped_mass_kg(cond: Conditions, geom, p_evc_pa: float) -> float:
    if cond.trapped_mass_kg is not None:
        return cond.trapped_mass_kg
    if cond.air_flow_kg_s is None or cond.exhaust_t_k is None:
        raise LabDataError("pressure analysis: the trapped mass needs either trapped_mass_kg or both the air flow "
                           "(air_flow_kg_s) and the exhaust manifold temperature (exhaust_manifold_t_k)")
    from sim_core.cylinder.cylinder import AIR_Y
    from sim_core.properties import thermo

    air = cond.air_flow_kg_s / (geom.n_cylinders * cond.speed_rpm / 120.0)
    v_evc = geom.main_volume(geom.evc_deg) + geom.prechamber_volume_m3
    return air + p_evc_pa * v_evc / (thermo.mix_r(AIR_Y) * cond.exhaust_t_k)


def _gas_exchange_mass(ge: GasExchange, cond: Conditions, geom, m0: float, closed_pass, engine_file,
                       peg_shift_bar: float) -> float:
    """The trapped mass iterated between the closed part (mass at EVO for a trapped mass) and the gas
    exchange (trapped mass for a mass at EVO) until it changes by < 1e-5; the cylinder trace pegged by the
    cycle's own shift."""
    from bench_labdata import gas_exchange

    if cond.intake_t_k is None or cond.exhaust_t_k is None:
        raise LabDataError("pressure analysis: the gas-exchange analysis needs the intake and the exhaust manifold "
                           "temperatures (intake_manifold_t_k, exhaust_manifold_t_k)")
    valves, lin = gas_exchange.valve_setup(engine_file)
    p_cyl = _prepare(ge.phi_deg, ge.cylinder_bar, cond, geom.ivc_deg, "interp", peg_shift_bar)
    p_int, p_exh = np.asarray(ge.intake_bar, dtype=float) * 1e5, np.asarray(ge.exhaust_bar, dtype=float) * 1e5
    for _ in range(8):
        masses_evo = closed_pass(m0)
        m_evo = float(masses_evo.sum())
        m1 = gas_exchange.trapped_mass_kg(ge.phi_deg, p_cyl, p_int, p_exh, cond.intake_t_k, cond.exhaust_t_k, m_evo,
                                          masses_evo / m_evo, geom, valves, cond.speed_rpm, lin)
        converged = abs(m1 - m0) < 1e-5 * m0
        m0 = m1
        if converged:
            return m0
    raise GasExchangeError(f"gas-exchange analysis: the trapped mass did not converge (last {m0 * 1e6:.1f} mg)")


def _wall_heat_w(p_m, p_p, t, y, phi, geom, ht, omega, radiating: bool, with_pre: bool) -> float:
    from sim_core.cylinder.heat_transfer import annand_coefficient, surface_heat_rate
    from sim_core.properties import thermo

    r, cp = thermo.mix_r(y), thermo.mix_cp(t, y)
    sp = geom.mean_piston_speed(omega)
    c = ht.c_radiation if radiating else 0.0
    h = annand_coefficient(p_m / (r * t), t, cp, sp, geom.bore_m, ht.a_main, ht.b)
    a_end = geom.piston_area_m2
    q = (surface_heat_rate(h, c, t, math.pi * geom.bore_m * geom.liner_height(phi), ht.liner_t_k)
         + surface_heat_rate(h, c, t, a_end, ht.liner_t_k + ht.piston_dt_k)
         + surface_heat_rate(h, c, t, a_end, ht.liner_t_k + ht.head_dt_k))
    if with_pre:
        d = geom.prechamber_diameter_m
        hp = annand_coefficient(p_p / (r * t), t, cp, sp, d, ht.a_pre, ht.b)
        q += surface_heat_rate(hp, c, t, geom.prechamber_wall_area_m2, ht.liner_t_k + ht.pre_dt_k)
    return q


def _first_law(phi, pm, pp, vm, vp, m0, geom, ht, omega, rad_from_deg, with_pre):
    """Per-degree burned fuel, wall heat, temperature and species masses over the closed part."""
    from sim_core.cylinder.cylinder import AIR_Y
    from sim_core.properties import thermo

    nu, hf, lhv = thermo.FUEL_STOICH_KG_PER_KG, thermo.FUEL_H_J_PER_KG, thermo.LHV_J_PER_KG
    n = len(phi)
    pv = pm * vm + pp * vp
    masses = np.empty((n, 4))
    masses[0] = AIR_Y * m0
    t = np.empty(n)
    t[0] = pv[0] / thermo.mix_r(masses[0])
    dm, qw = np.zeros(n), np.zeros(n)
    dt_per_deg = math.pi / 180.0 / omega
    for k in range(n - 1):
        mk = masses[k]
        y = mk / mk.sum()
        q = _wall_heat_w(pm[k], pp[k], t[k], y, phi[k], geom, ht, omega, phi[k] >= rad_from_deg, with_pre)
        qn = _wall_heat_w(pm[k + 1], pp[k + 1], t[k], y, phi[k + 1], geom, ht, omega, phi[k + 1] >= rad_from_deg,
                          with_pre)
        dq = 0.5 * (q + qn) * dt_per_deg * (phi[k + 1] - phi[k])
        work = 0.5 * (pm[k] + pm[k + 1]) * (vm[k + 1] - vm[k])
        u0 = thermo.mix_u(t[k], mk)
        x = 0.0
        for _ in range(6):      # f(x) = U(T(x), M(x)) - U_k - h_f x + W + Q_w ; df/dx ~ -LHV
            m1 = mk + nu * x
            t1 = pv[k + 1] / thermo.mix_r(m1)
            f = thermo.mix_u(t1, m1) - u0 - hf * x + work + dq
            x += f / lhv
        masses[k + 1] = mk + nu * x
        t[k + 1] = pv[k + 1] / thermo.mix_r(masses[k + 1])
        dm[k + 1], qw[k + 1] = x, dq
    return dm, qw, t, masses


def analyse_cycle(phi, p_main_bar, cond: Conditions, geom=None, ht=None, p_pre_bar=None, engine_file=None,
                  gas_exchange: GasExchange | None = None) -> dict:
    """The analysis of one cycle (phi in [0, 720) at 1 degCA, pressures in bar); with ``gas_exchange`` (and
    no given trapped mass) the trapped mass comes from the gas-exchange analysis, or, where this cycle's
    pressures defeat it (GasExchangeError), from the air flow, the row's ``gas_exchange_error`` saying why."""
    from sim_core.properties import thermo
    from sim_core.second_law.terms import (
        DeadState,
        chamber_availability,
        combustion_irreversibility_estimate,
        fuel_chemical_availability,
    )

    geom = geom or pressure.geometry(engine_file)
    ht = ht or heat_params(engine_file)
    phi = np.asarray(phi, dtype=float)
    ivc, evo = geom.ivc_deg, geom.evo_deg
    peg_shift = _peg_shift_bar(phi, _filtered(p_main_bar, cond, "wrap"), cond, ivc)
    pm_all = _prepare(phi, p_main_bar, cond, ivc, peg_shift_bar=peg_shift)
    pp_all = _prepare(phi, p_pre_bar, cond, ivc) if p_pre_bar is not None else pm_all
    metrics = pressure.cycle_metrics(phi, pm_all * 1e-5, geom)
    sel = (phi >= ivc) & (phi <= evo)
    if sel.sum() < 0.9 * (evo - ivc):
        raise LabDataError(f"pressure analysis: the cycle has {int(sel.sum())} samples between IVC and EVO")
    ph, pm, pp = phi[sel], pm_all[sel], pp_all[sel]
    vm = pressure.main_volume_m3(ph, geom)
    vp = np.full_like(vm, geom.prechamber_volume_m3)
    evc_p = float(np.interp(geom.evc_deg, phi, pm_all))
    omega = cond.speed_rpm * math.pi / 30.0
    with_pre = geom.prechamber_volume_m3 > 0.0     # its walls lose heat whether or not its pressure is measured
    method, gas_exchange_error = None, None
    if cond.trapped_mass_kg is None and gas_exchange is not None:
        from sim_core.cylinder.cylinder import AIR_Y

        t_in = cond.intake_t_k if cond.intake_t_k is not None else 300.0
        guess = pm[0] * (vm[0] + vp[0]) / (thermo.mix_r(AIR_Y) * t_in)     # start: the charge at intake temperature
        try:
            m0 = _gas_exchange_mass(gas_exchange, cond, geom, guess, lambda m: _first_law(
                ph, pm, pp, vm, vp, m, geom, ht, omega, np.inf, with_pre)[3][-1], engine_file, peg_shift)
            method = "gas_exchange"
        except GasExchangeError as e:     # this cycle's pressures: the air-flow estimate, saying why
            gas_exchange_error = str(e)
    if method is None:
        try:
            m0 = trapped_mass_kg(cond, geom, evc_p)
        except LabDataError as e:
            if gas_exchange_error is None:
                raise
            raise LabDataError(f"{gas_exchange_error}; the air-flow estimate instead: {e}") from e
        method = "given" if cond.trapped_mass_kg is not None else "air_flow"
    dm, qw, t, masses = _first_law(ph, pm, pp, vm, vp, m0, geom, ht, omega, np.inf, with_pre)
    mfb1 = _mfb(ph, np.cumsum(dm), (0.01,))["mfb1_deg"] + TDC_DEG
    dm, qw, t, masses = _first_law(ph, pm, pp, vm, vp, m0, geom, ht, omega, mfb1, with_pre)
    cum = np.cumsum(dm)
    k_max = int(np.argmax(cum))
    k_min = int(np.argmin(cum[:k_max + 1]))
    burned = float(cum[k_max] - cum[k_min])
    dead = DeadState()
    a_fch = fuel_chemical_availability()
    a_fuel = a_fch * burned
    p_mix = (pm * vm + pp * vp) / (vm + vp)
    a_charge = chamber_availability(t[[0, -1]], p_mix[[0, -1]], (vm + vp)[[0, -1]], masses[[0, -1]], dead)
    work = float(np.sum(0.5 * (pm[1:] + pm[:-1]) * np.diff(vm)))
    a_heat = float(np.sum((1.0 - dead.t0_k / t) * qw))
    i_comb = float(np.sum(combustion_irreversibility_estimate(dm[k_min + 1:k_max + 1], t[k_min + 1:k_max + 1], dead, a_fch)))
    i_total = a_fuel + float(a_charge[0] - a_charge[1]) - work - a_heat
    pct = (lambda x: 100.0 * x / a_fuel) if a_fuel > 0 else (lambda x: float("nan"))
    return {**metrics, **_mfb(ph, cum), "trapped_mass_mg": m0 * 1e6, "trapped_mass_method": method,
            "gas_exchange_error": gas_exchange_error,
            "burned_fuel_mg": burned * 1e6,
            "heat_release_j": burned * thermo.LHV_J_PER_KG, "wall_heat_j": float(qw.sum()),
            "closed_work_j": work, "t_max_k": float(t.max()), "t_max_angle_deg": float(ph[int(np.argmax(t))] - TDC_DEG),
            "work_pct": pct(work), "heat_loss_availability_pct": pct(a_heat),
            "charge_availability_ivc_pct": pct(float(a_charge[0])), "charge_availability_evo_pct": pct(float(a_charge[1])),
            "irreversibility_pct": pct(i_total), "combustion_irreversibility_estimate_pct": pct(i_comb),
            "_curves": {"phi_deg": ph, "mfb": (cum - cum[k_min]) / burned if burned > 0 else cum * 0, "t_k": t}}


def analyse_cycle_pair(phi, p_main_bar, pre, cond: Conditions, geom, ht, gas_exchange=None, engine_file=None) -> dict:
    """``analyse_cycle`` of one main-chamber cycle with the prechamber's (``(phi, p_bar)`` or None) interpolated
    onto its angles; ``prechamber_pressure`` says which was used."""
    pp = None if pre is None else np.interp(phi, pre[0], pre[1])
    return {"prechamber_pressure": pp is not None,
            **analyse_cycle(phi, p_main_bar, cond, geom, ht, pp, engine_file, gas_exchange)}


def gas_exchange_of(main: CrankChannel, intake: CrankChannel, exhaust: CrankChannel, c: int, geom,
                    cycles: set) -> GasExchange | None:
    """The gas exchange before IVC of cycle ``c`` (``GasExchange``): EVO onwards of cycle c − 1 and cycle c up
    to IVC, the port pressures interpolated onto the cylinder's angles. Cycle c − 1 not complete in all
    three channels (``cycles``): cycle c's own exhaust and intake strokes stand for it (steady running)."""
    prev = c - 1 if c - 1 in cycles else c
    return gas_exchange_between([ch.of_cycle(prev) for ch in (main, intake, exhaust)],
                                [ch.of_cycle(c) for ch in (main, intake, exhaust)], geom)


def gas_exchange_between(before, cycle, geom) -> GasExchange:
    """``GasExchange`` from EVO of ``before`` to IVC of ``cycle``, each [(phi, p_bar) of the cylinder, its intake
    port, its exhaust port] over one cycle (phi in [0, 720)); the ports interpolated onto the cylinder's angles."""
    parts = []
    for (main, intake, exhaust), keep, shift in ((before, lambda a: a >= geom.evo_deg, -720.0),
                                                 (cycle, lambda a: a <= geom.ivc_deg, 0.0)):
        phi, p = main
        sel = keep(phi)
        parts.append((phi[sel] + shift, p[sel], np.interp(phi[sel], *intake), np.interp(phi[sel], *exhaust)))
    return GasExchange(*(np.concatenate([a[j] for a in parts]) for j in range(4)))


def _mfb(phi, cum, fractions=(0.1, 0.5, 0.9)) -> dict[str, float]:
    return pressure.mfb_angles(phi, cum, fractions)


RESULT_KEYS = ("pmax_bar", "pmax_angle_deg", "imep_bar", "mfb10_deg", "mfb50_deg", "mfb90_deg", "burned_fuel_mg",
               "heat_release_j", "wall_heat_j", "t_max_k", "trapped_mass_mg", "work_pct", "heat_loss_availability_pct",
               "irreversibility_pct", "combustion_irreversibility_estimate_pct")


def analyse_paths(lab, map, out=None, engine_file=None, speed_rpm=None, trapped_mass_mg=None, filter_deg=0,
                  peg_bar=None, tdc_offset_deg=0.0) -> dict:
    """``bench analyse-pressure``: every complete cycle of every mapped main-chamber pressure channel of the
    lab file(s), with the mapped prechamber pressure of the same cylinder when there is one. Speed, air
    flow and exhaust manifold temperature are the means of the mapped time channels (speed_rpm,
    air_flow_kg_s, exhaust_manifold_t_k) unless given; ``tdc_offset_deg`` (lab angle = true + offset, as
    ``bench compare`` fits it) is taken off the lab angles. Writes ``out/pressure_analysis.json`` (and
    ``pressure_analysis.png``) when ``out`` is given; returns {channel: [per-cycle dict]}."""
    import json
    from pathlib import Path

    from bench_labdata.align import complete_cycles
    from bench_labdata.channel_map import apply_map, load_map
    from bench_labdata.channels import CrankChannel
    from bench_labdata.readers import read_labs

    cmap = load_map(map)
    m = apply_map(cmap, read_labs(lab))
    if tdc_offset_deg:
        for k, ch in m.crank.items():
            phi = ch.crank_deg - tdc_offset_deg
            wrap = np.floor(phi / 720.0).astype(np.int64)
            m.crank[k] = CrankChannel(ch.name, ch.unit, ch.cycle + wrap, phi - 720.0 * wrap, ch.values, ch.comment)
    mains = sorted(n for n in m.crank if n.endswith("_main_p"))
    if not mains:
        raise LabDataError(f"{cmap.path}: maps no main-chamber pressure channel (cyl<i>_main_p)")

    def mean_of(name):
        return float(np.mean(m.time[name].values)) if name in m.time else None

    # conditions are means over the whole record: meant for steady operation
    speed = speed_rpm if speed_rpm is not None else mean_of("speed_rpm")
    if speed is None:
        raise LabDataError("pressure analysis: no engine speed (map a speed_rpm channel or give --speed-rpm)")
    cond = Conditions(speed, None if trapped_mass_mg is None else trapped_mass_mg * 1e-6, mean_of("air_flow_kg_s"),
                      mean_of("exhaust_manifold_t_k"), filter_deg, peg_bar, mean_of("intake_manifold_t_k"))
    geom, ht = pressure.geometry(engine_file), heat_params(engine_file)
    results, curves = {}, {}
    for name in mains:
        ch, pre = m.crank[name], m.crank.get(name.replace("_main_", "_pre_"))
        ports = [m.crank.get(name.replace("_main_", f"_{port}_")) for port in ("intake", "exhaust")]
        with_ports = set(complete_cycles(ch)).intersection(*(complete_cycles(p) for p in ports)) \
            if None not in ports else set()
        rows = []
        for c in complete_cycles(ch):
            ge = gas_exchange_of(ch, *ports, c, geom, with_ports) if c in with_ports else None
            r = analyse_cycle_pair(*ch.of_cycle(c), pre.of_cycle(c) if pre is not None and c in complete_cycles(pre)
                                   else None, cond, geom, ht, ge, engine_file)
            curves[(name, c)] = r.pop("_curves")
            rows.append({"cycle": c, **r})
        if not rows:
            raise LabDataError(f"channel {name}: no complete cycle in the lab data")
        results[name] = rows
    summary = {"conditions": {"speed_rpm": cond.speed_rpm, "trapped_mass_kg": cond.trapped_mass_kg,
                              "air_flow_kg_s": cond.air_flow_kg_s, "exhaust_t_k": cond.exhaust_t_k,
                              "intake_t_k": cond.intake_t_k,
                              "filter_deg": filter_deg, "peg_bar": peg_bar, "tdc_offset_deg": tdc_offset_deg}, "channels": results}
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "pressure_analysis.json").write_text(json.dumps(summary, indent=2, default=float) + "\n")
        _plot(curves, out / "pressure_analysis.png")
    return summary


def _plot(curves, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    shown = list(curves.items())[-8:]           # the last 8 cycles (of the last channel) at most
    for (name, c), cv in shown:
        a1.plot(cv["phi_deg"] - TDC_DEG, cv["mfb"], lw=1, label=f"{name} cycle {c}")
        a2.plot(cv["phi_deg"] - TDC_DEG, cv["t_k"], lw=1)
    a1.set_ylabel("mass fraction burned")
    a2.set_ylabel("mean gas temperature [K]")
    a2.set_xlabel("crank angle [deg after firing TDC]")
    a1.legend(fontsize=7)
    for a in (a1, a2):
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
