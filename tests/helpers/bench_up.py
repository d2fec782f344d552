"""`bench up` in the background for graph tests, and waiting for its events (tests only)."""
from __future__ import annotations

import selectors
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = str(ROOT / "config" / "scenarios" / "load_ramp.yaml")


def up_in_background(tmp_path: Path, *extra: str) -> tuple[subprocess.Popen, Path]:
    bag_dir = tmp_path / "bag"
    proc = subprocess.Popen([sys.executable, "-m", "bench", "up", SCENARIO, "--no-ramp", "--out", str(bag_dir),
                             "-q", *extra], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return proc, bag_dir


def wait_for_status(node, timeout_s: float = 300.0, min_block: int = 1):
    """The latest /bench/status once its block index reaches ``min_block`` (None at the deadline)."""
    import rclpy
    from bench_msgs.msg import BenchStatus

    from bench_wire import topics
    from bench_wire.qos import LATCHED

    seen = []
    sub = node.create_subscription(BenchStatus, topics.STATUS, seen.append, LATCHED)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and not (seen and seen[-1].block_index >= min_block):
        rclpy.spin_once(node, timeout_sec=0.1)
    node.destroy_subscription(sub)
    return seen[-1] if seen else None


def wait_for_text(stream, text: str, timeout_s: float = 300.0) -> list[str]:
    """Lines read from ``stream`` up to and including the first one holding ``text`` ([] at EOF/deadline)."""
    sel = selectors.DefaultSelector()
    sel.register(stream, selectors.EVENT_READ)
    lines: list[str] = []
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if sel.select(timeout=1.0):
            line = stream.readline()
            if not line:
                return []
            lines.append(line)
            if text in line:
                return lines
    return []


def bench(*args: str, timeout: float = 900.0, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "bench", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout, **kw)
