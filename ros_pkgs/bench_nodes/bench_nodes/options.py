"""Command-line options of the recorder and the player, shared by their executables (``ros2 run bench_nodes
recorder``) and the ``bench record`` / ``bench replay`` verbs. No ROS import: ``bench --help`` stays fast."""
from __future__ import annotations

import argparse
from pathlib import Path

from sim_core.config import ConfigError
from sim_core.run.provenance import git_revision


def add_record_arguments(p) -> None:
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
    p.add_argument("--compression", choices=["zstd", "lz4", "none"], default="zstd",
                   help="MCAP chunk compression (default zstd; rosbag2's MCAP storage writes it the same way, so "
                        "metadata.yaml's compression_format stays empty)")
    p.add_argument("--no-canonical", action="store_true",
                   help="skip the rewrite at close that sorts the file (independent of arrival order and flushes)")
    p.add_argument("--block-topics", nargs="+", default=[], metavar="TOPIC",
                   help="block topics (BlockHeader first, one message per block, from block 0): a message that is "
                        "not the next block of its topic is a stray, dropped and reported on /diagnostics, never "
                        "recorded (bench_nodes.strays)")
    p.add_argument("--lag-topic", default="/recorder/lag", metavar="TOPIC",
                   help="where the recorder publishes its lag every --lag-period s (diagnostic_msgs/DiagnosticArray; "
                        "never recorded; default /recorder/lag)")
    p.add_argument("--lag-period", type=float, default=1.0, metavar="S", help="period of the lag reports (wall "
                   "clock, default 1 s)")
    add_live_arguments(p, "what is recorded")
    p.add_argument("--executor", choices=["events", "single"], default="events", help=argparse.SUPPRESS)
    p.add_argument("--ros-args", nargs=argparse.REMAINDER, default=None, help="ROS arguments (last)")


LIVE_PORT = 8765   # the live view's default TCP port (bench_nodes.live_server, ``--live``)


def add_live_arguments(p, what: str) -> None:
    p.add_argument("--live", nargs="?", type=int, const=LIVE_PORT, default=None, metavar="PORT",
                   help=f"also serve {what} to the Foxglove app on a WebSocket server (default port {LIVE_PORT}; "
                        "0: any free port; docs/live.md)")
    p.add_argument("--live-host", default="127.0.0.1", metavar="ADDRESS",
                   help="address the live view listens on (default 127.0.0.1: this host only)")


def check_live_option(args) -> None:
    if getattr(args, "live", None) is not None and not 0 <= args.live <= 65535:
        raise ConfigError(f"--live {args.live}: a TCP port must be 0..65535")


def check_record_options(args) -> None:
    """Refuse bad options (ConfigError naming the option and value); fill in the git revision."""
    bad = [kv for kv in args.meta if "=" not in kv]
    if bad:
        raise ConfigError(f"--meta {bad[0]!r}: expected KEY=VALUE")
    if args.flush_period <= 0:
        raise ConfigError(f"--flush-period = {args.flush_period}: must be > 0")
    if getattr(args, "lag_period", 1.0) <= 0:
        raise ConfigError(f"--lag-period = {args.lag_period}: must be > 0")
    check_live_option(args)
    out = Path(args.out)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise ConfigError(f"--out {out}: exists (a bag is never overwritten)")
    if not any(kv.startswith("git_revision=") for kv in args.meta):
        args.meta.append(f"git_revision={git_revision()}")


def add_replay_arguments(p) -> None:
    p.add_argument("bag", metavar="BAG", help="bag folder (rosbag2 layout)")
    p.add_argument("--rate", type=float, default=1.0, metavar="R",
                   help="log time per wall time (default 1; 0 = as fast as possible, in order)")
    p.add_argument("--topics", nargs="+", metavar="TOPIC", help="replay only these topics")
    p.add_argument("--no-clock", action="store_true", help="do not generate /clock (replay a recorded one)")
    p.add_argument("--delay", type=float, default=0.5, metavar="S",
                   help="wait S seconds after creating the publishers (discovery; default 0.5)")
    p.add_argument("--wait-for-subscribers", type=float, default=0.0, metavar="S",
                   help="wait up to S seconds until every replayed topic has a subscriber")
    add_live_arguments(p, "the replayed messages")
    p.add_argument("--ros-args", nargs=argparse.REMAINDER, default=None, help="ROS arguments (last)")


def check_replay_options(args) -> None:
    if not Path(args.bag).exists():
        raise ConfigError(f"bag not found: {args.bag}")
    if args.rate < 0:
        raise ConfigError(f"--rate = {args.rate}: must be >= 0")
    check_live_option(args)


def parse(prog: str, add, check, argv: list[str]):
    """Parse an executable's own command line with ``add``; ``check`` it (exit 2 naming the bad option)."""
    import sys

    parser = argparse.ArgumentParser(prog=prog)
    add(parser)
    args = parser.parse_args(argv)
    try:
        check(args)
    except ConfigError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        raise SystemExit(2) from None
    return args
