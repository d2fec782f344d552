"""``bench estop [--reason TEXT]``: emergency stop of the running bench (service /bench/emergency_stop).

The dyno goes to ALARM naming the reason (/bench/status, /diagnostics), then STOPPED after the block in progress:
every node finishes its block and exits, the recorder closes the bag. Exit code 0 when the bench confirmed,
1 when no bench answered.
"""
from __future__ import annotations

import sys

HELP = "emergency stop of the running bench (/bench/emergency_stop): ALARM, then a controlled stop, bag closed"


def add_arguments(p) -> None:
    p.add_argument("--reason", default="operator", metavar="TEXT", help="why (recorded in the status and the "
                   "diagnostics; default 'operator')")
    p.add_argument("--timeout", type=float, default=20.0, metavar="S", help="give up after S wall seconds")


def run(args) -> int:
    import rclpy
    from bench_msgs.srv import Stop
    from rclpy.node import Node

    from bench_wire import topics

    rclpy.init()
    node = Node("bench_estop")
    try:
        client = node.create_client(Stop, topics.EMERGENCY_STOP)
        if not client.wait_for_service(timeout_sec=args.timeout):
            print(f"bench estop: no bench answers on {topics.EMERGENCY_STOP} (is `bench up` running?)",
                  file=sys.stderr)
            return 1
        fut = client.call_async(Stop.Request(reason=args.reason))
        rclpy.spin_until_future_complete(node, fut, timeout_sec=args.timeout)
        if not fut.done() or fut.result() is None:
            print("bench estop: the bench did not answer in time", file=sys.stderr)
            return 1
        print(f"bench estop: {fut.result().message}")
        return 0 if fut.result().success else 1
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
