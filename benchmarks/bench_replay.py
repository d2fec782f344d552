"""Replay speed (issue 12, target 4): `bench replay BAG --rate 0` into a recorder of every topic, the
player's wall time against the bag's simulated time, and whether the recorder got every message.

    .venv/bin/python benchmarks/bench_replay.py BAG

Prints figures; asserts nothing.
"""
from __future__ import annotations

import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _count(bag: Path) -> tuple[dict[str, int], float]:
    """({topic: messages}, simulated seconds) from a bag's metadata.yaml."""
    import yaml

    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    counts = {t["topic_metadata"]["name"]: int(t["message_count"]) for t in meta["topics_with_message_count"]}
    return counts, meta["duration"]["nanoseconds"] * 1e-9


def measure(bag: Path, tmp: Path) -> dict:
    """{sim_s, wall_s, x_real_time, sent, lost, recorder_cpu_s} of one replay at --rate 0 into ``bench record``:
    ``lost`` sums, over the bag's topics (but /clock, which the player makes anew), what the recorder got fewer
    than the bag; ``recorder_cpu_s`` is the recorder's process CPU time from its summary line."""
    out = tmp / "replayed"
    rec = subprocess.Popen([sys.executable, "-m", "bench", "record", "--out", str(out)], cwd=ROOT,
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        time.sleep(2.0)   # the recorder subscribes to topics as they appear; the player waits for it below
        play = subprocess.run([sys.executable, "-m", "bench", "replay", str(bag), "--rate", "0",
                               "--wait-for-subscribers", "60"], cwd=ROOT, capture_output=True, text=True)
    finally:
        rec.send_signal(signal.SIGINT)
        rec_out, rec_err = rec.communicate(timeout=300)
    cpu = re.search(r"recorder: .*process CPU ([0-9.]+) s", rec_out + rec_err)
    m = re.search(r"player: (\d+) messages on \d+ topics in ([0-9.]+) s", play.stderr + play.stdout)
    if play.returncode != 0 or m is None:
        raise RuntimeError(f"replay failed: {play.stderr[-500:]}")
    sent, wall = int(m.group(1)), float(m.group(2))
    original, sim_s = _count(bag)
    recorded, _ = _count(out)
    lost = sum(max(n - recorded.get(t, 0), 0) for t, n in original.items() if t != "/clock")
    return {"sim_s": sim_s, "wall_s": wall, "x_real_time": sim_s / wall, "sent": sent, "lost": lost,
            "recorder_cpu_s": float(cpu.group(1)) if cpu else float("nan")}


def main() -> None:
    bag = Path(sys.argv[1])
    with tempfile.TemporaryDirectory() as tmp:
        r = measure(bag, Path(tmp))
    print(f"replay --rate 0 of {bag} ({r['sim_s']:.2f} s simulated): {r['wall_s']:.2f} s wall, "
          f"{r['x_real_time']:.2f}x real time; {r['sent']} messages sent, {r['lost']} lost")


if __name__ == "__main__":
    main()
