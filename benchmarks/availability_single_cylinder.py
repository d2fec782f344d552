"""Second-law figures and summary of one cylinder against fixed manifolds (cylinder_standalone).

    .venv/bin/python benchmarks/availability_single_cylinder.py [--cycles 4] [--fuel-mg 150] [--rpm 1180]
        [--out runs/availability]

Prints the last cycle's summary (the paper's nominal-point figures beside it) and writes the Fig. 4-7 style
PNGs.  The manifold states are run_fixed's defaults, not the coupled plant's.
"""
from __future__ import annotations

import argparse

from cylinder_standalone import run_fixed

from bench_reports.availability_plots import plot_availability
from sim_core.cylinder.cylinder import Cylinder
from sim_core.second_law.availability import analyse_run, validate_summary

PAPER = {"work_pct": 42.24, "heat_loss_pct": 17.9, "irreversibility_pct": 14.6,
         "main_irreversibility_share_pct": 94.0, "prechamber_heat_loss_share_pct": 8.0,
         "throat_flow_availability_pct": 26.0, "control_volume_rate_expansion_min_deg": 280.0}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=4)
    ap.add_argument("--fuel-mg", type=float, default=150.0)
    ap.add_argument("--rpm", type=float, default=1180.0)
    ap.add_argument("--out", default="runs/availability")
    a = ap.parse_args()
    rec, cyl = run_fixed(n_cycles=a.cycles, fuel_mass_kg=a.fuel_mg * 1e-6, speed_rpm=a.rpm)
    run = analyse_run([rec], initial=Cylinder(cyl.params, cyl.cylinder).initial_output())
    last = run.cycles[cyl.cylinder][-1]
    s = last.summary
    for k in sorted(s):
        ref = f"   (paper {PAPER[k]:g})" if k in PAPER else ""
        print(f"{k:45s} {s[k]:12.5g}{ref}")
    print("checks:", validate_summary(s) or "all pass")
    for p in plot_availability(last, a.out):
        print("wrote", p)


if __name__ == "__main__":
    main()
