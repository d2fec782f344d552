"""Supervise the bench graph of ``bench up``: start the nodes of a graph spec (bench_bringup.graph), each in
its own process (or the physics in one), watch them, stop them in dependency order.

The graph continues a plant snapshot (sim_core.run.initial_state) for a given number of blocks. Parameters
come from config/nodes.yaml (ros__parameters form) plus the per-run values. Ctrl-C (SIGINT) or SIGTERM stops
every child cleanly; a child that dies takes the run down with the partners' diagnostics naming it, and
``GraphRun.first_failure`` is the node that failed first (the cause; its partners fail after it).

Isolation: every child gets the bench's DDS environment (bench_wire.qos.bench_environment: discovery on this
host only unless ROS_AUTOMATIC_DISCOVERY_RANGE says otherwise, the Fast DDS profile config/dds_profile.xml);
``namespace`` puts every node under /NAME and remaps every bench topic, service and action to /NAME/...,
so two benches in one ROS domain do not meet.
(``ros2 launch bench_bringup bench.launch.py`` starts the same spec through launch_ros.)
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

from bench_bringup import graph
from bench_bringup.graph import NodeSpec
from bench_bringup.shm_cleanup import remove_dead_segments
from bench_wire import topics
from bench_wire.qos import bench_environment
from sim_core.config import CONFIG_DIR

# after a physics process died: how long its partners get to report it before the run is ended. They find it
# lost when DDS drops its participant (the 8 s lease of config/dds_profile.xml), so this is that lease plus a
# margin for a loaded machine
LOST_PARTNER_GRACE_S = 20.0
# how long an observer or the recorder may take to finish its backlog after the physics stopped before it is
# killed: they end as soon as their backlog is done, and on a loaded machine that may be minutes (150 s lost
# the end of an analyser's output), so this only bounds a hung one
SUPPORT_STOP_S = 1800.0


@dataclass
class GraphRun:
    returncodes: dict
    stderr: dict
    wall_s: float
    interrupted: bool = False
    first_failure: str | None = None   # the node whose process failed first (exit code not 0 / 130 / -2)
    timed_out_s: float | None = None   # the wall-clock limit that stopped the physics before its last block

    @property
    def ok(self) -> bool:
        return self.timed_out_s is None and all(rc == 0 for rc in self.returncodes.values())


@dataclass(frozen=True)
class Recording:
    """Where the recorder writes (``bag``) and the run metadata it stores (``meta``, in order)."""

    bag: Path
    meta: dict


def _param_args(params: dict) -> list[str]:
    args = []
    for key, value in params.items():
        if isinstance(value, list):
            value = "[" + ",".join(f"'{v}'" for v in value) + "]"
        args += ["-p", f"{key}:={value}"]
    return args


def namespaced(name: str, namespace: str) -> str:
    """``name`` (absolute) under ``namespace`` ('' = unchanged)."""
    return f"/{namespace.strip('/')}{name}" if namespace else name


def namespace_args(namespace: str) -> list[str]:
    """ROS arguments that put a node and every bench name under ``namespace`` (none for '')."""
    if not namespace:
        return []
    args = ["-r", f"__ns:=/{namespace.strip('/')}"]
    for name in topics.bench_names():
        args += ["-r", f"{name}:={namespaced(name, namespace)}"]
    return args


def node_ros_args(name: str, params: dict, namespace: str = "") -> list[str]:
    return (["--ros-args", "-r", f"__node:={name}", *namespace_args(namespace), "--params-file",
             str(CONFIG_DIR / "nodes.yaml")] + _param_args(params))


def node_parameters(node: NodeSpec, nodes: list[NodeSpec], snapshot_path: Path, n_blocks: int,
                    external: dict[str, int] | None = None, overrides: dict | None = None) -> dict:
    """The ROS parameters of ``node`` in this run: its own, the start gate (subscriber counts of the spec plus
    ``external`` subscribers, e.g. a test's observer), the names of the spec's subscribers (named by a start
    timeout), for physics, the daq and the analyser the snapshot, and ``overrides[node.name]`` (e.g. the dyno's await_goals)."""
    params = dict(node.parameters)
    if node.role == "physics":
        params.update(snapshot=str(snapshot_path), stop_after_blocks=n_blocks)
    elif node.executable in ("daq", "analyser"):
        params.update(snapshot=str(snapshot_path))
    if node.role in ("physics", "observer"):   # the nodes with a start gate
        counts = graph.subscriber_counts(nodes)
        for topic, n in (external or {}).items():
            counts[topic] += n
        params["expected_subscribers"] = [f"{t}={counts[t]}" for t in node.publishes] or [""]
        names = {t: sorted({n.name for n in nodes if t in n.subscribes}) for t in node.publishes}
        params["expected_subscriber_nodes"] = [f"{t}={','.join(ns)}" for t, ns in names.items() if ns] or [""]
    params.update((overrides or {}).get(node.name, {}))
    return params


def node_command(node: NodeSpec, params: dict, arguments: list[str] = (), namespace: str = "") -> list[str]:
    """``python -m <package> <executable> [arguments] --ros-args ...`` (= ``ros2 run`` of the registered one)."""
    return ([sys.executable, "-m", node.package, node.executable, *arguments]
            + node_ros_args(node.name, params, namespace))


def recorder_arguments(nodes: list[NodeSpec], recording: Recording, namespace: str = "") -> list[str]:
    """The recorder's options: the spec's topics (under ``namespace``), the physical ones as block topics (strays
    are never recorded), the run metadata, its lag topic (under ``namespace``), the spec's own (``--live``)."""
    meta = [a for k, v in recording.meta.items() for a in ("--meta", f"{k}={v}")]
    recorded = [namespaced(t, namespace) for t in graph.recorded_topics(nodes)]
    blocks = [namespaced(t, namespace) for t in graph.recorded_topics(nodes) if t in topics.BLOCK_PUBLISHER]
    rec = next(n for n in nodes if n.role == "recorder")
    return (["--out", str(recording.bag), "--use-sim-time", "--topics", *recorded, *meta]
            + (["--block-topics", *blocks] if blocks else [])
            + ["--lag-topic", namespaced("/recorder/lag", namespace), *rec.arguments])


def dump_stacks(proc: subprocess.Popen, wait_s: float = 1.0) -> None:
    """Ask a node process that has to be killed for its Python stacks (SIGUSR1: bench_nodes.__main__ registers
    faulthandler for it), so that its log says where it hung."""
    try:
        proc.send_signal(signal.SIGUSR1)
        proc.wait(timeout=wait_s)
    except (OSError, subprocess.TimeoutExpired):
        pass


def launch_graph(nodes: list[NodeSpec], snapshot_path: Path, n_blocks: int, *, recording: Recording | None = None,
                 external: dict[str, int] | None = None, timeout_s: float | None = 3600.0, log_dir: Path | None = None,
                 on_tick=None, single_process: bool = False, namespace: str = "",
                 overrides: dict | None = None) -> GraphRun:
    """Run graph ``nodes`` from the snapshot for ``n_blocks``: the recorder first, then the observers, then the
    physics (each its own process, or with ``single_process`` all physics in one on one executor,
    bench_nodes.run_all); ``on_tick()`` is called every 50 ms while the graph runs (progress, commands).
    The console (role console) is the caller's own node: only counted, not started. ``namespace``: see the
    module docstring (the recorder is given the namespaced topic names); ``overrides``: per-node parameters.
    ``timeout_s``: a wall-clock limit on the physics (None: none); reaching it stops the graph like a Ctrl-C
    and is reported in ``GraphRun.timed_out_s`` (the run is then not ``ok``)."""
    env = bench_environment(dict(os.environ))
    remove_dead_segments()   # a port a dead process left locked hangs the next shared-memory participant on it
    log_dir = Path(log_dir or snapshot_path.parent)
    procs = {}
    logs = {}
    t0 = time.monotonic()

    def start(name, cmd):
        logs[name] = open(log_dir / f"{name}.log", "w+")
        procs[name] = subprocess.Popen(cmd, env=env, stdout=logs[name], stderr=subprocess.STDOUT,
                                       start_new_session=True)

    support = [n for n in nodes if n.role == "recorder"] + [n for n in nodes if n.role in ("observer", "viewer")]
    for node in support:
        args = recorder_arguments(nodes, recording, namespace) if node.role == "recorder" else []
        params = node_parameters(node, nodes, snapshot_path, n_blocks, external, overrides)
        # the recorder subscribes to the namespaced names it is given: no remapping for it
        start(node.name, node_command(node, params, args, "" if node.role == "recorder" else namespace))
    plan = [(n, node_parameters(n, nodes, snapshot_path, n_blocks, external, overrides))
            for n in nodes if n.role == "physics"]
    if single_process:
        plan_file = log_dir / "single_process_plan.json"
        plan_file.write_text(json.dumps([[n.executable, node_ros_args(n.name, p, namespace)] for n, p in plan]))
        start("physics", [sys.executable, "-m", "bench_nodes", "physics_all", str(plan_file)])
    else:
        for node, params in plan:
            start(node.name, node_command(node, params, namespace=namespace))
    support_names = [n.name for n in support]
    watched = [n.name for n in support if n.role != "viewer"]   # a live view that fails does not end the run
    physics_names = [n for n in procs if n not in support_names]

    def stop(names, wait_s: float) -> None:
        for name in names:
            if procs[name].poll() is None:
                procs[name].send_signal(signal.SIGINT)
        for name in names:
            try:
                procs[name].wait(timeout=wait_s)
            except subprocess.TimeoutExpired:
                dump_stacks(procs[name])   # where it hung, into its log
                procs[name].kill()
                procs[name].wait()

    previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    interrupted = []
    failures: list[str] = []   # in the order the launcher saw them fail
    timed_out = None

    def note_failures() -> None:
        for name, proc in procs.items():
            if name not in failures and proc.poll() not in (None, 0, 130, -2):
                failures.append(name)

    def on_signal(signum, frame):
        interrupted.append(signum)
        for name in physics_names:  # the rest is stopped in order below
            if procs[name].poll() is None:
                procs[name].send_signal(signal.SIGINT)

    for s in previous:
        signal.signal(s, on_signal)
    try:
        physics = ["physics"] if single_process else [n.name for n, _ in plan]
        deadline = None if timeout_s is None else t0 + timeout_s
        while (any(procs[n].poll() is None for n in physics) and not interrupted
               and (deadline is None or time.monotonic() < deadline)):
            note_failures()
            dead = [n for n in watched if procs[n].poll() not in (None, 0)]
            if dead:  # an observer died (bad parameters, a crash): the physics would wait for it in vain
                print(f"launcher: {', '.join(dead)} exited early; stopping the graph", file=sys.stderr)
                break
            if any(procs[n].poll() not in (None, 0) for n in physics):
                # a fault: give the partners time to report it, then end the run
                end = time.monotonic() + LOST_PARTNER_GRACE_S
                while any(procs[n].poll() is None for n in physics) and time.monotonic() < end:
                    note_failures()
                    time.sleep(0.1)
                break
            if on_tick is not None:
                on_tick()
            else:
                time.sleep(0.05)
        if (deadline is not None and time.monotonic() >= deadline and not interrupted and not failures
                and any(procs[n].poll() is None for n in physics)):
            timed_out = timeout_s
            print(f"launcher: the physics did not finish within the wall-clock limit of {timeout_s:.0f} s; "
                  "stopping the graph", file=sys.stderr)
    finally:
        # Stop in dependency order, also after an error here: physics first, then the observers in reverse
        # start order (analyser and daq drain their backlog and flush it to the recorder), the recorder last.
        stop(physics_names, 30.0)
        for name in reversed(support_names):
            stop([name], SUPPORT_STOP_S)
        for s, handler in previous.items():
            signal.signal(s, handler)
        note_failures()
        remove_dead_segments()   # what this run's killed or shared-memory peers left
    out = {}
    for name, f in logs.items():
        f.seek(0)
        out[name] = f.read()
        f.close()
    # a node that failed because a partner was lost is not the cause when the lost one failed too
    causes = [n for n in failures if "lost its publisher" not in out.get(n, "")]
    failures = causes + [n for n in failures if n not in causes]
    return GraphRun({n: p.returncode for n, p in procs.items()}, out, time.monotonic() - t0, bool(interrupted),
                    failures[0] if failures else None, timed_out)
