"""Run ``bench record`` as a child process for the recorder tests (tests only)."""
from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

from bench_bag.recover import read_records

REPO = Path(__file__).resolve().parents[2]


def start(bag: Path, *args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "bench", "record", "--out", str(bag), *args],
                            cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def live_message_count(bag: Path) -> int:
    """Messages already on disk in a bag being written (complete chunks only)."""
    path = bag / f"{bag.name}_0.mcap"
    if not path.exists():
        return 0
    return sum(1 for r, _ in read_records(path, {}) if type(r).__name__ == "Message")


def wait_until(predicate, timeout_s: float, step_s: float = 0.1) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(step_s)
    return predicate()


def wait_subscribed(pubs, timeout_s: float = 60.0) -> bool:
    return wait_until(lambda: all(p.get_subscription_count() > 0 for p in pubs), timeout_s)
