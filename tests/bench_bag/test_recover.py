"""A bag whose writer died: ``recover`` keeps every message of every flushed chunk and rewrites
``metadata.yaml``; with a real recorder process killed by SIGKILL nothing it had flushed is lost."""
import os
import shutil
import signal
import subprocess
import sys

import pytest
import rclpy
import recorder_process as rp
import yaml
from bag_samples import RUN_METADATA, messages, topic_of
from rclpy.node import Node
from rclpy.qos import QoSProfile

from bench_bag.reader import BagReader
from bench_bag.recover import recover
from bench_bag.writer import BagWriter
from bench_bag.typestore import typestore
from bench_wire import messages as msg_defs


def _crash_copy(src_writer: BagWriter, dst, keep_bytes=None):
    """What a killed writer leaves on disk: the file as it is now (optionally cut short), no metadata.yaml."""
    dst.mkdir(parents=True)
    data = src_writer.path.read_bytes()
    (dst / f"{dst.name}_0.mcap").write_bytes(data if keep_bytes is None else data[:keep_bytes])


def _content(bag):
    with BagReader(bag) as r:
        return [(t, bytes(d), lt) for t, d, lt, _ in r.messages()]


@pytest.mark.parametrize("cut", [None, -1, -100, "mid-chunk"])
def test_recover_keeps_every_flushed_message(tmp_path, cut):
    items = messages(per_topic=6, seed=3)
    w = BagWriter(tmp_path / "live", run_metadata=RUN_METADATA, flush_period_s=None)
    for name in msg_defs.message_names():
        w.add_topic(topic_of(name), name, [], msg_defs.generated_type_hash(name))
    flushed = len(items) * 2 // 3
    for j, (topic, _n, _m, data, t) in enumerate(items):
        w.write(topic, data, t)
        if j + 1 == flushed // 2 or j + 1 == flushed:
            w.flush()
    size_at_flush = w.path.stat().st_size
    if cut == "mid-chunk":  # the writer died while writing its next chunk
        w.flush()
        keep = size_at_flush + (w.path.stat().st_size - size_at_flush) // 2
    else:
        keep = None if cut is None else w.path.stat().st_size + cut
    bag = tmp_path / "crashed"
    _crash_copy(w, bag, keep)
    w.close()

    report = recover(bag)
    assert not report["complete"] and report["damaged_copy"]
    got = _content(bag)
    assert got == [(topic, data, t) for topic, _n, _m, data, t in items[:flushed]]
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["message_count"] == flushed and info["custom_data"] == RUN_METADATA
    assert {e["topic_metadata"]["name"] for e in info["topics_with_message_count"]} == \
        {topic_of(n) for n in msg_defs.message_names()}
    # idempotent: recovering again changes nothing
    before = (bag / f"{bag.name}_0.mcap").read_bytes()
    again = recover(bag)
    assert again["complete"] and not again["damaged_copy"]
    assert (bag / f"{bag.name}_0.mcap").read_bytes() == before


def test_recover_of_a_complete_bag_keeps_it_byte_identical(tmp_path):
    from bag_samples import write_bag

    write_bag(tmp_path / "ok", messages(per_topic=2))
    before = (tmp_path / "ok" / "ok_0.mcap").read_bytes()
    meta = (tmp_path / "ok" / "metadata.yaml").read_text()
    (tmp_path / "ok" / "metadata.yaml").unlink()
    assert recover(tmp_path / "ok")["complete"]
    assert (tmp_path / "ok" / "ok_0.mcap").read_bytes() == before
    assert (tmp_path / "ok" / "metadata.yaml").read_text() == meta


