"""``bench study SPEC.yaml [--out DIR] [--workers N | --cluster ADDRESS]``: a parametric study.

Each point of the study file (``config/studies/*.yaml``; format in ``bench_studies.spec``) is what
``bench run SCENARIO --set ... --analyse`` computes; points run on a local process pool (``--workers``,
default: the number of CPUs) or on a Dask distributed cluster (``--cluster tcp://HOST:PORT`` or a scheduler
file); finished points are cached by content hash under ``DIR/points`` and reused when the study is run again.
Writes ``DIR/study.csv``, ``DIR/study.json`` and ``DIR/figures/*.png``; prints the headline table on stdout.
Exit code 1 when a point failed (the others are complete), 2 for a bad study file.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

HELP = "run a parametric study (points in parallel, cached): study.csv, study.json, figures like Figs. 8-10"


def add_arguments(p) -> None:
    p.add_argument("spec", help="study file (config/studies/*.yaml)")
    p.add_argument("--out", metavar="DIR", help="study directory (default ./runs/studies/<study name>)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N", default=None,
                       help="local worker processes (default: the number of CPUs; 1 = in this process)")
    where.add_argument("--cluster", metavar="ADDRESS",
                       help="Dask distributed scheduler address (tcp://host:8786) or scheduler file (*.json)")
    p.add_argument("--retry-failed", action="store_true", help="rerun points that failed in an earlier run")
    p.add_argument("--no-run-dirs", action="store_true",
                   help="do not keep each point's full run directory (points/<key>/run)")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")


def _f(v) -> str:
    return "     -" if v is None else f"{v:6.2f}"


def run(args) -> int:
    from bench_studies.point import headline
    from bench_studies.spec import load_spec
    from bench_studies.study import run_study
    from sim_core.config import ConfigError

    spec = load_spec(args.spec)
    if args.workers is not None and args.workers < 1:
        raise ConfigError(f"--workers = {args.workers!r}: must be >= 1")
    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    out = Path(args.out) if args.out else Path("runs") / "studies" / spec.name
    n = len(spec.points())
    where = f"Dask cluster {args.cluster}" if args.cluster else (
        "this process" if workers == 1 else f"{workers} local worker processes")
    print(f"bench study: {spec.title}: {n} points on {where} -> {out}", file=sys.stderr)
    outcome = run_study(spec, out, workers=workers, cluster=args.cluster, retry_failed=args.retry_failed,
                        keep_runs=not args.no_run_dirs, figures=not args.no_figures)
    print(f"bench study: {outcome.ran} points computed, {outcome.reused} reused from {out / 'points'}",
          file=sys.stderr)
    print(f"{spec.title} (engine mean, last complete cycle)")
    print(f"{'point':48s} pre.share.I  I(%fuel)  pre.fuel(%)  bsfc")
    for p, r in outcome.points:
        if r.ok:
            h = headline(r)
            bsfc = r.summary.get("bsfc_g_per_kwh")
            print(f"{p.label:48s}   {_f(h['prechamber_irreversibility_share_pct'])}    "
                  f"{_f(h['irreversibility_pct'])}     {_f(h['prechamber_fuel_share_pct'])}   "
                  f"{'-' if bsfc is None else f'{bsfc:.1f}'}")
        else:
            print(f"{p.label:48s}   FAILED: {r.error}")
    for f in outcome.files:
        print(f"bench study: wrote {f}", file=sys.stderr)
    if outcome.failed:
        print(f"bench study: {len(outcome.failed)} of {len(outcome.points)} points failed:", file=sys.stderr)
        for p, r in outcome.failed:
            print(f"bench study:   point {p.index} ({p.label}): {r.error}", file=sys.stderr)
        return 1
    return 0
