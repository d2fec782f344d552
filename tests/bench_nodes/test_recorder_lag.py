"""The recorder's lag: how far the bag is behind the newest block the recorder knows of, and how many messages
it holds unwritten, published on /recorder/lag (never recorded)."""
import re
import signal

import pytest
import recorder_process as rp
from rclpy.qos import QoSProfile, ReliabilityPolicy

from bench_bag.reader import BagReader
from bench_nodes.recorder_lag import LagTracker
from bench_wire import messages as msg_defs
from bench_wire.cdr import encode_message

SHAFT, CYL = "/shaft/state", "/cylinder_1/state"


def test_the_lag_is_the_newest_block_minus_the_slowest_topic():
    lag = LagTracker([SHAFT, CYL])
    r = lag.report(unwritten=0, messages=0)
    assert (r.newest_block, r.recorded_block, r.lag_blocks, r.lag_sim_s) == (-1, -1, 0, 0.0)
    for k in range(6):
        lag.recorded(SHAFT, k, k * 10_000_000)
    lag.recorded(CYL, 0, 0)
    lag.recorded(CYL, 1, 10_000_000)
    r = lag.report(unwritten=8, messages=8)
    assert (r.newest_block, r.recorded_block, r.behind_topic, r.lag_blocks) == (5, 1, CYL, 4)
    assert r.lag_sim_s == pytest.approx(0.04)
    lag.seen(9, 90_000_000)   # a newer block known from the probe, recorded on no topic yet
    r = lag.report(unwritten=0, messages=8, max_unwritten=12)
    assert (r.newest_block, r.lag_blocks, r.max_lag_blocks, r.unwritten, r.max_unwritten) == (9, 8, 8, 0, 12)
    for k in range(2, 10):
        lag.recorded(CYL, k, k * 10_000_000)
    for k in range(6, 10):
        lag.recorded(SHAFT, k, k * 10_000_000)
    r = lag.report(unwritten=0, messages=20)
    assert (r.lag_blocks, r.lag_sim_s, r.max_lag_blocks) == (0, 0.0, 8)   # the maxima stay
    assert r.max_lag_sim_s == pytest.approx(0.08)


def _values(array) -> dict:
    (status,) = array.status
    return {kv.key: kv.value for kv in status.values}


@pytest.mark.ros
def test_the_recorder_publishes_its_lag_and_keeps_it_out_of_the_bag(node, tmp_path):
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.executors import SingleThreadedExecutor

    shaft_cls = msg_defs.rclpy_class("bench_msgs/msg/ShaftState")
    cyl_cls = msg_defs.rclpy_class("bench_msgs/msg/CylinderState")
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    shaft, cyl = node.create_publisher(shaft_cls, SHAFT, qos), node.create_publisher(cyl_cls, CYL, qos)
    reports = []
    node.create_subscription(DiagnosticArray, "/recorder/lag", reports.append, 10)
    executor = SingleThreadedExecutor()
    executor.add_node(node)

    def block(cls, k):
        m = cls()
        m.header.block_index = k
        m.header.stamp.sec, m.header.stamp.nanosec = 3, 10_000_000 * k
        return encode_message(m)

    def spin_until(predicate, timeout_s=60.0):
        return rp.wait_until(lambda: (executor.spin_once(timeout_sec=0.05), predicate())[1], timeout_s, 0.0)

    bag = tmp_path / "lag"
    # no flush for 1000 s: every message stays unwritten until the bag is closed
    proc = rp.start(bag, "--use-sim-time", "--topics", SHAFT, CYL, "--block-topics", SHAFT, CYL,
                    "--flush-period", "1000", "--lag-period", "0.2")
    try:
        # two subscriptions on /shaft/state: the recording and the lag probe
        assert spin_until(lambda: shaft.get_subscription_count() == 2 and cyl.get_subscription_count() == 1)
        for k in range(10):
            shaft.publish(block(shaft_cls, k))
        for k in range(4):
            cyl.publish(block(cyl_cls, k))
        # the cylinder topic is 6 blocks behind the shaft (blocks 4..9 not published yet)
        assert spin_until(lambda: bool(reports) and _values(reports[-1])["messages"] == "14"), \
            [_values(r) for r in reports[-1:]]
        v = _values(reports[-1])
        assert (v["newest_block"], v["recorded_block"], v["behind_topic"], v["lag_blocks"]) == ("9", "3", CYL, "6")
        assert float(v["lag_sim_s"]) == pytest.approx(0.06)
        assert v["unwritten_messages"] == "14"
        for k in range(4, 10):
            cyl.publish(block(cyl_cls, k))
        assert spin_until(lambda: _values(reports[-1])["messages"] == "20")
        v = _values(reports[-1])
        assert (v["lag_blocks"], v["lag_sim_s"]) == ("0", "0.000000")
        # the maximum also saw the first blocks in flight: at least the settled 6, at most 10 (the probe had
        # block 9 while nothing was recorded yet); a loaded machine reports such a moment now and then
        max_lag = int(v["max_lag_blocks"])
        assert 6 <= max_lag <= 10, v
        assert v["unwritten_messages"] == "20" and v["max_unwritten_messages"] == "20"
    finally:
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err
    summary = re.search(r"lag max (\d+) blocks, ([\d.]+) s sim, 20 messages unwritten", out)
    assert summary and int(summary[1]) == max_lag, out
    assert 0.06 <= float(summary[2]) <= 0.09, out   # sim time: from a recorded block (0 .. 3) to block 9
    with BagReader(bag) as reader:
        assert set(reader.topics) == {SHAFT, CYL}   # the lag topic is not recorded
        assert sum(1 for _ in reader.messages()) == 20


@pytest.mark.ros
def test_a_recorder_of_every_topic_does_not_record_its_own_lag(node, tmp_path):
    from std_msgs.msg import String

    bag = tmp_path / "all"
    pub = node.create_publisher(String, "/lag_test/text", QoSProfile(depth=10))
    proc = rp.start(bag, "--exclude", "^/rosout$", "--exclude", "^/parameter_events$", "--lag-period", "0.1")
    try:
        assert rp.wait_subscribed([pub])
        # the lag topic has existed since the recorder started, and discovery runs every 0.5 s
        assert rp.wait_until(lambda: node.count_publishers("/recorder/lag") == 1, 30.0)
        pub.publish(String(data="one"))
        assert rp.wait_until(lambda: rp.live_message_count(bag) >= 1, 30.0)
    finally:
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err
    with BagReader(bag) as reader:
        assert set(reader.topics) == {"/lag_test/text"}
