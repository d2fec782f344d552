"""``bench replay BAG [--rate R] [--topics T ...] [--live [PORT]]``: republish a bag's topics and /clock, then
exit; ``--live`` also serves them to the Foxglove app while they play (``bench_nodes.live_view``, docs/live.md)."""
from __future__ import annotations

from bench_nodes.options import add_replay_arguments

HELP = "replay a bag: its topics with their recorded QoS, and /clock from the log times"
READS_FILES = True   # a truncated or garbage input: one line of error, exit 2 (bench.cli)
LIVE_PORT = 8765


def add_arguments(p) -> None:
    add_replay_arguments(p)
    p.add_argument("--live", nargs="?", type=int, const=LIVE_PORT, default=None, metavar="PORT",
                   help=f"serve the replayed topics on a Foxglove WebSocket server (default port {LIVE_PORT})")


def run(args) -> int:
    from bench_nodes.options import check_replay_options
    from bench_nodes.player import run as replay
    from sim_core.config import ConfigError

    check_replay_options(args)
    live = None
    if getattr(args, "live", None) is not None:
        from bench_nodes.live_view import start_process

        live = start_process(args.live)
    try:
        return replay(args)
    except ValueError as exc:  # e.g. a bag without summary
        raise ConfigError(str(exc)) from None
    finally:
        if live is not None:
            from bench_nodes.live_view import stop_process

            stop_process(live)
