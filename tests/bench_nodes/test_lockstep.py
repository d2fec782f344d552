"""The lock-step block exchange over real DDS between separate processes: exact schedule, fault detection."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.ros
HERE = Path(__file__).resolve().parents[1] / "helpers"  # the helper scripts


def _start(name, blocks):
    from bench_wire.qos import bench_environment

    return subprocess.Popen([sys.executable, str(HERE / "toy_lockstep.py"), name, str(blocks)],
                            cwd=HERE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=bench_environment(dict(os.environ)))


def test_two_processes_follow_the_jacobi_schedule_exactly():
    blocks = 200
    a, b = _start("ping", blocks), _start("pong", blocks)
    out_a, _ = a.communicate(timeout=120)
    out_b, _ = b.communicate(timeout=120)
    assert a.returncode == 0 and b.returncode == 0, (out_a, out_b)
    # value_k(ping) = value_{k-1}(pong) + 1 and vice versa, both starting at 0: after n blocks each node
    # has added the two increments alternately, so ping ends at (n/2)*11 when n is even.
    assert float(out_a.split()[-1]) == blocks / 2 * 11.0
    assert float(out_b.split()[-1]) == blocks / 2 * 11.0


def _wait_for_line(proc, text, deadline_s=120.0):
    """Read ``proc``'s stdout until a line holding ``text`` (the deadline only bounds the test)."""
    import selectors
    sel = selectors.DefaultSelector()
    sel.register(proc.stdout, selectors.EVENT_READ)
    end = time.monotonic() + deadline_s
    while time.monotonic() < end:
        if sel.select(timeout=1.0):
            line = proc.stdout.readline()
            if not line:
                return False
            if text in line:
                return True
    return False


def test_kill_of_a_partner_stops_the_other_with_an_error_naming_it():
    """Once both exchange blocks (an event, not a sleep), SIGKILL of one: the other stops with exit 3 and
    a message naming the lost partner, found by DDS liveliness (the participant lease of config/dds_profile.xml),
    not by a wall-clock timeout (the toy has none; how long it took is not asserted)."""
    a, b = _start("ping", 10**9), _start("pong", 10**9)
    try:
        assert _wait_for_line(a, "running"), "ping never exchanged 20 blocks with pong"
        assert a.poll() is None and b.poll() is None
        os.kill(b.pid, signal.SIGKILL)
        out_a, err_a = a.communicate(timeout=120)
        b.wait(timeout=60)
    finally:
        for p in (a, b):
            if p.poll() is None:
                p.kill()
                p.wait()
    assert a.returncode == 3, (out_a, err_a)
    assert "lost its publisher (pong)" in out_a and "timeout" not in out_a, out_a


def test_a_partner_that_stops_after_our_own_stop_request_is_not_a_fault():
    """Ctrl-C reaches every node of the graph at once; a node whose partner exits first must stop cleanly
    (exit 130), not report the partner as lost (exit 3). The same silence without a stop request is a fault."""
    import rclpy

    sys.path.insert(0, str(HERE))
    from toy_lockstep import ToyNode

    rclpy.init()
    try:
        for stop_requested, fault in ((True, False), (False, True)):
            node = ToyNode("ping", 10)
            node.started = True
            inp = node._inputs["/toy/pong"]
            inp.publisher_seen, inp.publisher_names = True, "pong"   # seen once, now gone
            node.stop_requested = lambda: stop_requested
            node._check_health()
            assert (node.error is not None) == fault, node.error
            if fault:
                assert "lost its publisher (pong)" in str(node.error)
            node.destroy_node()
    finally:
        rclpy.shutdown()


def _toy(*args, **kwargs):
    sys.path.insert(0, str(HERE))
    from toy_lockstep import ToyNode

    return ToyNode(*args, **kwargs)


def test_a_stall_is_a_warning_and_a_fault_only_when_asked_for():
    """A partner that is late by minutes but still there: a WARN naming the late input, no fault; with the
    opt-in timeout_s the same stall is the old timeout fault."""
    import rclpy

    rclpy.init()
    try:
        for timeout_s, fault in ((0.0, False), (1.0, True)):
            node = _toy("ping", 10, timeout_s=timeout_s)
            node.started = True
            node._last_progress = time.monotonic() - 120.0
            node._check_health()
            assert (node.error is not None) == fault, node.error
            assert node._stall_reported != fault
            if fault:
                assert "timeout: no block 0 after 1.0 s on /toy/pong" in str(node.error)
            node.destroy_node()
    finally:
        rclpy.shutdown()


def test_a_start_timeout_names_every_node_that_did_not_come_up():
    import rclpy

    rclpy.init()
    try:
        node = _toy("ping", 10, extra_params={"expected_subscriber_nodes": ["/toy/ping=pong,ghost"],
                                             "start_timeout_s": 0.1})
        node._created -= 10.0
        node._check_health()
        assert node.error is not None
        assert "not up: ghost (no subscription on /toy/ping), pong (no subscription on /toy/ping)" in str(node.error)
        node.destroy_node()
    finally:
        rclpy.shutdown()


def test_a_publish_held_by_back_pressure_ends_when_the_process_is_asked_to_stop():
    """publish_blocking retries while the reader's history is full (no deadline: a slow reader is not a fault),
    and gives up at once with StopRequested once request_stop() was called (SIGINT/SIGTERM)."""
    from rclpy._rclpy_pybind11 import RCLError

    from bench_nodes import lockstep

    class FullHistory:
        topic_name = "/toy/full"
        attempts = 0

        def publish(self, data):
            self.attempts += 1
            if self.attempts == 50:
                lockstep.request_stop()
            raise RCLError("cannot publish data, at ...")

    pub = FullHistory()
    try:
        with pytest.raises(lockstep.StopRequested):
            lockstep.publish_blocking(pub, b"\x00\x01\x00\x00")
    finally:
        lockstep.STOP.clear()
    assert pub.attempts == 50   # it kept trying until the stop, then stopped at once


def test_a_teardown_that_hangs_is_ended_by_the_watchdog():
    """bound_teardown arms faulthandler's C watchdog: a process stuck after it (here in a long sleep) is ended
    with exit code 1 and a dump of where it hung, instead of lingering (the test's own wait only bounds it)."""
    code = "from bench_nodes.lockstep import bound_teardown; bound_teardown(0.5); import time; time.sleep(600)"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1, proc.stderr
    assert "Timeout" in proc.stderr and '"<string>", line 1' in proc.stderr   # it says where it hung
