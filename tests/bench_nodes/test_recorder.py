"""The recorder node in its own process records bench_msgs topics published by this process: the
bag holds exactly the bytes that crossed DDS, with the publishers' QoS and type hashes."""
import signal

import pytest
import recorder_process as rp
import yaml
from bag_samples import messages
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from bench_bag.reader import BagReader
from bench_wire import messages as msg_defs

pytestmark = pytest.mark.ros


def test_recorded_bytes_equal_the_published_ones(node, tmp_path):
    items = messages(per_topic=3, seed=21)
    topic_type = {topic: name for topic, name, *_ in items}
    lock_step = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pubs = {t: node.create_publisher(msg_defs.rclpy_class(n), t, latched if n.endswith("BenchStatus") else lock_step)
            for t, n in topic_type.items()}
    status_topic = next(t for t, n in topic_type.items() if n.endswith("BenchStatus"))
    status = [i for i in items if i[0] == status_topic]
    # the bench's publishers send canonical CDR bytes (bench_nodes.lockstep.publish_blocking); a typed publish
    # would leave stale bytes in the alignment padding (bench_wire.cdr.canonical), not what this test is about
    pubs[status_topic].publish(status[-1][3])  # latched before the recorder exists: it must still get it
    expected = {t: [i[3] for i in items if i[0] == t and t != status_topic] for t in topic_type}
    expected[status_topic] = [status[-1][3]]

    bag = tmp_path / "rec"
    proc = rp.start(bag, "--topics", *sorted(topic_type), "--meta", "scenario=recorder-test")
    try:
        assert rp.wait_subscribed(pubs.values()), "the recorder did not subscribe"
        for topic, _name, _msg, data, _t in items:
            if topic != status_topic:
                pubs[topic].publish(data)
        total = sum(len(v) for v in expected.values())
        assert rp.wait_until(lambda: rp.live_message_count(bag) >= total, 60.0), rp.live_message_count(bag)
    finally:
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err
    assert out.count("\n") == 1 and out.startswith("recorder:"), out

    with BagReader(bag) as reader:
        got = {}
        for topic, data, log_ns, pub_ns in reader.messages():
            got.setdefault(topic, []).append(bytes(data))
            assert pub_ns == log_ns
        assert got == expected
        for topic, info in reader.topics.items():
            assert info.type == topic_type[topic]
            assert info.type_hash == msg_defs.generated_type_hash(info.type)
            (qos,) = info.offered_qos_profiles
            assert qos["reliability"] == "reliable"
            assert qos["durability"] == ("transient_local" if topic == status_topic else "volatile")
        (run,) = reader.metadata("bench_run")
        assert run["scenario"] == "recorder-test" and run["git_revision"]  # filled in from the checkout
        assert run["log_time_clock"] == "wall"  # system time at arrival: marked as run-dependent
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["message_count"] == sum(len(v) for v in expected.values())
    assert {e["topic_metadata"]["name"]: e["message_count"] for e in info["topics_with_message_count"]} == \
        {t: len(v) for t, v in expected.items()}


def test_recorder_records_every_discovered_topic_with_sim_time(node, tmp_path):
    """Without a topic list it subscribes to topics appearing later; under use_sim_time the log time
    of a stamped type is its own stamp, of any other type the /clock time at arrival."""
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import String

    bag = tmp_path / "all"
    proc = rp.start(bag, "--use-sim-time", "--exclude", "^/rosout$", "--exclude", "^/parameter_events$")
    try:
        clock = node.create_publisher(Clock, "/clock", 10)
        shaft_cls = msg_defs.rclpy_class("bench_msgs/msg/ShaftState")
        assert rp.wait_subscribed([clock])
        late = node.create_publisher(shaft_cls, "/late/shaft", QoSProfile(depth=1000))
        text = node.create_publisher(String, "/late/text", QoSProfile(depth=1000))   # no stamp of its own
        assert rp.wait_subscribed([late, text])
        for k in range(1, 6):
            c = Clock()
            c.clock.sec = 100 + k
            clock.publish(c)
            assert rp.wait_until(lambda: rp.live_message_count(bag) >= 3 * k - 2, 30.0)
            m = shaft_cls()
            m.header.block_index = k
            m.header.stamp.sec, m.header.stamp.nanosec = 50 + k, 7
            late.publish(m)
            text.publish(String(data=f"block {k}"))
            assert rp.wait_until(lambda: rp.live_message_count(bag) >= 3 * k, 30.0)
    finally:
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err
    with BagReader(bag) as reader:
        assert set(reader.topics) == {"/clock", "/late/shaft", "/late/text"}
        times = {}
        for topic, _data, t, pub in reader.messages():
            times.setdefault(topic, []).append(t)
            assert pub == t
        (run,) = reader.metadata("bench_run")
    assert times["/clock"] == [(100 + k) * 10**9 for k in range(1, 6)]
    assert times["/late/shaft"] == [(50 + k) * 10**9 + 7 for k in range(1, 6)]
    assert times["/late/text"] == [(100 + k) * 10**9 for k in range(1, 6)]
    assert run["log_time_clock"] == "sim"


def test_a_live_view_that_cannot_start_leaves_the_recording_alone(node, tmp_path):
    """``--live`` on a port another process holds: one line naming the address on stderr, and the bag is
    recorded as without it."""
    import socket

    from std_msgs.msg import String

    holder = socket.socket()
    holder.bind(("127.0.0.1", 0))
    holder.listen()
    port = holder.getsockname()[1]
    bag = tmp_path / "rec"
    proc = rp.start(bag, "--topics", "/note", "--live", str(port))
    try:
        pub = node.create_publisher(String, "/note", QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        assert rp.wait_subscribed([pub])
        for k in range(3):
            pub.publish(String(data=f"note {k}"))
        assert rp.wait_until(lambda: rp.live_message_count(bag) >= 3, 60.0), rp.live_message_count(bag)
    finally:
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
        holder.close()
    assert proc.returncode == 0, err
    assert f"recorder: no live view on 127.0.0.1:{port}" in err and "going on without it" in err
    with BagReader(bag) as reader:
        assert sum(1 for _ in reader.messages()) == 3
