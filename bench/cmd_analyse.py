"""``bench analyse RUN_DIR``: second-law analysis of a run written by ``bench run``.

Reads the per-degree cylinder records (results.npz), runs sim_core.second_law.availability on every cylinder, prints
the availability table per chamber and cylinder (last complete cycle of each cylinder, engine mean), and
writes ``RUN_DIR/availability.json`` and the figures (like the paper's Figs. 4-7) to ``RUN_DIR/availability/``.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

HELP = "second-law (availability) analysis of a bench run directory: table, availability.json, figures"

ROWS = (("work_pct", "work"), ("heat_loss_pct", "heat loss"), ("irreversibility_pct", "irreversibility"),
        ("main_irreversibility_pct", "  main chamber"), ("pre_irreversibility_pct", "  prechamber"),
        ("main_irreversibility_share_pct", "main share of irreversibility"),
        ("prechamber_irreversibility_share_pct", "prechamber share of irrev."),
        ("main_heat_loss_pct", "heat loss, main chamber"), ("pre_heat_loss_pct", "heat loss, prechamber"),
        ("prechamber_heat_loss_share_pct", "prechamber share of heat loss"),
        ("combustion_irreversibility_estimate_pct", "  combustion (estimate, sec. 8)"),
        ("throat_flow_availability_pct", "throat flow availability"),
        ("throat_flow_availability_gross_pct", "  gross (sum of |per degree|)"),
        ("exhaust_to_ambient_pct", "exhaust to ambient"), ("cycle_closure_pct", "cycle closure (sum dA)"),
        ("entropy_route_mismatch_pct", "entropy-route mismatch (% of I)"))


def add_arguments(p) -> None:
    p.add_argument("run_dir", help="a directory written by bench run")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")


def run(args) -> int:
    from bench_reports.run_io import read_cylinder_records
    from sim_core.config import ConfigError
    from sim_core.second_law.availability import analyse_run

    run_dir = Path(args.run_dir)
    if not (run_dir / "results.npz").exists():
        raise ConfigError(f"run_dir = {str(run_dir)!r}: no results.npz (not a bench run directory, or "
                          f"record_cycles = 0)")
    records = read_cylinder_records(run_dir)
    analysis = analyse_run(records.values())
    summary = analysis.summary()
    if not summary["cylinders"]:
        print(f"bench analyse: {run_dir}: no complete cylinder cycle in the recorded degrees", file=sys.stderr)
        return 1
    (run_dir / "availability.json").write_text(json.dumps(summary, indent=2, default=float) + "\n")
    cyls = summary["cylinders"]
    print(f"Second-law analysis of {run_dir} (% of injected fuel chemical availability, last complete cycle)")
    print(f"{'':34s}" + "".join(f"  cyl {c}" for c in cyls) + "    mean")
    for key, label in ROWS:
        vals = [cyls[c].get(key, float("nan")) for c in cyls]
        print(f"{label:34s}" + "".join(f"{v:7.2f}" for v in vals) + f"{summary['engine'].get(key, float('nan')):8.2f}")
    if not args.no_figures:
        from bench_reports.availability_plots import plot_availability

        paths = plot_availability(analysis, run_dir / "availability")
        print(f"figures: {len(paths)} PNG files in {run_dir / 'availability'}")
    return 0
