"""`bench ramp` against a running `bench up`: a second ramp while one is armed is refused ("already running"),
Ctrl-C of `bench ramp` cancels its goal and the dyno holds the load, and a ramp then completes. Every wait is
for an event (a status block, a feedback line, a process exit); the deadlines only bound the test."""
import re
import signal
import subprocess
import sys
import time

import pytest
from bench_up import ROOT, bench, up_in_background, wait_for_status, wait_for_text

from bench_wire import topics

pytestmark = pytest.mark.ros


def _brake_blocks(node, n_blocks: int, timeout_s: float = 300.0) -> dict[str, list[float]]:
    """The lever, fill, k_L, absorbed and measured torque samples of the next ``n_blocks`` BrakeState blocks."""
    import rclpy
    from bench_msgs.msg import BrakeState

    from bench_wire.qos import LOCKSTEP_QOS

    names = ("brake_lever", "brake_fill", "load_coefficient_nm_s2", "load_torque_nm", "measured_torque_nm")
    blocks = []
    sub = node.create_subscription(BrakeState, topics.BRAKE,
                                   lambda m: blocks.append({n: list(getattr(m, n)) for n in names}), LOCKSTEP_QOS)
    deadline = time.monotonic() + timeout_s
    while len(blocks) < n_blocks and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    node.destroy_subscription(sub)
    assert len(blocks) >= n_blocks, "the brake stopped publishing"
    return {n: [x for b in blocks for x in b[n]] for n in names}


def _levers_for_blocks(node, n_blocks: int, timeout_s: float = 300.0) -> list[float]:
    """The brake lever samples of the next ``n_blocks`` BrakeState blocks."""
    return _brake_blocks(node, n_blocks, timeout_s)["brake_lever"]


FEEDBACK = re.compile(r"load +([-0-9.]+) %.*lever +([0-9.]+) +fill +([0-9.]+) +absorbed +([-0-9.]+) N m")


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
        # the action moved the lever; the load follows the brake's water fill (dead time, lag), so at the end
        # of the 0.1 s lever ramp it has only begun to build (issue 11: over tens of cycles)
        fb = [tuple(map(float, m.groups())) for m in FEEDBACK.finditer(done.stderr)]
        assert len(fb) >= 3, done.stderr
        levers, fills = [f[1] for f in fb], [f[2] for f in fb]
        assert all(b >= a for a, b in zip(levers, levers[1:])) and levers[-1] > levers[0], done.stderr
        assert all(0.0 <= f <= 1.0 for f in fills) and fills[-1] < levers[-1], done.stderr
        assert all(f[3] > 0.0 for f in fb)
        assert final < 30.0 - 3.0, done.stdout
        brake = _brake_blocks(node, 20)
        assert min(brake["brake_lever"]) > max(before) and len(set(brake["brake_lever"])) == 1
        fill, lever = brake["brake_fill"], brake["brake_lever"][0]
        assert all(b >= a for a, b in zip(fill, fill[1:])) and fill[-1] > fill[0] and fill[-1] < lever
        k = brake["load_coefficient_nm_s2"]
        assert all(b >= a for a, b in zip(k, k[1:])) and k[-1] > k[0]          # the load keeps building ...
        absorbed, measured = brake["load_torque_nm"], brake["measured_torque_nm"]
        assert sum(absorbed[-10:]) > sum(absorbed[:10])                         # (per degree it has the
        assert sum(measured) < sum(absorbed)                                    # firing ripple) ... the load
                                                                                # cell lags it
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
