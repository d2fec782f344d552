"""``bench up``: the virtual dyno test on the node graph.

1. Warm-up in-process: the scenario's initial steady state is solved by sim_core (speed held, rack
   controlled), then made an equilibrium of the free shaft + governor; the plant is snapshotted.
2. The graph comes up from that snapshot, every node its own process: dyno, fuel_pump, turbocharger,
   cylinder_1..6, plus analyser, daq and the recorder writing ``bags/<run>/``.
3. The console (this process) follows /bench/status and, for a load-ramp scenario, sends the ramp
   through the /dyno/load_ramp action as soon as the dyno answers: ``sim_core.run.scenarios.ramp_command``,
   the same start time, duration and reference speed as ``bench run`` uses, so the graph run equals the
   in-process one whenever the goal arrived; the graph stops after ``ramp_start_cycle + transient_cycles``
   cycles.
"""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path

from sim_core.config import REPO_ROOT
from sim_core.run.provenance import git_revision


@dataclass
class UpResult:
    bag: Path
    run_dir: Path
    graph: object
    ramp_result: object | None


def warm_up(loaded, progress=None):
    """Solve the initial steady state in-process and release the shaft: returns the plant."""
    from sim_core.run.scenarios import build_plant, run_steady, set_free_equilibrium

    sc = loaded.scenario
    plant = build_plant(loaded.engine, sc)
    converged, n, res, last = run_steady(plant, sc, progress)
    if not converged:
        print(f"bench up: warning: initial steady state not converged after {n} cycles (residual {res:.2e})",
              file=sys.stderr)
    set_free_equilibrium(plant, sc, last)
    plant.c.dyno.hold_speed(None)
    return plant


def next_bag_dir(name: str) -> Path:
    base = REPO_ROOT / "bags"
    n = 1
    while (base / f"{name}_{n:03d}").exists():
        n += 1
    return base / f"{name}_{n:03d}"


class Console:
    """The launcher's own node: follows the bench status, sends the load ramp, prints progress."""

    def __init__(self, blocks_per_cycle: int, quiet: bool = False, ramp_command=None):
        import rclpy
        from bench_msgs.action import LoadRamp
        from bench_msgs.msg import BenchStatus
        from rclpy.action import ActionClient
        from rclpy.node import Node

        from bench_wire import topics
        from bench_wire.qos import LATCHED

        self.rclpy = rclpy
        self.node = Node("bench_console")
        self.bpc = blocks_per_cycle
        self.quiet = quiet
        self.ramp_command = ramp_command  # sim_core.run.scenarios.RampCommand to send, or None
        self.status = None
        self.last_cycle = -1
        self.node.create_subscription(BenchStatus, topics.STATUS, self._on_status, LATCHED)
        self.client = ActionClient(self.node, LoadRamp, topics.LOAD_RAMP)
        self.LoadRamp = LoadRamp
        self.goal_future = None
        self.result_future = None
        self.ramp_result = None
        self.t0 = time.monotonic()

    def _on_status(self, msg) -> None:
        self.status = msg
        cycle = int(msg.block_index) // self.bpc
        if cycle != self.last_cycle and not self.quiet:
            self.last_cycle = cycle
            print(f"[{time.monotonic() - self.t0:7.1f} s] graph cycle {cycle:4d}  {msg.state:8s} "
                  f"speed {msg.speed_rpm:7.1f} rpm  load {msg.load_pct:5.1f} %", file=sys.stderr, flush=True)

    def tick(self) -> None:
        self.rclpy.spin_once(self.node, timeout_sec=0.05)
        cmd = self.ramp_command
        if cmd is not None and self.goal_future is None and self.client.server_is_ready():
            goal = self.LoadRamp.Goal(target_load_pct=cmd.target_load_pct, duration_s=cmd.duration_s,
                                      start_time_s=cmd.start_time_s, reference_speed_rpm=cmd.reference_speed_rpm)
            print(f"bench up: LoadRamp -> {goal.target_load_pct:g} % (at {goal.reference_speed_rpm:g} rpm) over "
                  f"{goal.duration_s:g} s from sim time {goal.start_time_s:.4f} s", file=sys.stderr)
            self.goal_future = self.client.send_goal_async(goal)
        if self.goal_future is not None and self.goal_future.done() and self.result_future is None:
            handle = self.goal_future.result()
            self.result_future = handle.get_result_async()
        if self.result_future is not None and self.result_future.done() and self.ramp_result is None:
            self.ramp_result = self.result_future.result().result
            print(f"bench up: LoadRamp: {self.ramp_result.message} (load {self.ramp_result.final_load_pct:.1f} %, "
                  f"{self.ramp_result.final_speed_rpm:.1f} rpm)", file=sys.stderr)

    def close(self) -> None:
        self.node.destroy_node()


