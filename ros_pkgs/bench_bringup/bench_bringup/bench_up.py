"""``bench up``: the virtual dyno test on the node graph.

1. The initial state in-process (sim_core.run.initial_state.prepare): the scenario's steady state, made an
   equilibrium of the free shaft + governor; the snapshot goes into the run folder.
2. The graph of bench_bringup.graph comes up from that snapshot, every node its own process: dyno,
   fuel_pump, turbocharger, cylinder_1..6, plus analyser, daq and the recorder writing ``bags/<run>/``.
3. The console (this process) follows /bench/status and, for a load-ramp scenario, sends the scenario's ramp
   command (the same start time, duration and reference speed as ``bench run`` uses) through the
   /dyno/load_ramp action as soon as the dyno answers, so the graph run equals the in-process one; the
   graph stops after the scenario's run length (``ramp_start_cycle + transient_cycles`` cycles).
"""
from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from sim_core.config import REPO_ROOT
from sim_core.run.provenance import git_revision


@dataclass
class RunPlan:
    """A graph run ready to start: the nodes of the spec, the initial state (and its file), the recording."""

    nodes: list
    snapshot: object             # sim_core.run.snapshot.PlantSnapshot
    snapshot_path: Path
    run_dir: Path                # <bag>_run: snapshot, node logs, figures
    recording: object | None     # bench_bringup.launcher.Recording, None without a bag


def plan_run(loaded, scenario_name: str, progress=None, cycles: int | None = None, record: bool = True,
             bag: Path | None = None, profile: str = "full", live_port: int | None = None,
             daq: dict | None = None) -> RunPlan:
    """The documented first step of every graph run (``bench up`` and the launch file): solve the initial state
    in-process (sim_core.run.initial_state.prepare), write it into the run folder, take the graph spec."""
    from bench_bringup import graph, launcher
    from sim_core.run import initial_state, snapshot

    snap = initial_state.prepare(loaded, scenario_name, progress, cycles)
    bag = Path(bag) if bag else next_bag_dir(scenario_name)
    run_dir = bag.with_name(bag.name + "_run")
    run_dir.mkdir(parents=True, exist_ok=True)
    snap_path = snapshot.save(snap, run_dir / "snapshot.pkl")
    recording = launcher.Recording(bag, {**snap.meta, "git_revision": git_revision()}) if record else None
    nodes = graph.bench_graph(record=record, profile=profile, live_port=live_port, daq_parameters=daq)
    return RunPlan(nodes, snap, snap_path, run_dir, recording)


@dataclass(frozen=True)
class UpOptions:
    """How ``bench up`` runs the scenario (the options of the verb)."""

    quiet: bool = False
    record: bool = True
    bag: Path | None = None          # default bags/<scenario>_<n>
    cycles: int | None = None        # default the scenario's run length
    ramp: bool = True                # send the scenario's load ramp
    single_process: bool = False     # all physics nodes in one process
    profile: str = "full"            # what the recorder keeps (bench_bringup.graph.PROFILES)
    domain: int | None = None        # ROS_DOMAIN_ID of every node and the console (default: the environment's)
    namespace: str = ""              # every node and bench name under /NAME (launcher.namespace_args)
    live_port: int | None = None     # serve the topics to the Foxglove app on this port (docs/live.md)
    daq: dict = field(default_factory=dict)  # the daq node's driver and file (docs/daq.md; default the sim driver)
    limits: Path | None = None       # limit table of the nodes (default config/limits.yaml; docs/reliability.md)
    timeout_s: float | None = None   # wall-clock limit on the run (default none: a long run on a busy machine
                                     # may take hours; a hung partner ends it through the nodes' stall budget)


@dataclass
class UpResult:
    bag: Path
    run_dir: Path
    graph: object
    ramp_result: object | None
    alarm: str = ""                  # the ALARM the bench went into ('' = none), from /bench/status


def next_bag_dir(name: str) -> Path:
    base = REPO_ROOT / "bags"
    n = 1
    while (base / f"{name}_{n:03d}").exists():
        n += 1
    return base / f"{name}_{n:03d}"


def bench_up(loaded, scenario_name: str, options: UpOptions = UpOptions()) -> UpResult:
    """Warm up, bring the graph up, run the scenario (or ``options.cycles`` engine cycles), record the bag.
    Refused at once (bench_slot.BenchBusy) while another bench runs in the same ROS domain and namespace."""
    from bench_bringup.bench_slot import bench_slot, domain_of

    with bench_slot(domain_of(options.domain), options.namespace, f"bench up {scenario_name}"):
        return _bench_up(loaded, scenario_name, options)


def _bench_up(loaded, scenario_name: str, options: UpOptions) -> UpResult:
    import rclpy

    from bench_bringup import launcher
    from bench_bringup.console import Console

    sc = loaded.scenario
    t0 = time.monotonic()

    def progress(phase, n, s, residual):
        if not options.quiet:
            print(f"[{time.monotonic() - t0:7.1f} s] warm-up cycle {n:4d}  speed {s['speed_rpm']:7.1f} rpm  "
                  f"torque {s['torque_nm']:7.1f} N m  residual {residual:.2e}", file=sys.stderr, flush=True)

    record = options.record
    plan = plan_run(loaded, scenario_name, progress, options.cycles, record, options.bag, options.profile,
                    options.live_port, options.daq)
    snap, nodes, bag = plan.snapshot, plan.nodes, plan.recording.bag if record else None
    if options.limits is not None:
        from bench_bringup.graph import with_limits

        nodes = with_limits(nodes, Path(options.limits).resolve())
    n_cycles = snap.run_blocks // (720 // sc.block_deg)
    print(f"bench up: graph of {sum(n.role == 'physics' for n in nodes)} physics nodes + "
          f"{sum(n.role in ('observer', 'recorder') for n in nodes)} for {n_cycles} cycles "
          f"(K = {sc.block_deg} deg){' -> ' + str(bag) if record else ''}", file=sys.stderr)
    if options.live_port is not None:
        host = "the recorder" if any(n.role == "recorder" and "--live" in n.arguments for n in nodes) else "live_view"
        where = f"ws://127.0.0.1:{options.live_port}" if options.live_port else f"a free port ({host}'s log)"
        print(f"bench up: live view ({host}) on {where}: Foxglove app, docs/live.md", file=sys.stderr)
    if options.domain is not None:  # the children inherit it (launcher: env = this process's environment)
        os.environ["ROS_DOMAIN_ID"] = str(options.domain)
    from bench_wire.qos import bench_environment

    bench_environment(os.environ)   # the console too: this host only, the bench's DDS profile
    # the console under the namespace like the nodes (remaps for every node of this process's context)
    rclpy.init(args=["bench_console", "--ros-args", *launcher.namespace_args(options.namespace)])
    ramp = snap.ramp if options.ramp else None
    console = Console(720 // sc.block_deg, options.quiet, ramp)
    # the dyno starts only once the console's ramp goal is in, so the ramp's start block is the config's
    overrides = {"dyno": {"await_goals": 1}} if ramp is not None else {}
    try:
        run = launcher.launch_graph(nodes, plan.snapshot_path, snap.run_blocks, recording=plan.recording,
                                    log_dir=plan.run_dir, on_tick=console.tick, single_process=options.single_process,
                                    namespace=options.namespace, overrides=overrides, timeout_s=options.timeout_s)
    finally:
        console.close()
        rclpy.try_shutdown()
    return UpResult(bag, plan.run_dir, run, console.ramp_result, console.alarm)
