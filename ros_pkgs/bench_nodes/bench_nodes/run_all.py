"""Run every physics node of the bench in THIS process on one executor (``bench up --single-process``).

``python -m bench_nodes physics_all PLAN.json``: the plan is the launcher's list of [kind, ros-args] pairs,
the same arguments the separate processes would get. Exit code 0 when every node finished its blocks,
3 when one reported a lock-step fault, 2 on bad parameters.
"""
from __future__ import annotations

import json
import signal
import sys

import rclpy

from bench_nodes.lockstep import StopRequested, make_executor, request_stop
from bench_nodes.process_end import end_process
from bench_nodes.run import node_class


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    plan = json.loads(open(argv[0]).read())
    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    stop = []

    def on_signal(*_):
        stop.append(1)
        request_stop()

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, on_signal)
    from bench_msgs.msg import BenchStatus

    from bench_wire import topics
    from bench_wire.qos import LATCHED

    nodes = []
    for kind, ros_args in plan:
        try:
            node = node_class(kind)(cli_args=ros_args)
        except (ValueError, FileNotFoundError) as exc:  # bad parameters (ParameterError) or snapshot
            print(f"{kind}: error: {exc}", file=sys.stderr, flush=True)
            for n in nodes:
                n.destroy_node()
            rclpy.try_shutdown()
            return 2
        if kind != "dyno":
            node.follow_bench_status(topics.STATUS, BenchStatus, LATCHED)
        node.stop_requested = lambda: bool(stop)
        nodes.append(node)
    executor = make_executor()
    for node in nodes:
        executor.add_node(node)
    code = 0
    try:
        while not stop and not all(n.finished or n.error for n in nodes):
            try:
                executor.spin_once(timeout_sec=0.1)
            except StopRequested:
                break
        for n in nodes:
            if n.started_at is not None and n.finished_at is not None:
                print(f"lockstep: {n.get_name()} {n.blocks_done} blocks in {n.finished_at - n.started_at:.3f} s",
                      flush=True)
        for n in nodes:
            if n.error is not None:
                print(f"error: {n.error}", file=sys.stderr, flush=True)
                code = 3
        for n in nodes:
            # normal end: until every reader has it (lockstep.spin_until_done); a stop: within the 5 s budget
            n.flush_outputs(0.3 if stop else None if code == 0 else 0.5)
    except BaseException:   # a bug: say where; the process still ends without the DDS teardown
        import traceback

        traceback.print_exc()
        code = 1
    # outputs flushed: end without destroy_node / shutdown (bench_nodes.process_end: a Fast DDS deadlock)
    end_process(130 if stop and code == 0 else code)
