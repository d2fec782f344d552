"""A bench that refuses what does not belong to it (issue 13, point 2): a stray /shaft/state from a foreign node
leaves the graph running, /diagnostics names the foreign publisher, the bag holds no foreign message.
(Two benches at once and the loaded machine: test_bag_determinism.py.)"""
import subprocess
import sys

import pytest
from bench_up import ROOT, SCENARIO

pytestmark = pytest.mark.ros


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
