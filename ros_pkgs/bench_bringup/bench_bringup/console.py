"""The bench console: follows /bench/status, prints progress, sends the scenario's load ramp through the
LoadRamp action (``bench up``'s own node, and the ``console`` executable of the launch file)."""
from __future__ import annotations

import sys
import time

import rclpy
from bench_msgs.action import LoadRamp
from bench_msgs.msg import BenchStatus
from rclpy.action import ActionClient
from rclpy.node import Node

from bench_wire import convert, topics
from bench_wire.qos import LATCHED


class RampClient:
    """The LoadRamp action client (the console and ``bench ramp``): a RampCommand in, the goal's futures out."""

    def __init__(self, node: Node) -> None:
        self.client = ActionClient(node, LoadRamp, topics.LOAD_RAMP)

    def ready(self) -> bool:
        return self.client.server_is_ready()

    def wait(self, timeout_s: float) -> bool:
        return self.client.wait_for_server(timeout_sec=timeout_s)

    def send(self, cmd, on_feedback=None):
        """Send ``cmd`` (sim_core.run.scenarios.RampCommand); returns the goal-handle future."""
        return self.client.send_goal_async(convert.ramp_goal(cmd, LoadRamp.Goal), feedback_callback=on_feedback)


class Console:
    """Progress lines per graph cycle from /bench/status; sends ``ramp_command`` once the dyno answers."""

    def __init__(self, blocks_per_cycle: int, quiet: bool = False, ramp_command=None, node: Node | None = None):
        self.node = node or Node("bench_console")
        self.bpc = blocks_per_cycle
        self.quiet = quiet
        self.ramp_command = ramp_command  # sim_core.run.scenarios.RampCommand to send, or None
        self.status = None
        self.last_cycle = -1
        self.node.create_subscription(BenchStatus, topics.STATUS, self._on_status, LATCHED)
        self.ramp = RampClient(self.node)
        self.goal_future = None
        self.result_future = None
        self.ramp_result = None
        self.alarm = ""   # BenchStatus.message of the first ALARM seen (a limit alarm or an emergency stop)
        self.t0 = time.monotonic()

    def _on_status(self, msg) -> None:
        self.status = msg
        # the message names the alarm from the ALARM status on, STOPPED included (a keep-last-1 reader may get
        # only the STOPPED that follows an emergency stop at once); 'WARN ...' is a warning in force
        if (msg.state == "ALARM" or (msg.message and not msg.message.startswith("WARN "))) and not self.alarm:
            self.alarm = msg.message or "ALARM"
            print(f"bench up: ALARM at block {msg.block_index}: {self.alarm}", file=sys.stderr, flush=True)
        cycle = int(msg.block_index) // self.bpc
        if cycle != self.last_cycle and not self.quiet:
            self.last_cycle = cycle
            print(f"[{time.monotonic() - self.t0:7.1f} s] graph cycle {cycle:4d}  {msg.state:8s} "
                  f"speed {msg.speed_rpm:7.1f} rpm  load {msg.load_pct:5.1f} %", file=sys.stderr, flush=True)

    def tick(self) -> None:
        rclpy.spin_once(self.node, timeout_sec=0.05)
        cmd = self.ramp_command
        if cmd is not None and self.goal_future is None and self.ramp.ready():
            print(f"bench up: LoadRamp -> {cmd.target_load_pct:g} % (at {cmd.reference_speed_rpm:g} rpm) over "
                  f"{cmd.duration_s:g} s from sim time {cmd.start_time_s:.4f} s", file=sys.stderr)
            self.goal_future = self.ramp.send(cmd)
        if self.goal_future is not None and self.goal_future.done() and self.result_future is None:
            self.result_future = self.goal_future.result().get_result_async()
        if self.result_future is not None and self.result_future.done() and self.ramp_result is None:
            self.ramp_result = self.result_future.result().result
            print(f"bench up: LoadRamp: {self.ramp_result.message} (load {self.ramp_result.final_load_pct:.1f} %, "
                  f"{self.ramp_result.final_speed_rpm:.1f} rpm)", file=sys.stderr)

    @property
    def stopped(self) -> bool:
        return self.status is not None and self.status.state == "STOPPED"

    def close(self) -> None:
        self.node.destroy_node()


def main(argv: list[str] | None = None) -> int:
    """The ``console`` executable of the launch file: parameter ``snapshot`` (the run's initial state, for the
    ramp and the block size), ``send_ramp``; exits when the bench status says STOPPED."""
    from sim_core.run import snapshot as snapshots

    rclpy.init(args=["console", *(sys.argv[1:] if argv is None else argv)])
    node = Node("bench_console")
    node.declare_parameter("snapshot", "")
    node.declare_parameter("send_ramp", True)
    try:
        snap = snapshots.load(node.get_parameter("snapshot").value)
    except (OSError, ValueError) as exc:
        print(f"console: error: parameter snapshot: {exc}", file=sys.stderr)
        return 2
    ramp = snap.ramp if node.get_parameter("send_ramp").value else None
    console = Console(720 // snap.block_deg, ramp_command=ramp, node=node)
    try:
        while rclpy.ok() and not console.stopped:
            console.tick()
    except KeyboardInterrupt:
        pass
    finally:
        console.close()
        rclpy.try_shutdown()
    return 0
