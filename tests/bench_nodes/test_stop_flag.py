"""The stop request of the node executables survives a burst of signals (bench_nodes.stop_flag)."""
from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

from bench_nodes.stop_flag import StopFlag

# A child whose main thread sets the flag over and over (as the recorder does on a write error) while its
# SIGINT handler sets it too (as every executable does): a handler that runs inside the main thread's own
# set() must not wait for it. With threading.Event this hangs (or
# overflows the stack with nested handlers) within a second.
CHILD = """
import signal, sys, time
from bench_nodes import lockstep
handled = [0]
def on_signal(*_):
    handled[0] += 1
    lockstep.request_stop()
signal.signal(signal.SIGINT, on_signal)
print("ready", flush=True)
end = time.monotonic() + {run_s}
while time.monotonic() < end:
    lockstep.STOP.set()
    lockstep.STOP.clear()
signal.signal(signal.SIGINT, signal.SIG_IGN)   # the burst goes on until this process is gone
print(handled[0], flush=True)
"""


def test_the_flag_is_set_cleared_and_read_like_an_event():
    flag = StopFlag()
    assert not flag.is_set()
    flag.set()
    flag.set()
    assert flag.is_set()
    flag.clear()
    assert not flag.is_set()


def test_a_burst_of_sigints_inside_the_stop_request_does_not_hang_the_process():
    run_s = 3.0
    child = subprocess.Popen([sys.executable, "-c", CHILD.format(run_s=run_s)], stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "ready"
        sent = 0
        give_up = time.monotonic() + 120.0   # a hang detector, far beyond the child's run_s on any machine
        while child.poll() is None and time.monotonic() < give_up:
            child.send_signal(signal.SIGINT)
            sent += 1
            time.sleep(0.0005)   # a signal lands in the middle of a set() often, without nesting handlers deeply
        if child.poll() is None:
            pytest.fail(f"the child hung after {sent} SIGINTs (a handler waiting for a lock its thread holds)")
        handled = int(child.stdout.read().split()[-1])
    finally:
        if child.poll() is None:
            child.kill()
        child.wait()
    assert child.returncode == 0
    assert handled > 10, f"only {handled} of {sent} signals reached the handler: the burst did not test it"
