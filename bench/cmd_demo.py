"""``bench demo``: what ``make demo`` runs — the paper's nominal transient on the node graph.

Equivalent to ``bench up config/scenarios/load_ramp.yaml``: 1180 rpm at 10 % load, the LoadRamp action
takes the brake to 75 % of full load in 0.2 s, the governor answers; bag under bags/, summary printed.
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
    up = argparse.ArgumentParser(prog="bench up")
    cmd_up.add_arguments(up)   # bench up's own defaults for everything the demo does not set
    argv = [str(CONFIG_DIR / "scenarios" / "load_ramp.yaml")] + [a for o in args.overrides for a in ("--set", o)]
    return cmd_up.run(up.parse_args(argv + (["--quiet"] if args.quiet else [])))
