"""Truncated or garbage bags given to the verbs that read bags: one line of error naming the input, exit 2,
never a traceback (issue 13, point 5)."""
import subprocess
import sys
from pathlib import Path

import pytest
from bag_samples import messages, write_bag

ROOT = Path(__file__).resolve().parents[2]
VERBS = ("bag-info", "analyse", "replay", "recover")


def _bench(*args):
    return subprocess.run([sys.executable, "-m", "bench", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=120)


def _cases(tmp_path: Path) -> dict:
    """name -> bag path: random bytes, a garbage metadata.yaml, a good bag cut in the middle, an empty folder."""
    garbage = tmp_path / "garbage"
    garbage.mkdir()
    (garbage / "garbage_0.mcap").write_bytes(bytes(range(256)) * 20)
    (garbage / "metadata.yaml").write_text("rosbag2_bagfile_information: [unclosed\n")
    good = tmp_path / "good"
    write_bag(good, messages(per_topic=2))
    truncated = tmp_path / "truncated"
    truncated.mkdir()
    data = (good / "good_0.mcap").read_bytes()
    (truncated / "truncated_0.mcap").write_bytes(data[: len(data) // 2])
    (truncated / "metadata.yaml").write_text((good / "metadata.yaml").read_text().replace("good_0", "truncated_0"))
    empty = tmp_path / "empty"
    empty.mkdir()
    lone = tmp_path / "lone.mcap"
    lone.write_bytes(b"\x89MCAP0\r\n" + bytes(100))
    return {"garbage": garbage, "truncated": truncated, "empty": empty, "lone": lone}


@pytest.mark.parametrize("verb", VERBS)
def test_bad_bags_give_one_line_of_error_and_no_traceback(tmp_path, verb):
    for name, path in _cases(tmp_path).items():
        proc = _bench(verb, str(path))
        assert "Traceback" not in proc.stderr + proc.stdout, (verb, name, proc.stderr[-2000:])
        if verb == "recover" and name == "truncated" and proc.returncode == 0:
            continue   # recover is what a truncated bag is for (here a half chunk may leave nothing readable)
        assert proc.returncode == 2, (verb, name, proc.returncode, proc.stderr[-2000:])
        last = proc.stderr.strip().splitlines()[-1]
        assert last.startswith(f"bench {verb}: error:") and path.name in proc.stderr, (verb, name, proc.stderr)


def test_replay_refuses_a_bag_whose_interface_hash_differs_from_the_installed_one(tmp_path):
    from bag_samples import LOCK_STEP

    from bench_bag.writer import BagWriter
    from bench_wire import messages as msg_defs

    items = [m for m in messages(per_topic=1) if m[1].endswith("ShaftState")]
    topic, name, _msg, data, t = items[0]
    installed = msg_defs.generated_type_hash(name)
    other = "RIHS01_" + ("0" * 64 if not installed.endswith("0" * 64) else "1" * 64)
    w = BagWriter(tmp_path / "old", run_metadata={"scenario": "unit-test"})
    w.add_topic(topic, name, [LOCK_STEP], other)
    w.write(topic, data, t, t)
    w.close()
    proc = _bench("replay", str(tmp_path / "old"), "--delay", "0")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr[-2000:]
    assert f"topic {topic}" in proc.stderr and other in proc.stderr and installed in proc.stderr, proc.stderr
