"""``bench record --out BAG [--topics T ...]``: record topics into a rosbag2-layout MCAP bag.

Runs the ``recorder`` node (``ros_pkgs.recorder``) until SIGINT/SIGTERM; the bag is flushed and
fsynced every 0.5 s, so after a kill ``bench recover BAG`` restores all but the last moments.
"""
from __future__ import annotations

import argparse

HELP = "record topics (all, or --topics) into a rosbag2 MCAP bag until Ctrl-C"


def add_arguments(p) -> None:
    p.add_argument("--out", "-o", required=True, metavar="BAG", help="bag folder to create (must not exist)")
    p.add_argument("--topics", nargs="+", metavar="TOPIC", help="record only these topics (default: all)")
    p.add_argument("--exclude", action="append", default=[], metavar="REGEX",
                   help="without --topics: do not record topics matching REGEX; repeatable")
    p.add_argument("--include-hidden", action="store_true", help="also record hidden topics (/_...)")
    p.add_argument("--use-sim-time", action="store_true",
                   help="log times = the messages' own sim stamps (others: /clock at arrival); docs/bags.md")
    p.add_argument("--depth", type=int, default=1000, help="subscription queue depth (default 1000)")
    p.add_argument("--flush-period", type=float, default=0.5, metavar="S",
                   help="flush + fsync the bag at least every S seconds of wall time (default 0.5)")
    p.add_argument("--meta", action="append", default=[], metavar="KEY=VALUE",
                   help="run metadata stored in the bag (scenario=..., config_hash=...; git_revision is "
                        "filled in from this checkout unless given); repeatable")
    p.add_argument("--no-canonical", action="store_true",
                   help="skip the rewrite at close that sorts the file (independent of arrival order and flushes)")
    p.add_argument("--executor", choices=["events", "single"], default="events", help=argparse.SUPPRESS)
    p.add_argument("--ros-args", nargs=argparse.REMAINDER, default=None, help="ROS arguments (last)")


def git_revision() -> str:
    """``git describe``-like revision of this checkout: the commit, "+dirty" if modified; "unknown" without git."""
    import subprocess
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True,
                              timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=root,
                               capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return (head or "unknown") + ("+dirty" if head and dirty else "")


def run(args) -> int:
    from sim_core.config import ConfigError

    bad = [kv for kv in args.meta if "=" not in kv]
    if bad:
        raise ConfigError(f"--meta {bad[0]!r}: expected KEY=VALUE")
    if args.flush_period <= 0:
        raise ConfigError(f"--flush-period = {args.flush_period}: must be > 0")
    from pathlib import Path

    out = Path(args.out)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise ConfigError(f"--out {out}: exists (a bag is never overwritten)")
    if not any(kv.startswith("git_revision=") for kv in args.meta):
        args.meta.append(f"git_revision={git_revision()}")
    from ros_pkgs.recorder import run as record

    return record(args)
