"""`bench ramp` against a running `bench up`: a second ramp while one is armed is refused ("already running"),
Ctrl-C of `bench ramp` cancels its goal and the dyno holds the load, and a ramp then completes. Every wait is
for an event (a status block, a feedback line, a process exit); the deadlines only bound the test."""
import signal
import subprocess
import sys
import time

import pytest
from bench_up import ROOT, bench, up_in_background, wait_for_status, wait_for_text

from bench_wire import topics

pytestmark = pytest.mark.ros


def _levers_for_blocks(node, n_blocks: int, timeout_s: float = 300.0) -> list[float]:
    """The brake lever samples of the next ``n_blocks`` BrakeState blocks."""
    import rclpy
    from bench_msgs.msg import BrakeState

    from bench_wire.qos import LOCKSTEP_QOS

    blocks = []
    sub = node.create_subscription(BrakeState, topics.BRAKE, lambda m: blocks.append(list(m.brake_lever)),
                                   LOCKSTEP_QOS)
    deadline = time.monotonic() + timeout_s
    while len(blocks) < n_blocks and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    node.destroy_subscription(sub)
    assert len(blocks) >= n_blocks, "the brake stopped publishing"
    return [x for b in blocks for x in b]


def test_second_ramp_refused_ctrl_c_cancels_and_holds_then_a_ramp_completes(tmp_path):
    import rclpy
    from bench_msgs.srv import Stop
    from rclpy.node import Node

    proc, _ = up_in_background(tmp_path, "--cycles", "2000", "--no-record")
    rclpy.init()
    node = Node("bench_ramp_test")
    armed = None
    try:
        assert wait_for_status(node) is not None, "bench did not come up"
        before = _levers_for_blocks(node, 5)
        assert len(set(before)) == 1
        # a ramp armed far in the future: accepted, it sends feedback every block while it waits
        armed = subprocess.Popen([sys.executable, "-m", "bench", "ramp", "--to", "60", "--over", "0.5", "--at",
                                  "1e4", "--timeout", "600"], cwd=ROOT, stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True)
        assert wait_for_text(armed.stderr, "load"), "no feedback from the armed ramp"
        second = bench("ramp", "--to", "50", "--over", "0.1", timeout=300)
        assert second.returncode == 1, second.stdout + second.stderr
        assert "a ramp is already running" in second.stdout, second.stdout + second.stderr
        # Ctrl-C of the first: its goal is cancelled and the dyno holds where it is
        armed.send_signal(signal.SIGINT)
        out, err = armed.communicate(timeout=300)
        assert armed.returncode == 1, out + err
        assert "cancelled: holding" in out, out + err
        held = _levers_for_blocks(node, 30)
        assert set(held) == set(before), "the cancelled ramp moved the brake lever"
        # and the bench takes a new ramp, which completes
        done = bench("ramp", "--to", "30", "--over", "0.1", timeout=600)
        assert done.returncode == 0, done.stdout + done.stderr
        assert "ramp complete" in done.stdout
        final = float(done.stdout.split("load")[1].split("%")[0])
        assert final == pytest.approx(30.0, abs=3.0)
        after = _levers_for_blocks(node, 5)
        assert min(after) > max(before)
        stop = node.create_client(Stop, topics.STOP)
        assert stop.wait_for_service(timeout_sec=60)
        fut = stop.call_async(Stop.Request(reason="test done"))
        rclpy.spin_until_future_complete(node, fut, timeout_sec=60)
        assert fut.result().success
        proc.wait(timeout=300)
    finally:
        node.destroy_node()
        rclpy.shutdown()
        for p in (armed, proc):
            if p is not None and p.poll() is None:
                p.send_signal(signal.SIGINT)
                try:
                    p.wait(timeout=60)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
    assert proc.returncode == 0, proc.stderr.read()[-3000:] if proc.stderr else ""


def test_bench_ramp_without_a_bench_says_so():
    out = bench("ramp", "--to", "50", "--over", "0.1", "--timeout", "3", timeout=120)
    assert out.returncode == 1 and "no bench answers" in out.stderr, out.stderr
