"""Bring the bench graph up (there is no `ros2 launch` here): every node in its own process, or all in one.

The graph continues a plant snapshot (sim_core.run.snapshot) for a given number of blocks. Parameters come
from config/nodes.yaml (ros__parameters form) plus the per-run values. Ctrl-C (SIGINT) or SIGTERM stops
every child cleanly; a child that dies takes the run down with the partners' diagnostics naming it.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from bench_wire import topics
from sim_core.config import CONFIG_DIR

PHYSICS_NODES = [("dyno", "dyno", {}), ("fuel_pump", "fuel_pump", {}), ("turbocharger", "turbocharger", {})] + [
    ("cylinder", f"cylinder_{i}", {"index": i}) for i in range(1, 7)]

# Which physics nodes subscribe to which lock-step topic (the Jacobi schedule of docs/components.md), and
# to the dyno's /clock (use_sim_time in config/nodes.yaml) and /bench/status (nodes.run follows it): a node
# starts publishing once all of them and the observers subscribed, so that a recording misses nothing.
_FOLLOWERS = [name for _, name, _ in PHYSICS_NODES if name != "dyno"]
SUBSCRIBERS = {
    topics.SHAFT: ["fuel_pump", "turbocharger"] + [f"cylinder_{i}" for i in range(1, 7)],
    topics.AIRPATH: [f"cylinder_{i}" for i in range(1, 7)],
    topics.PUMP: [f"cylinder_{i}" for i in range(1, 7)],
    **{t: ["dyno", "turbocharger"] for t in topics.CYLINDERS},
    topics.CLOCK: _FOLLOWERS,
    topics.STATUS: _FOLLOWERS,
}
PUBLISHER = {topics.SHAFT: "dyno", topics.AIRPATH: "turbocharger", topics.PUMP: "fuel_pump",
             **{t: f"cylinder_{i}" for i, t in enumerate(topics.CYLINDERS, 1)},
             topics.CLOCK: "dyno", topics.STATUS: "dyno"}


def expected_subscribers(node_name: str, observers: dict[str, int]) -> list[str]:
    """'topic=count' for every topic of PUBLISHER that ``node_name`` publishes: the physics subscribers
    plus ``observers`` (recorder, analyser, daq, console: how many subscribe to each topic)."""
    out = []
    for topic, publisher in PUBLISHER.items():
        if publisher == node_name:
            out.append(f"{topic}={len(SUBSCRIBERS[topic]) + observers.get(topic, 0)}")
    return out


@dataclass
class GraphRun:
    returncodes: dict
    stderr: dict
    wall_s: float
    interrupted: bool = False

    @property
    def ok(self) -> bool:
        return all(rc == 0 for rc in self.returncodes.values())


def _param_args(params: dict) -> list[str]:
    args = []
    for key, value in params.items():
        if isinstance(value, list):
            value = "[" + ",".join(f"'{v}'" for v in value) + "]"
        args += ["-p", f"{key}:={value}"]
    return args


def node_ros_args(name: str, params: dict) -> list[str]:
    return ["--ros-args", "-r", f"__node:={name}", "--params-file", str(CONFIG_DIR / "nodes.yaml")] + _param_args(params)


def node_command(kind: str, name: str, params: dict) -> list[str]:
    return [sys.executable, "-m", "bench_nodes", kind] + node_ros_args(name, params)


def launch_graph(snapshot_path: Path, n_blocks: int, observers: dict[str, int] | None = None,
                 extra: list[tuple[list[str], str]] = (), timeout_s: float = 3600.0,
                 log_dir: Path | None = None, on_tick=None, single_process: bool = False) -> GraphRun:
    """Run the physics graph (each node its own process) for ``n_blocks``; ``extra`` = further
    (command, name) processes started first (recorder, analyser, daq) and stopped when physics ends;
    ``on_tick()`` is called every 50 ms while the graph runs (progress, commands). ``single_process`` runs
    the physics nodes in one process on one executor (bench_nodes.run_all) instead of one each."""
    observers = observers or {}
    env = dict(os.environ)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    log_dir = Path(log_dir or snapshot_path.parent)
    procs = {}
    logs = {}
    t0 = time.monotonic()

    def start(name, cmd):
        logs[name] = open(log_dir / f"{name}.log", "w+")
        procs[name] = subprocess.Popen(cmd, env=env, stdout=logs[name], stderr=subprocess.STDOUT,
                                       start_new_session=True)

    extra = list(extra)
    for cmd, name in extra:
        start(name, cmd)
    plan = []
    for kind, name, params in PHYSICS_NODES:
        p = dict(params, snapshot=str(snapshot_path), stop_after_blocks=n_blocks,
                 expected_subscribers=expected_subscribers(name, observers) or [""])
        plan.append((kind, name, p))
    if single_process:
        plan_file = log_dir / "single_process_plan.json"
        plan_file.write_text(json.dumps([[kind, node_ros_args(name, p)] for kind, name, p in plan]))
        start("physics", [sys.executable, "-m", "bench_nodes", "physics_all", str(plan_file)])
    else:
        for kind, name, p in plan:
            start(name, node_command(kind, name, p))

    physics_names = [n for n in procs if n not in {name for _, name in extra}]

    def stop(names, wait_s: float) -> None:
        for name in names:
            if procs[name].poll() is None:
                procs[name].send_signal(signal.SIGINT)
        for name in names:
            try:
                procs[name].wait(timeout=wait_s)
            except subprocess.TimeoutExpired:
                procs[name].kill()
                procs[name].wait()

    previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    interrupted = []

    def on_signal(signum, frame):
        interrupted.append(signum)
        for name in physics_names:  # the rest is stopped in order below
            if procs[name].poll() is None:
                procs[name].send_signal(signal.SIGINT)

    for s in previous:
        signal.signal(s, on_signal)
    try:
        physics = ["physics"] if single_process else [name for _, name, _ in PHYSICS_NODES]
        deadline = t0 + timeout_s
        while any(procs[n].poll() is None for n in physics) and time.monotonic() < deadline and not interrupted:
            dead = [n for _, n in extra if procs[n].poll() not in (None, 0)]
            if dead:  # an observer died (bad parameters, a crash): the physics would wait for it in vain
                print(f"launcher: {', '.join(dead)} exited early; stopping the graph", file=sys.stderr)
                break
            if any(procs[n].poll() not in (None, 0) for n in physics):
                # a fault: give the partners time to report it, then end the run
                end = time.monotonic() + 8.0
                while any(procs[n].poll() is None for n in physics) and time.monotonic() < end:
                    time.sleep(0.1)
                break
            if on_tick is not None:
                on_tick()
            else:
                time.sleep(0.05)
    finally:
        # Stop in dependency order, also after an error here: physics first, then the observers in reverse
        # start order (analyser and daq drain their backlog and flush it to the recorder), the recorder last.
        stop(physics_names, 30.0)
        for _, name in reversed(extra):
            stop([name], 150.0)
        for s, handler in previous.items():
            signal.signal(s, handler)
    out = {}
    for name, f in logs.items():
        f.seek(0)
        out[name] = f.read()
        f.close()
    return GraphRun({n: p.returncode for n, p in procs.items()}, out, time.monotonic() - t0, bool(interrupted))
