"""``bench replay BAG [--rate R] [--topics T ...]``: republish a bag's topics and /clock, then exit."""
from __future__ import annotations

from bench_nodes.options import add_replay_arguments as add_arguments  # noqa: F401 (the verb's options)

HELP = "replay a bag: its topics with their recorded QoS, and /clock from the log times"


def run(args) -> int:
    from bench_nodes.options import check_replay_options
    from bench_nodes.player import run as replay
    from sim_core.config import ConfigError

    check_replay_options(args)
    try:
        return replay(args)
    except ValueError as exc:  # e.g. a bag without summary
        raise ConfigError(str(exc)) from None
