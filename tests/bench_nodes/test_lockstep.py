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
    return subprocess.Popen([sys.executable, str(HERE / "toy_lockstep.py"), name, str(blocks)],
                            cwd=HERE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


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
    a message naming the lost partner (how long it took is not asserted: under load it may take longer)."""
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
    assert "pong" in out_a and ("lost its publisher" in out_a or "timeout" in out_a), out_a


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
