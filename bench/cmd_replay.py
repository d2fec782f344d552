"""``bench replay BAG [--rate R] [--topics T ...]``: republish a bag's topics and /clock, then exit."""
from __future__ import annotations

import argparse

HELP = "replay a bag: its topics with their recorded QoS, and /clock from the log times"


def add_arguments(p) -> None:
    p.add_argument("bag", metavar="BAG", help="bag folder (rosbag2 layout)")
    p.add_argument("--rate", type=float, default=1.0, metavar="R",
                   help="log time per wall time (default 1; 0 = as fast as possible, in order)")
    p.add_argument("--topics", nargs="+", metavar="TOPIC", help="replay only these topics")
    p.add_argument("--no-clock", action="store_true", help="do not generate /clock (replay a recorded one)")
    p.add_argument("--delay", type=float, default=0.5, metavar="S",
                   help="wait S seconds after creating the publishers (discovery; default 0.5)")
    p.add_argument("--wait-for-subscribers", type=float, default=0.0, metavar="S",
                   help="wait up to S seconds until every replayed topic has a subscriber")
    p.add_argument("--ros-args", nargs=argparse.REMAINDER, default=None, help="ROS arguments (last)")


def run(args) -> int:
    from pathlib import Path

    from sim_core.config import ConfigError

    if not Path(args.bag).exists():
        raise ConfigError(f"bag not found: {args.bag}")
    from ros_pkgs.player import run as replay

    try:
        return replay(args)
    except ValueError as exc:  # e.g. a bag without summary
        raise ConfigError(str(exc)) from None
