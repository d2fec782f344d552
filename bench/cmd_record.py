"""``bench record --out BAG [--topics T ...]``: record topics into a rosbag2-layout MCAP bag.

Runs the ``recorder`` node (``bench_nodes.recorder``) until SIGINT/SIGTERM; the bag is flushed and
fsynced every 0.5 s, so after a kill ``bench recover BAG`` restores all but the last moments.
"""
from __future__ import annotations

from bench_nodes.options import add_record_arguments as add_arguments  # noqa: F401 (the verb's options)

HELP = "record topics (all, or --topics) into a rosbag2 MCAP bag until Ctrl-C"


def run(args) -> int:
    from bench_nodes.options import check_record_options
    from bench_nodes.recorder import run as record

    check_record_options(args)
    return record(args)
