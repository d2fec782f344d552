"""A bench that refuses what does not belong to it and does not meet another bench (issue 13, points 2 and 3),
and whose bag a busy machine does not change (point 1):

* a stray /shaft/state from a foreign node: the graph keeps running, /diagnostics names the foreign publisher,
  the bag holds no foreign message;
* two `bench up` at once in one ROS domain, the second under --namespace: each records the bag of its solo run
  (the first byte for byte, the second message for message under its namespaced topic names);
* the same graph while two CPU hogs load both cores: the bag of the unloaded run, byte for byte.
"""
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from bench_up import ROOT, SCENARIO

pytestmark = pytest.mark.ros
SMALL = ["--cycles", "3", "--set", "block_deg=10", "--set", "ramp_start_cycle=1", "--set", "ramp_time_s=0.1"]


def _up(out: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "bench", "up", SCENARIO, *SMALL, "--out", str(out), "-q", *extra],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _finish(proc: subprocess.Popen, out: Path) -> Path:
    _, err = proc.communicate(timeout=900)
    assert proc.returncode == 0, err[-3000:]
    assert "LoadRamp: ramp complete" in err, err[-3000:]
    return out / f"{out.name}_0.mcap"


def _messages(path: Path, strip: str = ""):
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        for _schema, channel, message in make_reader(f).iter_messages(log_time_order=False):
            topic = channel.topic[len(strip):] if strip and channel.topic.startswith(strip) else channel.topic
            yield topic, message.log_time, bytes(message.data)


@pytest.fixture(scope="module")
def solo_bag(tmp_path_factory):
    """The small load-ramp run alone on a quiet graph (the reference of the tests below)."""
    out = tmp_path_factory.mktemp("solo") / "bag"
    return _finish(_up(out), out)


def test_two_benches_in_one_domain_under_namespaces_each_record_their_solo_bag(solo_bag, tmp_path):
    a_out, b_out = tmp_path / "a" / "bag", tmp_path / "b" / "bag"
    a, b = _up(a_out), _up(b_out, "--namespace", "second")
    a_bag, b_bag = _finish(a, a_out), _finish(b, b_out)
    assert a_bag.read_bytes() == solo_bag.read_bytes()
    solo = list(_messages(solo_bag))
    second = list(_messages(b_bag, strip="/second"))
    assert {t for t, _, _ in _messages(b_bag)} == {"/second" + t for t, _, _ in solo}   # nothing of the other bench
    assert second == solo


def test_a_loaded_machine_records_the_same_bag(solo_bag, tmp_path):
    """Two CPU hogs (one per core, at the graph's own priority) for the whole run: no fault, the same bytes."""
    hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    try:
        out = tmp_path / "loaded" / "bag"
        bag = _finish(_up(out), out)
    finally:
        for h in hogs:
            h.kill()
            h.wait()
    assert bag.read_bytes() == solo_bag.read_bytes()


STRAY_CODE = r"""
import sys, time
import rclpy
from rclpy.node import Node
from bench_msgs.msg import ShaftState, BenchStatus
from bench_wire import topics
from bench_wire.qos import LOCKSTEP_QOS, LATCHED
rclpy.init()
node = Node("stray_publisher")
seen = []
node.create_subscription(BenchStatus, topics.STATUS, seen.append, LATCHED)
pub = node.create_publisher(ShaftState, topics.SHAFT, LOCKSTEP_QOS)
end = time.monotonic() + 600
while time.monotonic() < end and not (seen and seen[-1].block_index >= 72 and pub.get_subscription_count() >= 10):
    rclpy.spin_once(node, timeout_sec=0.1)
msg = ShaftState()
msg.header.block_index, msg.header.n_deg = 5, 10
pub.publish(msg)
print("published", flush=True)
pub.wait_for_all_acked(rclpy.duration.Duration(seconds=10))
time.sleep(2.0)
"""


def _level(status) -> int:
    """DiagnosticStatus.level (a ROS byte: bytes or int, depending on the decoder)."""
    return status.level[0] if isinstance(status.level, (bytes, bytearray)) else int(status.level)


def test_a_stray_shaft_state_is_dropped_named_and_never_recorded(tmp_path):
    out = tmp_path / "stray" / "bag"
    proc = subprocess.Popen([sys.executable, "-m", "bench", "up", SCENARIO, "--cycles", "4", "--set", "block_deg=10",
                             "--no-ramp", "--out", str(out), "-q"],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    stray = subprocess.run([sys.executable, "-c", STRAY_CODE], cwd=ROOT, capture_output=True, text=True, timeout=900)
    _, err = proc.communicate(timeout=900)
    assert "published" in stray.stdout, stray.stderr[-2000:]
    assert proc.returncode == 0, err[-3000:]   # the graph kept running to its end
    from mcap_ros2.reader import read_ros2_messages

    bag = str(out / f"{out.name}_0.mcap")
    shaft = [m.ros_msg.header.block_index for m in read_ros2_messages(bag, topics=["/shaft/state"])]
    assert shaft == list(range(4 * 72 + 1))    # every block once, in order: no foreign message
    reports = [s for m in read_ros2_messages(bag, topics=["/diagnostics"]) for s in m.ros_msg.status
               if "stray" in s.message]
    reporters = {s.name for s in reports}
    # every node that reads /shaft/state dropped it and named the foreign publisher, none called it a fault
    assert {"/fuel_pump", "/turbocharger", "/cylinder_1", "/daq", "/recorder"} <= reporters, reporters
    assert all("stray_publisher" in s.message and _level(s) == 1 for s in reports), [s.message for s in reports]
    assert all(dict((v.key, v.value) for v in s.values)["stray_block_index"] == "5" for s in reports)
    errors = [s.message for m in read_ros2_messages(bag, topics=["/diagnostics"]) for s in m.ros_msg.status
              if _level(s) == 2]
    assert not errors, errors
