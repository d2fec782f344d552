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
    ns = argparse.Namespace(scenario=str(CONFIG_DIR / "scenarios" / "load_ramp.yaml"), overrides=args.overrides,
                            no_record=False, quiet=args.quiet, out=None, cycles=None,
                            no_ramp=False, single_process=False)
    return cmd_up.run(ns)
