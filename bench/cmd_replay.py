"""``bench replay BAG [--rate R] [--topics T ...] [--live [PORT]] [--analyse-pressure DIR]``: republish a bag's
topics and /clock, then exit; ``--live`` also serves them to the Foxglove app while they play (the player's
own server, ``bench_nodes.live_server``, docs/live.md); ``--analyse-pressure`` runs the pressure_analyser node on
the replayed /daq/crank and /daq/time (a lab bag's measured pressure, docs/labdata.md) and writes its
pressure_analysis.json into DIR."""
from __future__ import annotations

from pathlib import Path

from bench_nodes.options import add_replay_arguments

HELP = "replay a bag: its topics with their recorded QoS, and /clock from the log times"
READS_FILES = True   # a truncated or garbage input: one line of error, exit 2 (bench.cli)


def add_arguments(p) -> None:
    add_replay_arguments(p)
    p.add_argument("--analyse-pressure", metavar="DIR", help="analyse the replayed DAQ pressure per cycle (node "
                   "pressure_analyser; only /daq/crank and /daq/time are replayed unless --topics) into DIR")
    p.add_argument("--map", help="with --analyse-pressure: channel map of lab channel names (config/labdata/*.yaml)")
    p.add_argument("--speed-rpm", type=float, help="with --analyse-pressure: engine speed (default: the mean of "
                   "speed_rpm on /daq/time so far)")
    p.add_argument("--trapped-mass-mg", type=float, help="with --analyse-pressure: trapped mass per cylinder "
                   "(default: from air_flow_kg_s and exhaust_manifold_t_k on /daq/time)")


def run(args) -> int:
    from bench_nodes.options import check_replay_options
    from bench_nodes.player import run as replay
    from sim_core.config import ConfigError

    check_replay_options(args)
    analyser = _start_pressure_analyser(args) if args.analyse_pressure else None
    try:
        return replay(args)
    except ValueError as exc:  # e.g. a bag without summary
        raise ConfigError(str(exc)) from None
    finally:
        if analyser is not None:
            _stop_pressure_analyser(analyser, args.analyse_pressure)


def _start_pressure_analyser(args):
    from bench_nodes.pressure_analyser import start_process
    from sim_core.config import ConfigError

    if args.map and not Path(args.map).is_file():
        raise ConfigError(f"--map = {args.map!r}: no such file")
    if args.topics is None:
        args.topics = ["/daq/crank", "/daq/time"]
    args.wait_for_subscribers = args.wait_for_subscribers or 60.0
    return start_process({"out_dir": str(Path(args.analyse_pressure).resolve()), "map": args.map and str(Path(args.map).resolve()),
                          "speed_rpm": args.speed_rpm, "trapped_mass_mg": args.trapped_mass_mg}, args.ros_args)


def _stop_pressure_analyser(proc, out_dir) -> None:
    import sys

    from bench_nodes.child_process import stop_process

    code = stop_process(proc, 60.0)   # it drains, analyses the last cycles and writes its file
    path = Path(out_dir) / "pressure_analysis.json"
    if code != 0 or not path.is_file():
        print(f"bench replay: the pressure analyser failed (exit code {code}); no {path}", file=sys.stderr)
    else:
        print(f"bench replay: pressure analysis in {path}", file=sys.stderr)
