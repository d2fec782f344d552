"""``bench ramp --to PCT --over SECONDS [--at SIM_TIME]``: command a brake load ramp on the running bench
(LoadRamp action).

Prints the feedback as it comes and the result; Ctrl-C cancels the ramp (the dyno then holds the load).
Exit code 0 when the ramp completed, 1 when it was refused or cancelled.
"""
from __future__ import annotations

import signal
import sys
import time

HELP = "ramp the brake load of the running bench (LoadRamp action on /dyno/load_ramp)"


def add_arguments(p) -> None:
    p.add_argument("--to", dest="target", type=float, required=True, metavar="PCT",
                   help="target load, %% of full-load torque at the current speed (0..110)")
    p.add_argument("--over", dest="duration", type=float, required=True, metavar="S", help="ramp time [s] (> 0)")
    p.add_argument("--at", dest="start_time", type=float, default=0.0, metavar="S",
                   help="start at sim time S [s] (the first block beginning at or after it); default: now")
    p.add_argument("--at-speed", dest="reference_speed", type=float, default=0.0, metavar="RPM",
                   help="take the target as %% of full-load torque at RPM (default: the current speed)")
    p.add_argument("--timeout", type=float, default=60.0, metavar="S", help="give up after S wall seconds")


def run(args) -> int:
    import rclpy
    from rclpy.node import Node
    from rclpy.signals import SignalHandlerOptions

    from bench_bringup.console import RampClient
    from bench_nodes.dyno import ramp_refusal
    from bench_wire import topics
    from sim_core.run.scenarios import RampCommand

    refusal = ramp_refusal(args.target, args.duration, args.start_time, args.reference_speed)
    if refusal:   # the dyno would reject it too: say why here
        print(f"bench ramp: refused: {refusal}", file=sys.stderr)
        return 1

    # rclpy's own SIGINT handler shuts the context down, after which the cancel below could not be sent (Ctrl-C
    # then left the goal armed on the dyno): keep Python's, which raises KeyboardInterrupt and nothing else
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = Node("bench_ramp")
    client = RampClient(node)
    try:
        if not client.wait(min(args.timeout, 20.0)):
            print(f"bench ramp: no bench answers on {topics.LOAD_RAMP} (is `bench up` running?)", file=sys.stderr)
            return 1

        def on_feedback(fb):
            f = fb.feedback
            print(f"  t = {f.elapsed_s:6.3f} s  load {f.current_load_pct:6.1f} %  speed {f.speed_rpm:7.1f} rpm  "
                  f"lever {f.brake_lever:5.3f}  fill {f.brake_fill:5.3f}  absorbed {f.load_torque_nm:7.1f} N m",
                  file=sys.stderr)

        fut = client.send(RampCommand(args.target, args.duration, args.start_time, args.reference_speed), on_feedback)
        deadline = time.monotonic() + args.timeout
        rclpy.spin_until_future_complete(node, fut, timeout_sec=args.timeout)
        handle = fut.result()
        if handle is None or not handle.accepted:
            print("bench ramp: the bench rejected the goal (beyond the brake at this speed, the bench in ALARM "
                  "or stopping: the dyno's log says which; /bench/status shows the state)", file=sys.stderr)
            return 1
        res_fut = handle.get_result_async()
        # Ctrl-C sets a flag (a KeyboardInterrupt raised inside the executor could leave it half-way through a
        # callback, and the cancel's answer would then never be handled); the loop then cancels the goal
        interrupted = []
        previous = signal.signal(signal.SIGINT, lambda *_: interrupted.append(1))
        try:
            while not res_fut.done() and time.monotonic() < deadline and not interrupted:
                rclpy.spin_once(node, timeout_sec=0.1)
        finally:
            signal.signal(signal.SIGINT, previous)
        if interrupted and not res_fut.done():
            cancel = handle.cancel_goal_async()
            rclpy.spin_until_future_complete(node, cancel, timeout_sec=30.0)
            rclpy.spin_until_future_complete(node, res_fut, timeout_sec=30.0)
        if not res_fut.done():
            print("bench ramp: timed out waiting for the result", file=sys.stderr)
            return 1
        res = res_fut.result().result
        print(f"bench ramp: {res.message}; load {res.final_load_pct:.1f} %, speed {res.final_speed_rpm:.1f} rpm")
        return 0 if res.success else 1
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
