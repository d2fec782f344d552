"""Run one physics node in this process: the ``cylinder``, ``fuel_pump``, ``dyno`` and ``turbocharger``
executables (``ros2 run bench_nodes cylinder --ros-args -p index:=3``; ``python -m bench_nodes cylinder ...``).
 Exit code 0 at the end of the run, 3 on a lock-step
fault (the message names the topic and partner), 2 on bad parameters.
"""
from __future__ import annotations

import signal
import sys
import time

import rclpy

from bench_nodes import compile_report
from bench_nodes.lockstep import LockstepError, request_stop, spin_until_done
from bench_nodes.process_end import end_process


def node_class(kind: str):
    if kind == "cylinder":
        from bench_nodes.cylinder import CylinderNode as cls
    elif kind == "fuel_pump":
        from bench_nodes.fuel_pump import FuelPumpNode as cls
    elif kind == "dyno":
        from bench_nodes.dyno import DynoNode as cls
    elif kind == "turbocharger":
        from bench_nodes.turbocharger import TurbochargerNode as cls
    else:
        raise ValueError(f"node kind = {kind!r}: must be cylinder, fuel_pump, dyno or turbocharger")
    return cls


def cylinder(argv: list[str] | None = None) -> int:
    return run_physics_node("cylinder", argv)


def fuel_pump(argv: list[str] | None = None) -> int:
    return run_physics_node("fuel_pump", argv)


def dyno(argv: list[str] | None = None) -> int:
    return run_physics_node("dyno", argv)


def turbocharger(argv: list[str] | None = None) -> int:
    return run_physics_node("turbocharger", argv)


def run_physics_node(kind: str, argv: list[str] | None = None) -> int:
    """Spin one physics node of ``kind`` until its run ends; ``argv`` = sys.argv without the program name."""
    argv = [kind] + list(sys.argv[1:] if argv is None else argv)
    # our own signal handling: Ctrl-C / SIGTERM end the spin loop (also a publish waiting on back-pressure),
    # the node flushes for at most a second and the process ends at once (bench_nodes.process_end)
    rclpy.init(args=argv, signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    stop = []

    def on_signal(*_):
        stop.append(1)
        request_stop()

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, on_signal)
    try:
        node = node_class(kind)()
    except (ValueError, FileNotFoundError) as exc:
        print(f"{kind}: error: {exc}", file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    from bench_msgs.msg import BenchStatus

    from bench_wire import topics
    from bench_wire.qos import LATCHED

    if kind != "dyno":
        node.follow_bench_status(topics.STATUS, BenchStatus, LATCHED)
    code = 0
    try:
        import os
        prof_dir = os.environ.get("BENCH_PROFILE_DIR")
        if prof_dir:
            import cProfile
            prof = cProfile.Profile(time.thread_time)
            prof.runcall(spin_until_done, node, stop=lambda: bool(stop))
            prof.dump_stats(f"{prof_dir}/{node.get_name()}.prof")
        else:
            spin_until_done(node, stop=lambda: bool(stop))
        if node.started_at is not None and node.finished_at is not None:
            # wall time of the block exchange itself (start-up and teardown excluded), for benchmarks
            print(f"lockstep: {node.get_name()} {node.blocks_done} blocks in "
                  f"{node.finished_at - node.started_at:.3f} s ({compile_report.process_summary()})", flush=True)
    except LockstepError as exc:
        print(f"error: {exc}", file=sys.stderr, flush=True)
        code = 3
    except BaseException:   # a bug: say where; the process still ends without the DDS teardown
        import traceback

        traceback.print_exc()
        code = 1
    # outputs flushed by spin_until_done: end without destroy_node / shutdown (process_end: a Fast DDS deadlock)
    end_process(130 if stop and code == 0 else code)
