"""``bench export BAG --format mdf4|csv [--topics ...] [--out FILE]``: a bag as ASAM MDF4 or CSV.

MDF4: one channel group per topic (time channels on their stamps, per-degree channels with the crank angle
as master), units from the messages; CSV: a folder with one file per topic (bench_labdata.export).
"""
from __future__ import annotations

import sys

HELP = "export a bag to ASAM MDF4 (one channel group per raster) or CSV files, with units"


def add_arguments(p) -> None:
    p.add_argument("bag", help="bag folder (or .mcap)")
    p.add_argument("--format", required=True, choices=("mdf4", "csv"), help="output format")
    p.add_argument("--topics", nargs="+", metavar="TOPIC", help="only these topics (default: all but /clock)")
    p.add_argument("--out", help="output file (mdf4; default BAG.mf4) or folder (csv; default BAG_csv)")


def run(args) -> int:
    from bench_labdata.export import export_bag

    paths = export_bag(args.bag, args.format, args.out, args.topics)
    for p in paths:
        print(p)
    print(f"bench export: {len(paths)} file(s)", file=sys.stderr)
    return 0
