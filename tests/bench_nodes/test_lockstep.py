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
        assert _wait_for_line(a, "running"), "ping never exchanged 20 blocks with pong, knowing its name"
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


def test_a_stall_is_a_warning_until_its_budget_then_a_fault_naming_the_late_input():
    """A partner that is late but still there: a WARN naming the late input, no fault, while the stall is within
    the budget (stall_fault_s, or STALL_FAULT_BLOCKS mean block times if longer); past it, a fault naming the
    input and saying its publisher is alive. timeout_s sets a fixed budget instead."""
    import rclpy

    from bench_nodes.lockstep import STALL_FAULT_BLOCKS

    rclpy.init()
    try:
        cases = (  # (timeout_s, stalled s, blocks done, wall s per block so far, fault, budget in the message)
            (0.0, 61.0, 0, 0.0, False, None),                      # the start: within start_timeout_s (120 s)
            (0.0, 121.0, 0, 0.0, True, 120.0),                     # past it
            (0.0, 30.0, 1, 0.01, False, None),                     # within stall_fault_s (60 s)
            (0.0, 61.0, 1, 0.01, True, 60.0),                      # past it
            (0.0, 61.0, 100, 0.2, False, None),                    # a slow graph: 500 x 0.2 s = 100 s
            (0.0, 101.0, 100, 0.2, True, STALL_FAULT_BLOCKS * 0.2),
            (1.0, 2.0, 100, 0.2, True, 1.0),                       # a fixed budget
        )
        for timeout_s, stalled, blocks, per_block, fault, budget in cases:
            node = _toy("ping", 10**6, timeout_s=timeout_s)
            node.started = True
            now = time.monotonic()
            node.blocks_done = blocks
            node._last_progress = now - stalled
            node.started_at = node._last_progress - blocks * per_block
            node._check_health()
            assert (node.error is not None) == fault, (timeout_s, stalled, blocks, node.error)
            assert node._stall_reported != fault
            if fault:
                assert (f"timeout: no block {blocks} after {budget:.1f} s on /toy/pong" in str(node.error)
                        and "although its publisher is alive" in str(node.error)), node.error
            node.destroy_node()
    finally:
        rclpy.shutdown()


def test_a_waiting_node_takes_an_input_the_executor_never_dispatched():
    """The mechanism behind a hang with the input already published: a sample in the reader whose new-data
    event is never dispatched. Here no executor runs at all: the partner's block 0 sits in ping's reader, and
    the health check of a node that has waited takes it directly, advances and counts it as recovered."""
    import rclpy

    from bench_nodes.lockstep import publish_blocking

    rclpy.init()
    try:
        ping = _toy("ping", 10)
        pong = _toy("pong", 10)
        pub = pong._outputs["/toy/pong"]
        end = time.monotonic() + 60.0
        while pub.get_subscription_count() < 1 and time.monotonic() < end:
            time.sleep(0.05)
        ping.started = True
        ping._publish(ping.initial_msgs())
        publish_blocking(pub, pong.initial_msgs()["/toy/pong"])
        assert pub.wait_for_all_acked(rclpy.duration.Duration(seconds=60.0))
        ping._check_health()                       # not waited long enough: no poll yet
        assert ping.blocks_done == 0 and ping.recovered == 0
        ping._last_progress -= 1.0
        ping._check_health()
        assert ping.blocks_done == 1 and ping.recovered == 1 and ping.values == [1.0], ping.error
        assert ping._inputs["/toy/pong"].recovered == 1
        for node in (ping, pong):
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
    said = []
    try:
        with pytest.raises(lockstep.StopRequested):
            lockstep.publish_blocking(pub, b"\x00\x01\x00\x00", warn_after_s=0.0, warn=said.append)
    finally:
        lockstep.STOP.clear()
    assert pub.attempts == 50   # it kept trying until the stop, then stopped at once
    # the wait is said once, naming the topic and back-pressure (the partners only see this node late)
    assert len(said) == 1 and "/toy/full" in said[0] and "back-pressure" in said[0], said


def test_a_node_process_ends_with_its_code_and_its_last_words_without_the_dds_teardown():
    """process_end: a process with a live rclpy node and a publisher ends at once with the code given, its
    buffered output flushed, and nothing after end_process runs (no destroy_node: the Fast DDS teardown
    deadlock of bench_nodes.process_end cannot hold it)."""
    code = ("import rclpy, sys; rclpy.init(); n = rclpy.create_node('ender'); "
            "from std_msgs.msg import String; p = n.create_publisher(String, '/ender', 10); "
            "print('last words', end=''); sys.stderr.write('to stderr'); "
            "from bench_nodes.process_end import end_process; end_process(3); print('never')")
    from bench_wire.qos import bench_environment

    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                          env=bench_environment(dict(os.environ)))
    assert proc.returncode == 3, proc.stderr
    assert proc.stdout == "last words" and proc.stderr.endswith("to stderr"), (proc.stdout, proc.stderr)
