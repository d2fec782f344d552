"""``bench up SCENARIO.yaml [--set key=value ...]``: the virtual dyno test on the ROS 2 node graph.

Solves the scenario's initial steady state in-process, brings up every node in its own process from that
state (dyno, fuel_pump, turbocharger, cylinder_1..6, analyser, daq, recorder), commands the load ramp
through the /dyno/load_ramp action, records the bag under bags/, and prints the cycle-by-cycle summary
and the second-law table from the bag, with the plant-wide availability balance of the last engine cycle
(``<bag>_run/availability.json``: the cylinders' engine-mean table and the plant balance). Ctrl-C stops every
node cleanly.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

from bench_nodes.options import LIVE_PORT

HELP = "run a scenario on the node graph (each node its own process) and record a bag"


def add_arguments(p) -> None:
    p.add_argument("scenario", help="scenario YAML file (config/scenarios/*.yaml)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key or an engine parameter (as for bench run); repeatable")
    p.add_argument("--no-record", action="store_true", help="do not record a bag")
    p.add_argument("--out", metavar="BAG", help="bag folder to create (default bags/<scenario>_<n>)")
    p.add_argument("--cycles", type=int, metavar="N", help="engine cycles to run on the graph "
                   "(default: ramp_start_cycle + transient_cycles, or min_cycles for a steady scenario)")
    p.add_argument("--single-process", action="store_true",
                   help="all physics nodes in one process on one executor (default: each its own process)")
    p.add_argument("--no-ramp", action="store_true", help="do not send the scenario's load ramp (command it "
                   "yourself with bench ramp)")
    p.add_argument("--profile", choices=["full", "lab"], default="full",
                   help="what the bag keeps: full (every topic) or lab (DAQ channels, cycle summaries, status, "
                        "analyser cycles)")
    p.add_argument("--domain", type=int, metavar="N", help="ROS domain of this bench (0..232; default: "
                   "ROS_DOMAIN_ID), so that two benches on one host do not meet")
    p.add_argument("--namespace", metavar="NAME", default="", help="put every node, topic, service and action of "
                   "this bench under /NAME, so that two benches in one ROS domain do not meet (the bag's topics are "
                   "then /NAME/...)")
    p.add_argument("--live", nargs="?", type=int, const=LIVE_PORT, default=None, metavar="PORT",
                   help=f"serve the bench topics to the Foxglove app on a WebSocket server (default port {LIVE_PORT}; "
                        "docs/live.md)")
    p.add_argument("--daq-driver", metavar="NAME", help="DAQ driver of the daq node (sim, replay, mdf or an installed "
                   "one, docs/daq.md; default sim)")
    p.add_argument("--daq-file", metavar="FILE", help="the driver's file parameter (replay: CSV, mdf: MDF4)")
    p.add_argument("--limits", metavar="FILE", help="limit table of the run (default config/limits.yaml; "
                   "docs/reliability.md)")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress lines")


def _checked_limits(path):
    """The --limits file, loaded once here so that a bad field is refused before the graph starts."""
    if path is None:
        return None
    from bench_nodes.limits import load_limits

    load_limits(path)
    return Path(path)


def _disk_full(bag: Path) -> str:
    """', the disk of BAG is full (...)' when its file system has (next to) no space left: the recorder's own
    error line (ENOSPC) is then lost with its log, which lives on the same disk (BAG_run/)."""
    import os

    try:
        st = os.statvfs(bag)
    except OSError:
        return ""
    free = st.f_bavail * st.f_frsize
    return (f", the disk of {bag} is full (No space left on device, ENOSPC: {free} bytes free; the node logs in "
            f"{bag.name}_run/ could not be written either)") if free < (1 << 20) else ""


def run(args) -> int:
    from bench_bringup.bench_up import UpOptions, bench_up
    from bench_bringup.report import print_report
    from sim_core.config import ConfigError
    from sim_core.run.scenario_config import load_scenario

    path = Path(args.scenario)
    if not path.exists():
        raise ConfigError(f"scenario file not found: {path}")
    loaded = load_scenario(path, args.overrides)
    if args.cycles is not None and args.cycles < 1:
        raise ConfigError(f"--cycles = {args.cycles}: must be >= 1")
    from bench_bringup.bench_slot import MAX_DOMAIN_ID

    if args.domain is not None and not 0 <= args.domain <= MAX_DOMAIN_ID:
        raise ConfigError(f"--domain = {args.domain}: must be a ROS domain id in 0..{MAX_DOMAIN_ID}")
    import re

    if args.namespace and not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", args.namespace.strip("/")):
        raise ConfigError(f"--namespace = {args.namespace!r}: must be a ROS name (a letter, then letters, digits, _)")
    options = UpOptions(quiet=args.quiet, record=not args.no_record, bag=Path(args.out) if args.out else None,
                        cycles=args.cycles, ramp=not args.no_ramp, single_process=args.single_process,
                        profile=args.profile, domain=args.domain, namespace=args.namespace.strip("/"),
                        live_port=args.live,
                        daq={k: v for k, v in (("driver", args.daq_driver), ("file", args.daq_file)) if v},
                        limits=_checked_limits(args.limits))
    result = bench_up(loaded, path.stem, options)
    if result.graph.interrupted:
        print("bench up: interrupted: every node was stopped", file=sys.stderr)
    failed = {n: rc for n, rc in result.graph.returncodes.items() if rc not in (0, -2, 130)}
    timed_out = result.graph.timed_out_s is not None
    if timed_out:
        print(f"bench up: error: the run did not finish within its wall-clock limit of "
              f"{result.graph.timed_out_s:.0f} s and was stopped; the bag holds the blocks run so far", file=sys.stderr)
    if result.graph.first_failure:
        print(f"bench up: the first node to fail: {result.graph.first_failure} (the others followed it)",
              file=sys.stderr)
    for name in failed:
        print(f"bench up: node {name} exited with {failed[name]}; its log: {result.run_dir / (name + '.log')}",
              file=sys.stderr)
        print("  " + "\n  ".join(result.graph.stderr[name].strip().splitlines()[-5:]), file=sys.stderr)
    if not args.no_record and result.graph.returncodes.get("recorder", 0) != 0:
        # the bag was not closed; no report from it
        print(f"bench up: the bag {result.bag} is not complete: the recorder failed{_disk_full(result.bag)}; "
              f"`bench recover {result.bag}` restores what was written before the failure", file=sys.stderr)
    elif not args.no_record:
        report = print_report(result.bag)
        result.run_dir.mkdir(parents=True, exist_ok=True)
        (result.run_dir / "availability.json").write_text(json.dumps(
            {"engine_mean": report["second_law"], "plant": report["plant_second_law"]}, indent=2, default=float)
            + "\n")
        if report["rows"]:
            from bench_reports.cycle_plots import plot_cycles

            figure = plot_cycles(report["rows"], result.run_dir / "cycles.png",
                                 f"bench up {path.name}: {result.bag.name} (from /daq/cycle)")
            print(f"bench up: cycle-by-cycle figure {figure}", file=sys.stderr)
    if result.alarm:
        print(f"bench up: the run ended in ALARM: {result.alarm}", file=sys.stderr)
    return 1 if failed or result.alarm or timed_out else (130 if result.graph.interrupted else 0)
