"""``bench demo``: what ``make demo`` runs — the paper's nominal transient on the node graph.

Equivalent to ``bench up config/scenarios/load_ramp.yaml``: 1180 rpm at 10 % load, the LoadRamp action
takes the brake to 75 % of full load in 0.2 s, the governor answers; bag under bags/, summary printed. Then the
bag is compared with the small lab measurement tests/data/demo_lab.mf4 (config/labdata/demo.yaml, docs/labdata.md)
and the score table printed; exit 1 when a tolerance of config/labdata/demo_tolerances.yaml is exceeded.
"""
from __future__ import annotations

import argparse

from bench import cmd_up
from sim_core.config import CONFIG_DIR

HELP = "the virtual dyno test: nominal load ramp on the node graph, recorded (what make demo runs)"


def add_arguments(p) -> None:
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key or engine parameter; repeatable")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress lines")


def run(args) -> int:
    from bench_bringup.bench_up import next_bag_dir

    up = argparse.ArgumentParser(prog="bench up")
    cmd_up.add_arguments(up)   # bench up's own defaults for everything the demo does not set
    bag = next_bag_dir("load_ramp")
    argv = [str(CONFIG_DIR / "scenarios" / "load_ramp.yaml"), "--out", str(bag)]
    argv += [a for o in args.overrides for a in ("--set", o)] + (["--quiet"] if args.quiet else [])
    code = cmd_up.run(up.parse_args(argv))
    if code != 0:
        return code
    return compare_with_lab(bag)


def compare_with_lab(bag) -> int:
    """Score the demo's bag against the shipped lab measurement (its distortions are known: docs/labdata.md)."""
    from bench_labdata.compare import compare_paths, score_table
    from sim_core.config import REPO_ROOT

    labdata = CONFIG_DIR / "labdata"
    out = bag.with_name(bag.name + "_run") / "lab_comparison"
    result = compare_paths(bag, REPO_ROOT / "tests" / "data" / "demo_lab.mf4", labdata / "demo.yaml", out,
                           labdata / "demo_tolerances.yaml")
    print(f"\nComparison with the lab measurement tests/data/demo_lab.mf4 (report: {out / 'report.html'})")
    print(score_table(result))
    return 0 if result.ok else 1
