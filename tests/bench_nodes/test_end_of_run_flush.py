"""The end of a run: a node whose process ends once its outputs are flushed (bench_nodes.process_end) first waits
until a slow reader has its whole backlog (lockstep.flush_publishers), however long that takes."""
import os
import subprocess
import sys

import pytest

from bench_wire.qos import bench_environment

pytestmark = pytest.mark.ros

N_SAMPLES = 300   # more than the reader's history limit (200, config/dds_profile.xml): the rest waits in the writer;
# fewer than the writer's and the reader's together (400), so publishing ends before the reader takes anything
READER_PAUSE_S = 7.0   # longer than the old cap (5 s) on the flush at a normal end

READER = f"""
import sys, time
import rclpy
from std_msgs.msg import Float64MultiArray
from bench_wire.qos import LOCKSTEP_QOS
rclpy.init()
node = rclpy.create_node('flush_probe_reader')
got = []
node.create_subscription(Float64MultiArray, '/flush_probe', lambda m: got.append(m.data[0]), LOCKSTEP_QOS)
while node.count_publishers('/flush_probe') < 1:
    time.sleep(0.05)
time.sleep({READER_PAUSE_S})   # a slow observer: it takes nothing for a while
last = time.monotonic()
while time.monotonic() - last < 10.0 and len(got) < {N_SAMPLES}:
    before = len(got)
    rclpy.spin_once(node, timeout_sec=0.1)
    if len(got) > before:
        last = time.monotonic()
print(len(got), int(got == list(range(len(got)))))
"""

WRITER = f"""
import os, time
import rclpy
from std_msgs.msg import Float64MultiArray
from bench_nodes.lockstep import flush_publishers, publish_blocking
from bench_wire.qos import LOCKSTEP_QOS
rclpy.init()
node = rclpy.create_node('flush_probe_writer')
pub = node.create_publisher(Float64MultiArray, '/flush_probe', LOCKSTEP_QOS)
while pub.get_subscription_count() < 1:
    time.sleep(0.05)
for i in range({N_SAMPLES}):
    publish_blocking(pub, Float64MultiArray(data=[float(i)] * 100))
print(int(flush_publishers([pub])), flush=True)
os._exit(0)   # as a node process ends: what the reader has not acknowledged dies here
"""


def test_a_node_ends_only_once_a_slow_reader_has_its_whole_backlog():
    """A reader that takes nothing for 7 s while 300 samples are published: 200 wait in its history, 100 in
    the writer's. The writer ends (os._exit) right after ``flush_publishers``; the reader still gets all 300,
    in order. With the flush capped at 5 s (before 2026-12-23) the writer ended with 100 unacknowledged."""
    env = bench_environment(dict(os.environ))   # the module's own domain (tests/conftest.py)
    reader = subprocess.Popen([sys.executable, "-c", READER], env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
    try:
        writer = subprocess.run([sys.executable, "-c", WRITER], env=env, capture_output=True, text=True,
                                timeout=300)
        out, err = reader.communicate(timeout=300)
    finally:
        reader.kill()
    assert writer.returncode == 0, writer.stderr[-2000:]
    assert reader.returncode == 0, err[-2000:]
    assert out.split() == [str(N_SAMPLES), "1"], out   # every sample, in order
    assert writer.stdout.split() == ["1"], writer.stdout   # flush_publishers said so
