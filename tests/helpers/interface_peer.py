"""A separate process for the transport tests: publishes every message type, serves the bench services
and the LoadRamp action (trivially), until told to stop by stdin closing or a timeout."""
import sys
import threading
import time

import rclpy
from rclpy.action import ActionServer
from rclpy.node import Node
from sample_messages import fill

from bench_wire import messages as msg_defs


def main() -> None:
    seed = int(sys.argv[1])
    rclpy.init()
    node = Node("interface_peer")
    pubs = []
    for name in msg_defs.message_names():
        cls = msg_defs.rclpy_class(name)
        pubs.append((node.create_publisher(cls, "/peer/" + name.split("/")[-1], 10), fill(cls, seed, 3)))
    hold = msg_defs.rclpy_class("bench_msgs/srv/Hold")
    stop = msg_defs.rclpy_class("bench_msgs/srv/Stop")
    ramp = msg_defs.rclpy_class("bench_msgs/action/LoadRamp")

    def on_hold(req, res):
        res.success, res.message, res.load_pct = True, "held", 42.5
        return res

    def on_stop(req, res):
        res.success, res.message = True, "stopping: " + req.reason
        return res

    def on_ramp(goal):
        fb = ramp.Feedback()
        for i in range(3):
            fb.elapsed_s, fb.current_load_pct, fb.speed_rpm = 0.1 * i, 10.0 + i, 1180.0
            goal.publish_feedback(fb)
            time.sleep(0.05)
        goal.succeed()
        res = ramp.Result()
        res.success, res.message = True, "done"
        res.final_load_pct, res.final_speed_rpm = goal.request.target_load_pct, 1170.0
        return res

    node.create_service(hold, "/peer/hold", on_hold)
    node.create_service(stop, "/peer/stop", on_stop)
    ActionServer(node, ramp, "/peer/load_ramp", on_ramp)

    done = threading.Event()
    threading.Thread(target=lambda: (sys.stdin.read(), done.set()), daemon=True).start()
    deadline = time.monotonic() + 60.0
    executor = rclpy.executors.MultiThreadedExecutor(num_threads=2)
    executor.add_node(node)
    while not done.is_set() and time.monotonic() < deadline:
        for pub, msg in pubs:
            pub.publish(msg)
        executor.spin_once(timeout_sec=0.05)
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