def bench_up(loaded, scenario_name: str, quiet: bool = False, record: bool = True, bag: Path | None = None,
             cycles: int | None = None, ramp: bool = True, single_process: bool = False,
             daq: dict | None = None) -> UpResult:
    """Warm up, bring the graph up, run ``cycles`` engine cycles (default: the scenario's), record ``bag``;
    ``daq``: ROS parameters of the daq node (``driver``, ``file``: bench_nodes.daq_drivers)."""
    import rclpy

    from bench_bringup import launcher
    from bench_wire import topics
    from sim_core.run import snapshot
    from sim_core.run.scenarios import ramp_command

    sc = loaded.scenario
    t0 = time.monotonic()

    def progress(phase, n, s, residual):
        if not quiet:
            print(f"[{time.monotonic() - t0:7.1f} s] warm-up cycle {n:4d}  speed {s['speed_rpm']:7.1f} rpm  "
                  f"torque {s['torque_nm']:7.1f} N m  residual {residual:.2e}", file=sys.stderr, flush=True)

    plant = warm_up(loaded, progress)
    bag = Path(bag) if bag else next_bag_dir(scenario_name)
    run_dir = bag.with_name(bag.name + "_run")
    run_dir.mkdir(parents=True, exist_ok=True)
    meta = {"scenario": scenario_name, "config_hash": loaded.hash, "git_revision": git_revision()}
    snap = snapshot.save(snapshot.take(plant, meta), run_dir / "snapshot.pkl")
    bpc = 720 // sc.block_deg
    n_cycles = cycles or ((sc.ramp_start_cycle + sc.transient_cycles) if sc.kind == "load_ramp" else sc.min_cycles)
    n_blocks = n_cycles * bpc
    physical = [topics.SHAFT, topics.BRAKE, topics.AIRPATH, topics.PUMP, *topics.CYLINDERS]
    observers = {t: 1 for t in physical}          # daq
    for t in topics.CYLINDERS:
        observers[t] += 1                         # analyser
    observers[topics.STATUS] = 1                  # the console
    py = sys.executable
    gate = "1" if record else "0"  # the observers hold their output until the recorder listens

    def observer(executable, name, outs):
        wanted = ",".join(f"'{t}={gate}'" for t in outs)
        return [py, "-m", "bench_nodes", executable, "--ros-args", "-r", f"__node:={name}", "-p", f"expected_subscribers:=[{wanted}]"]

    extra = [(observer("analyser", "analyser", [topics.ANALYSER_RATES, topics.ANALYSER_CYCLE]),
              "analyser"),
             (observer("daq", "daq", [topics.DAQ_CRANK, topics.DAQ_TIME, topics.DAQ_CYCLE])
              + sum((["-p", f"{k}:={v}"] for k, v in (daq or {}).items()), []), "daq")]
    if record:
        for t in physical + [topics.STATUS]:
            observers[t] += 1
        observers[topics.CLOCK] = 2               # the recorder's raw subscription and its sim-time clock
        rec_topics = physical + [topics.CLOCK, topics.STATUS, topics.DIAGNOSTICS, topics.DAQ_CRANK, topics.DAQ_TIME,
                                 topics.DAQ_CYCLE, topics.ANALYSER_RATES, topics.ANALYSER_CYCLE]
        extra.insert(0, ([py, "-m", "bench_nodes", "recorder", "--out", str(bag), "--use-sim-time", "--topics", *rec_topics,
                          *sum((["--meta", f"{k}={v}"] for k, v in meta.items()), [])], "recorder"))
    print(f"bench up: graph of {len(launcher.PHYSICS_NODES)} physics nodes + {len(extra)} for {n_cycles} cycles "
          f"(K = {sc.block_deg} deg){' -> ' + str(bag) if record else ''}", file=sys.stderr)
    rclpy.init()
    console = Console(bpc, quiet, ramp_command(plant, sc) if ramp and sc.kind == "load_ramp" else None)
    try:
        graph = launcher.launch_graph(snap, n_blocks, observers=observers, extra=extra, log_dir=run_dir,
                                      on_tick=console.tick, single_process=single_process)
    finally:
        console.close()
        rclpy.try_shutdown()
    return UpResult(bag, run_dir, graph, console.ramp_result)

