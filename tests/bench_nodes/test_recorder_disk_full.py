"""Disk full while recording: the recorder stops with one line naming the bag and ENOSPC (no traceback), and
``bench recover`` restores the bag up to the failure, as a gap-free prefix of what was published."""
import os
import signal
import subprocess
import sys

import pytest
import recorder_process as rp
from rclpy.qos import QoSProfile, ReliabilityPolicy

from bench_bag.reader import BagReader
from bench_bag.recover import read_records

pytestmark = pytest.mark.ros

TOPIC = "/disk_full/text"


@pytest.fixture
def small_fs(tmp_path):
    """A 300 kB tmpfs (the tests run as root); skipped with the reason when it cannot be mounted."""
    mnt = tmp_path / "small"
    mnt.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=300k", "tmpfs", str(mnt)], capture_output=True,
                          text=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here: {done.stderr.strip() or done.returncode}")
    try:
        yield mnt
    finally:
        subprocess.run(["umount", "-l", str(mnt)], check=False)


def _bench(*args):
    return subprocess.run([sys.executable, "-m", "bench", *args], cwd=rp.REPO, capture_output=True, text=True,
                          timeout=120)


def test_disk_full_stops_the_recording_with_one_line_and_the_bag_recovers_up_to_it(node, small_fs):
    from std_msgs.msg import String

    bag = small_fs / "full"
    pub = node.create_publisher(String, TOPIC, QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    # uncompressed and flushed every 50 ms: the file grows with every few messages
    proc = rp.start(bag, "--topics", TOPIC, "--compression", "none", "--flush-period", "0.05")
    published = 0
    try:
        assert rp.wait_subscribed([pub])
        pad = "x" * 8000
        while proc.poll() is None and published < 200:   # 200 x 8 kB = 1.6 MB: far more than 300 kB
            pub.publish(String(data=f"{published:05d} {pad}"))
            published += 1
            rp.wait_until(lambda: proc.poll() is not None, 0.05)
        assert rp.wait_until(lambda: proc.poll() is not None, 60.0), "the recorder did not stop at a full disk"
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    assert proc.returncode == 1, (out, err)
    assert "Traceback" not in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert str(bag) in lines[0] and "ENOSPC" in lines[0] and "bench recover" in lines[0], lines[0]
    assert out == ""   # no summary line: the bag was not closed
    assert not (bag / "metadata.yaml").exists()

    damaged = bag / "full_0.mcap"
    on_disk = sum(type(r).__name__ == "Message" for r, _ in read_records(damaged, {}))
    assert 0 < on_disk < published

    # recovering on the still-full disk fails cleanly, leaving the file as it is
    before = damaged.read_bytes()
    still_full = _bench("recover", str(bag))
    assert still_full.returncode == 2 and "Traceback" not in still_full.stderr, still_full.stderr
    assert "ENOSPC" in still_full.stderr and len(still_full.stderr.strip().splitlines()) == 1, still_full.stderr
    assert damaged.read_bytes() == before

    # space freed (the tmpfs grown): recover restores everything that reached the disk, in order, gap-free
    subprocess.run(["mount", "-o", "remount,size=8m", str(small_fs)], check=True)
    done = _bench("recover", str(bag))
    assert done.returncode == 0 and "Traceback" not in done.stderr, done.stderr
    with BagReader(bag) as reader:
        texts = [bytes(data) for _t, data, _l, _p in reader.messages()]
    indices = [int(t[8:13]) for t in texts]   # CDR: 4-byte encapsulation, 4-byte length, then the text
    assert indices == list(range(on_disk)), indices[:5]
    assert os.path.getsize(damaged) > 0
