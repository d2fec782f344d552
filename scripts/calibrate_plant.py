"""Diagnostics for calibrating the plant constants against the paper's facts (no fitting is automatic).

Runs steady states through ``sim_core.run.scenarios`` and prints, per point, what the calibration looks at:
torque, power, bsfc, boost, T/C speed, rack and fuel, plus the in-cylinder split that explains them
(cylinder 1: indicated efficiency, gross/pumping work, wall heat of each chamber, burn angles, air-fuel ratio; exhaust
temperature).  Targets (SAE 2005-01-1131 Table 1, Fig. 2; MODEL.md): full load 1520 N m @ 1250 rpm,
236 kW @ 1500 rpm, rated fuel ~205 mg/cycle/cyl, bsfc 160-240 g/kWh, boost 1.0-1.7 bar abs, T/C <= 45 000 rpm.

Usage: python scripts/calibrate_plant.py [--point RPM:LOAD ...] [--set key=value ...]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from sim_core.config import CONFIG_DIR  # noqa: E402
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
    if with_availability:
        from sim_core.second_law.availability import analyse_run
        recs = [b.cylinders[j] for b in r.plant.recorded_blocks() for j in range(6)]
        eng = analyse_run(recs).summary()["engine"]
        out["availability"] = {k: eng.get(k) for k in (
            "work_pct", "heat_loss_pct", "irreversibility_pct", "main_irreversibility_share_pct",
            "prechamber_heat_loss_share_pct", "throat_flow_availability_pct", "pre_fuel_availability_pct",
            "cycle_closure_pct")}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--point", action="append", default=[], help="RPM:LOAD_PCT (default 1250:100 1500:100 1180:75)")
    ap.add_argument("--set", dest="sets", action="append", default=[])
    ap.add_argument("--availability", action="store_true", help="also the second-law table (engine mean)")
    args = ap.parse_args()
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
        if "availability" in d:
            print(f"{'':17s}" + "  ".join(f"{k} {v:.2f}" for k, v in d["availability"].items() if v is not None),
                  flush=True)


if __name__ == "__main__":
    main()
