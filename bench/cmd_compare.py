"""``bench compare RUN_OR_BAG LAB [LAB...] --map MAP [--out DIR] [--tolerances FILE]``: score a run against lab data.

Reads a bench run directory or bag and a lab file (CSV, MDF4, bag), maps the lab channels (config/labdata/
*.yaml), aligns time and crank angle, prints the score table and writes comparison.json and report.html
(bench_labdata.compare). Exit 0 when every declared tolerance holds, 1 when one is exceeded, 2 on bad input.
"""
from __future__ import annotations

import sys
from pathlib import Path

HELP = "compare a bench run or bag with lab data (CSV, MDF4, bag): errors, pressure metrics, report; exit 1 over tolerance"


def add_arguments(p) -> None:
    p.add_argument("run_or_bag", help="a bench run directory (bench run) or a bag (bench up)")
    p.add_argument("lab", nargs="+", help="lab measurement: .csv, .mf4 or a bag (several files: one measurement)")
    p.add_argument("--map", required=True, help="channel map (config/labdata/*.yaml)")
    p.add_argument("--out", help="output directory (default: <lab file stem>_comparison beside the run)")
    p.add_argument("--tolerances", help="YAML file of tolerances (exit 1 when one is exceeded)")
    p.add_argument("--no-figures", action="store_true", help="write comparison.json only")


def run(args) -> int:
    from bench_labdata.compare import compare_paths, score_table

    out = Path(args.out) if args.out else Path(args.run_or_bag).parent / f"{Path(args.lab[0]).stem}_comparison"
    result = compare_paths(args.run_or_bag, args.lab, args.map, out, args.tolerances, figures=not args.no_figures)
    print(score_table(result))
    print(f"bench compare: {result.json_path}" + (f", {result.report_path}" if result.report_path else ""),
          file=sys.stderr)
    return 0 if result.ok else 1
