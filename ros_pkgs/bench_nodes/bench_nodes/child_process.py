"""Node processes a command starts beside its own work (the live view, the pressure analyser): stopping them."""
from __future__ import annotations

import signal
import subprocess


def stop_process(proc: subprocess.Popen, timeout_s: float = 10.0) -> int:
    """SIGINT the process (a node then drains and writes what it holds), wait ``timeout_s``, else kill it;
    its exit code."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    return proc.returncode