def test_recover_cli(tmp_path):
    w = BagWriter(tmp_path / "x" / "cli")
    w.add_topic("/a", "bench_msgs/msg/BlockHeader", [], "")
    w.write("/a", bytes(24), 5)
    w.flush()
    shutil.copytree(tmp_path / "x" / "cli", tmp_path / "cli")
    w.close()
    out = subprocess.run([sys.executable, "-m", "bench", "recover", str(tmp_path / "cli")], cwd=rp.REPO,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "1 messages on 1 topics" in out.stdout and "damaged" in out.stdout
    info = subprocess.run([sys.executable, "-m", "bench", "bag-info", str(tmp_path / "cli")], cwd=rp.REPO,
                          capture_output=True, text=True, timeout=120)
    assert info.returncode == 0 and "Messages:          1" in info.stdout, info.stdout + info.stderr
    bad = subprocess.run([sys.executable, "-m", "bench", "recover", str(tmp_path / "nope")], cwd=rp.REPO,
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "not found" in bad.stderr


@pytest.mark.ros
def test_kill_9_of_the_recorder_then_recover_keeps_every_flushed_message(tmp_path):
    """The recorder flushes on its own (no more input needed): once every published message is readable from
    the live file (an event, waited for with a deadline that only bounds the test), SIGKILL while more are
    being published; recover gives a gap-free prefix holding at least every message that was on disk."""
    rclpy.init()
    node = Node("recover_test_publisher")
    cls = msg_defs.rclpy_class("bench_msgs/msg/ShaftState")
    pub = node.create_publisher(cls, "/kill_test/shaft", QoSProfile(depth=1000))
    bag = tmp_path / "killed"
    proc = rp.start(bag, "--topics", "/kill_test/shaft")

    def publish(k):
        m = cls()
        m.header.block_index = k
        m.time_s = [float(k)] * 8
        pub.publish(m)

    try:
        assert rp.wait_subscribed([pub])
        first = 300
        for k in range(first):
            publish(k)
        assert rp.wait_until(lambda: rp.live_message_count(bag) >= first, 120.0), rp.live_message_count(bag)
        for k in range(first, first + 200):
            publish(k)
        os.kill(proc.pid, signal.SIGKILL)
        proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
        node.destroy_node()
        rclpy.shutdown()
    assert not (bag / "metadata.yaml").exists()
    report = recover(bag)
    assert not report["complete"]
    store = typestore()
    with BagReader(bag) as reader:
        got = [store.deserialize_cdr(bytes(d), "bench_msgs/msg/ShaftState").header.block_index
               for _t, d, _l, _p in reader.messages()]
    assert got == list(range(len(got))), "recovered messages must be a gap-free prefix"
    assert first <= len(got) <= first + 200
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["message_count"] == len(got)


def _bench(*args):
    return subprocess.run([sys.executable, "-m", "bench", *args], cwd=rp.REPO, capture_output=True, text=True,
                          timeout=120)


@pytest.mark.parametrize("content", [b"", b"this is not a bag\n" * 50, b"\x89MCAP0\r\n" + b"\x00" * 3,
                                     b"PK\x03\x04" + bytes(range(256)) * 4])
@pytest.mark.parametrize("keep", [True, False])
def test_recover_refuses_a_file_it_cannot_recover_anything_from(tmp_path, content, keep):
    """Zero bytes, a non-MCAP file, an MCAP magic with nothing after it: exit 2 naming the file, original
    byte-identical, nothing written beside it (with and without --no-keep-damaged)."""
    bag = tmp_path / "junk"
    bag.mkdir()
    f = bag / "junk_0.mcap"
    f.write_bytes(content)
    out = _bench("recover", str(bag), *([] if keep else ["--no-keep-damaged"]))
    assert out.returncode == 2, out.stdout + out.stderr
    assert str(f) in out.stderr and "nothing to recover" in out.stderr
    assert f.read_bytes() == content
    assert sorted(p.name for p in bag.iterdir()) == ["junk_0.mcap"]


def _crashed_bag(tmp_path, name="crashed"):
    items = messages(per_topic=4, seed=5)
    w = BagWriter(tmp_path / "live", run_metadata=RUN_METADATA, flush_period_s=None)
    for n in msg_defs.message_names():
        w.add_topic(topic_of(n), n, [], msg_defs.generated_type_hash(n))
    for topic, _n, _m, data, t in items:
        w.write(topic, data, t)
    w.flush()
    bag = tmp_path / name
    _crash_copy(w, bag, w.path.stat().st_size - 7)      # a few bytes of the next record written
    w.close()
    return bag, items


def test_no_keep_damaged_removes_the_original_only_once_the_recovered_bag_reads_back(tmp_path):
    bag, items = _crashed_bag(tmp_path)
    original = (bag / "crashed_0.mcap").read_bytes()
    out = _bench("recover", str(bag), "--no-keep-damaged")
    assert out.returncode == 0, out.stderr
    assert sorted(p.name for p in bag.iterdir()) == ["crashed_0.mcap", "metadata.yaml"]
    assert _content(bag) == [(topic, data, t) for topic, _n, _m, data, t in items]
    assert (bag / "crashed_0.mcap").read_bytes() != original


def test_a_recovered_bag_that_does_not_read_back_keeps_the_original(tmp_path, monkeypatch):
    import bench_bag.recover as rec

    bag, _items = _crashed_bag(tmp_path)
    original = (bag / "crashed_0.mcap").read_bytes()
    monkeypatch.setattr(rec, "_read_back_whole", lambda path, n: False)   # as if the new file were short
    report = rec.recover(bag, keep_damaged=False)
    assert not report["verified"] and report["damaged_copy"]
    assert (bag / "crashed_0.mcap.damaged").read_bytes() == original


def test_a_failing_rewrite_leaves_the_original_in_place(tmp_path, monkeypatch):
    import bench_bag.recover as rec

    bag, _items = _crashed_bag(tmp_path)
    original = (bag / "crashed_0.mcap").read_bytes()

    def broken(*a, **k):
        raise OSError("disk full")
    monkeypatch.setattr(rec, "rewrite", broken)
    for keep in (True, False):
        with pytest.raises(OSError, match="disk full"):
            rec.recover(bag, keep_damaged=keep)
        assert (bag / "crashed_0.mcap").read_bytes() == original
