"""Diagnostics and the multi-point fit of the plant constants against the paper's facts.

Runs steady states through ``sim_core.run.scenarios`` and prints, per point, what the calibration looks at:
torque, power, bsfc, boost, T/C speed, rack and fuel, plus the in-cylinder split that explains them
(cylinder 1: indicated efficiency, gross/pumping work, wall heat of each chamber, burn angles, air-fuel ratio; exhaust
temperature).  Targets (SAE 2005-01-1131 Table 1, Fig. 2; MODEL.md): full load 1520 N m @ 1250 rpm,
236 kW @ 1500 rpm, rated fuel ~205 mg/cycle/cyl, bsfc 160-240 g/kWh, boost 1.0-1.7 bar abs, T/C <= 45 000 rpm.

Usage: python scripts/calibrate_plant.py [--point RPM:LOAD ...] [--set key=value ...] [--availability]
       python scripts/calibrate_plant.py --fit [--max-evals N] [--write]   (scripts/calibration_fit.py)
       python scripts/calibrate_plant.py --load-trend
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from sim_core.config import CONFIG_DIR  # noqa: E402
from sim_core.measures.burn_figures import breathing_figures, burn_figures, cylinder_cycle, warmup_figures  # noqa: E402
from sim_core.second_law.terms import fuel_chemical_availability  # noqa: E402
from sim_core.run.scenario_config import load_scenario  # noqa: E402
from sim_core.run.scenarios import run_scenario  # noqa: E402

LHV = 42.5e6


def diagnose(rpm: float, load: float, sets: list[str], with_availability: bool = False) -> dict:
    ls = load_scenario(CONFIG_DIR / "scenarios" / "steady.yaml",
                       [f"speed_rpm={rpm}", f"load_pct={load}", "record_cycles=2"] + sets)
    r = run_scenario(ls)
    s = r.last
    pd = r.plant.per_degree()
    i = 1
    ph = pd[f"cyl{i}.crank_angle_deg"]
    fuel = pd[f"cyl{i}.fuel_injected_kg"].sum()
    burn = pd[f"cyl{i}.main_fuel_burned_kg"] + pd[f"cyl{i}.pre_fuel_burned_kg"]
    order = np.argsort(ph)
    cb = np.cumsum(burn[order]) / max(burn.sum(), 1e-30)
    angles = [float(ph[order][min(np.searchsorted(cb, f), len(cb) - 1)]) for f in (0.1, 0.5, 0.9)]
    w = pd[f"cyl{i}.work_j"]
    hp = (ph >= 0) & (ph < 360)
    fuel_j = max(fuel * LHV, 1e-30)
    air = pd[f"cyl{i}.intake_mass_kg"].sum()
    out = {
        "rpm": rpm, "load": load, "torque": s["torque_nm"], "power": s["power_kw"], "bmep": s["bmep_bar"],
        "imep": s["imep_bar"], "fmep": s["fmep_bar"], "bsfc": s["bsfc_g_per_kwh"], "boost": s["boost_bar"],
        "p_exh": s["exhaust_bar"], "tc": s["tc_speed_rpm"], "rack": s["rack_mm"], "fuel_mg": s["fuel_mg_per_cyl"],
        "eta_i": w.sum() / fuel_j, "eta_gross": w[hp].sum() / fuel_j, "q_main": pd[f"cyl{i}.main_heat_j"].sum() / fuel_j,
        "q_pre": pd[f"cyl{i}.pre_heat_j"].sum() / fuel_j, "burn10_50_90": angles, "afr": air / max(fuel, 1e-30),
        "burned_frac": burn.sum() / max(fuel, 1e-30), "t_exh": float(np.mean(pd["air.exhaust_t_k"])),
        "pmax": s["pmax_main_bar"], "pmax_pre": s["pmax_pre_bar"], "converged": r.converged,
        "cycles": r.steady_cycles,
    }
    out["burn"] = burn_figures(cylinder_cycle(pd, i), fuel_chemical_availability())
    out["pmep"] = s.get("pmep_bar", float("nan"))
    out["unburned_pct"] = s.get("fuel_unburned_at_evo_pct", float("nan"))
    out["breathing"] = breathing_figures(pd, i, r.plant.vd)
    out["warmup"] = warmup_figures(r.plant)
    if with_availability:
        from sim_core.second_law.availability import analyse_run
        recs = [b.cylinders[j] for b in r.plant.recorded_blocks() for j in range(6)]
        ana = analyse_run(recs)
        eng = ana.summary()["engine"]
        out["availability"] = {k: eng.get(k) for k in (
            "work_pct", "heat_loss_pct", "irreversibility_pct", "main_irreversibility_share_pct",
            "prechamber_heat_loss_share_pct", "throat_flow_availability_pct", "pre_fuel_availability_pct",
            "cycle_closure_pct")}
        out["availability"]["main_irreversibility_pct"] = eng.get("main_irreversibility_pct")
        out["availability"]["pre_irreversibility_pct"] = eng.get("pre_irreversibility_pct")
        mins = [c.summary["control_volume_rate_expansion_min_deg"] for cyc in ana.cycles.values() for c in cyc]
        out["availability"]["rate_min_deg"] = float(np.mean(mins)) if mins else float("nan")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--point", action="append", default=[], help="RPM:LOAD_PCT (default 1250:100 1500:100 1180:75)")
    ap.add_argument("--set", dest="sets", action="append", default=[])
    ap.add_argument("--availability", action="store_true", help="also the second-law table (engine mean)")
    ap.add_argument("--fit", action="store_true", help="multi-point least-squares fit (scripts/calibration_fit.py)")
    ap.add_argument("--max-evals", type=int, default=40, help="--fit: model evaluations at most")
    ap.add_argument("--write", action="store_true",
                    help="--fit: write the fitted values into config/engine.yaml and the table into docs/validation.md")
    ap.add_argument("--load-trend", action="store_true",
                    help="1180 rpm, 10/25/50/75/100 %%: prechamber fuel share and both chambers' irreversibilities")
    args = ap.parse_args()
    if args.fit:
        return run_fit(args)
    if args.load_trend:
        return load_trend(args.sets)
    points = args.point or ["1250:100", "1500:100", "1180:75"]
    for pt in points:
        rpm, load = (float(x) for x in pt.split(":"))
        d = diagnose(rpm, load, args.sets, args.availability)
        print(f"{rpm:6.0f} rpm {load:5.1f} %: T {d['torque']:7.1f} N m  P {d['power']:6.1f} kW  bmep {d['bmep']:5.2f}  "
              f"imep {d['imep']:5.2f}  fmep {d['fmep']:4.2f}  bsfc {d['bsfc']:6.1f}  boost {d['boost']:5.3f}  "
              f"p_exh {d['p_exh']:5.3f}  T/C {d['tc']:6.0f}  rack {d['rack']:6.3f}  fuel {d['fuel_mg']:6.1f} mg  "
              f"({d['cycles']} cycles, converged {d['converged']})")
        print(f"{'':17s}eta_i {d['eta_i']:.3f} (gross {d['eta_gross']:.3f})  heat main {d['q_main']:.3f} pre "
              f"{d['q_pre']:.3f}  burn 10/50/90 % at {d['burn10_50_90']}  burned {d['burned_frac']:.3f}  "
              f"AFR {d['afr']:.1f}  T_exh {d['t_exh']:.0f} K  pmax {d['pmax']:.0f}/{d['pmax_pre']:.0f} bar",
              flush=True)
        b = d["burn"]
        print(f"{'':17s}SOI {b['soi_deg']:.1f}  SOI->1 % {b['soi_to_burn_01_deg']:.1f}  10/50/90 % "
              f"{b['burn_10_deg']:.1f}/{b['burn_50_deg']:.1f}/{b['burn_90_deg']:.1f} (10-90 {b['burn_10_90_deg']:.1f})  "
              f"SOC pre/main {b['pre_soc_deg']:.1f}/{b['main_soc_deg']:.1f}  pmax {b['pmax_main_bar']:.0f} bar at "
              f"{b['pmax_main_atdc_deg']:.0f} aTDC  Tpeak pre/main {b['pre_peak_t_k']:.0f}/{b['main_peak_t_k']:.0f}  "
              f"fuel rate peak {b['fuel_availability_rate_peak_j_per_deg']:.0f} J/deg  pre share "
              f"{b['pre_fuel_share_pct']:.1f} %  unburned@EVO {b['unburned_at_evo_pct']:.2f} %", flush=True)
        wu = d["warmup"]
        print(f"{'':17s}warm-up: max pmax {wu['pmax_max_bar']:.1f} bar = {wu['pmax_ratio']:.3f} x converged, "
              f"misfires {wu['misfires']}", flush=True)
        br = d["breathing"]
        print(f"{'':17s}exhaust BDC: cylinder {br['p_bdc_bar']:.3f} bar, manifold {br['p_exh_bdc_bar']:.3f} bar; "
              f"pmep {br['pmep_bar']:.3f} bar", flush=True)
        if "availability" in d:
            print(f"{'':17s}" + "  ".join(f"{k} {v:.2f}" for k, v in d["availability"].items() if v is not None),
                  flush=True)


def run_fit(args) -> None:
    import calibration_fit as cf

    from sim_core.config import read_yaml

    tree = read_yaml(CONFIG_DIR / "engine.yaml")

    def get(key):
        node = tree
        for part in key.split("."):
            node = node[part]
        return float(node)

    start = {f.key: get(f.key) for f in cf.FREE}
    for item in args.sets:                       # --set of a fitted constant: the fit starts there
        k, _, v = item.partition("=")
        if k in start:
            start[k] = float(v)
    print("fit from", start, flush=True)
    values, figs, message, nfev = cf.fit(start, lambda *a, **k: diagnose(*a, **k), args.max_evals)
    print(f"least_squares: {message} ({nfev} evaluations); best:", flush=True)
    for k, v in values.items():
        print(f"  {k} = {v:.4g}")
    tab = cf.table(figs)
    print(tab)
    if args.write:
        cf.write_config(values, CONFIG_DIR / "engine.yaml",
                        "fitted (scripts/calibrate_plant.py --fit, issue 11) to every target of docs/validation.md "
                        "'Multi-point calibration' at once")
        fitted = "\n".join(f"- `{k}` = {v:.4g}" for k, v in values.items())
        cf.write_doc(f"Fitted constants ({nfev} evaluations, `{message}`):\n{fitted}\n\n{tab}",
                     Path(__file__).resolve().parent.parent / "docs" / "validation.md")
        print("wrote config/engine.yaml and docs/validation.md")


def load_trend(sets: list[str]) -> None:
    """Prechamber share of the burned fuel and both chambers' irreversibilities vs load at 1180 rpm."""
    rows = ["| load % | fuel mg/cyl | prechamber share of burned fuel % | main irreversibility % | "
            "prechamber irreversibility % | unburned at EVO % |", "|---|---|---|---|---|---|"]
    for load in (10, 25, 50, 75, 100):
        d = diagnose(1180.0, float(load), sets, with_availability=True)
        a = d["availability"]
        rows.append(f"| {load} | {d['fuel_mg']:.1f} | {d['burn']['pre_fuel_share_pct']:.1f} | "
                    f"{a['main_irreversibility_pct']:.2f} | {a['pre_irreversibility_pct']:.2f} | "
                    f"{d['burn']['unburned_at_evo_pct']:.2f} |")
        print(rows[-1], flush=True)
    print("\n".join(rows))


if __name__ == "__main__":
    main()
