"""``bench replay`` in its own process republishes a bag into raw subscribers here: per topic the
bytes and their order equal the bag's, with the recorded QoS, and /clock follows the log times."""
import signal
import subprocess
import sys
import time

import pytest
import rclpy
import recorder_process as rp
from bag_samples import messages, write_bag
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from bench_wire import messages as msg_defs

pytestmark = pytest.mark.ros


def _spin_until(node, predicate, timeout_s):
    deadline = time.monotonic() + timeout_s
    while not predicate() and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    return predicate()


@pytest.mark.parametrize("rate", ["0", "20"])
def test_replay_republishes_the_bag_bytes_in_order_and_the_clock(node, tmp_path, rate):
    from rosgraph_msgs.msg import Clock

    items = messages(per_topic=40 if rate == "0" else 2, seed=13)
    bag = tmp_path / "play"
    write_bag(bag, items)
    expected = {}
    for topic, name, _m, data, _t in items:
        expected.setdefault(topic, (name, []))[1].append(data)
    got = {t: [] for t in expected}
    for topic, (name, _) in expected.items():
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        if name.endswith("BenchStatus"):
            qos.durability = DurabilityPolicy.TRANSIENT_LOCAL
        node.create_subscription(msg_defs.rclpy_class(name), topic, lambda d, t=topic: got[t].append(d), qos, raw=True)
    clocks = []
    node.create_subscription(Clock, "/clock", lambda m: clocks.append(m.clock.sec * 10**9 + m.clock.nanosec),
                             QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    proc = subprocess.Popen([sys.executable, "-m", "bench", "replay", str(bag), "--rate", rate,
                             "--wait-for-subscribers", "60"], cwd=rp.REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        total = len(items)
        assert _spin_until(node, lambda: sum(map(len, got.values())) >= total and proc.poll() is not None, 120.0), \
            (sum(map(len, got.values())), total, proc.poll())
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    assert out.startswith(f"player: {len(items)} messages on {len(expected)} topics"), out
    for topic, (_name, data) in expected.items():
        assert [bytes(d) for d in got[topic]] == data, topic
    times = sorted({t for *_, t in items})
    _spin_until(node, lambda: len(clocks) >= len(times), 10.0)
    assert clocks == times  # one /clock per distinct log time, in order (depth 1000: none dropped)
    # (pacing at --rate 20 is not asserted against wall time: tests run on loaded machines)


def test_player_offers_the_recorded_qos(node, tmp_path):
    bag = tmp_path / "qos"
    write_bag(bag, messages(per_topic=1))
    proc = subprocess.Popen([sys.executable, "-m", "bench", "replay", str(bag), "--rate", "0", "--delay", "120"],
                            cwd=rp.REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        status = "/bag_test/BenchStatus"
        # the node name reaches the graph separately from the endpoint: wait for both
        assert _spin_until(node, lambda: [i for i in node.get_publishers_info_by_topic(status)
                                          if i.node_name == "player"], 60.0)
        (info,) = node.get_publishers_info_by_topic(status)
        assert info.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
        assert info.qos_profile.reliability == ReliabilityPolicy.RELIABLE
        proc.send_signal(signal.SIGINT)  # still in its start delay: stops without replaying
        out, _ = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130 and "player: 0 messages" in out


def test_replay_refuses_a_missing_bag_and_a_negative_rate(tmp_path):
    bad = subprocess.run([sys.executable, "-m", "bench", "replay", str(tmp_path / "none")], cwd=rp.REPO,
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "not found" in bad.stderr
    write_bag(tmp_path / "b", messages(per_topic=1))
    neg = subprocess.run([sys.executable, "-m", "bench", "replay", str(tmp_path / "b"), "--rate", "-1"],
                         cwd=rp.REPO, capture_output=True, text=True, timeout=120)
    assert neg.returncode == 2 and "--rate" in neg.stderr
