"""Every interface type travels between two separate processes over real DDS; the wire CDR bytes
equal rosbags' serializer (up to RTPS's 4-byte payload padding) and the type hashes the middleware announces equal rosbags' RIHS01 hashes."""
import subprocess
import sys
import time
from pathlib import Path

import pytest
import rclpy
from rclpy.action import ActionClient
from rclpy.node import Node
from sample_messages import fill, to_rosbags

from bench_bag.typestore import typestore

from bench_wire import messages as msg_defs

pytestmark = pytest.mark.ros
SEED = 11
HERE = Path(__file__).resolve().parents[1] / "helpers"  # the helper scripts


@pytest.fixture(scope="module")
def peer():
    proc = subprocess.Popen([sys.executable, str(HERE / "interface_peer.py"), str(SEED)],
                            stdin=subprocess.PIPE, cwd=HERE)
    rclpy.init()
    node = Node("transport_test")
    yield node
    node.destroy_node()
    rclpy.shutdown()
    proc.stdin.close()
    proc.wait(timeout=20)


def _spin_until(node, predicate, timeout_s=20.0):
    deadline = time.monotonic() + timeout_s
    while not predicate() and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    return predicate()


def test_every_message_type_crosses_processes_with_rosbags_bytes_and_hash(peer):
    store = typestore()
    received = {}
    subs = []
    for name in msg_defs.message_names():
        cls = msg_defs.rclpy_class(name)
        subs.append(peer.create_subscription(
            cls, "/peer/" + name.split("/")[-1], lambda raw, n=name: received.setdefault(n, raw), 10, raw=True))
    assert _spin_until(peer, lambda: len(received) == len(subs)), sorted(set(msg_defs.message_names()) - set(received))
    for name in msg_defs.message_names():
        sample = fill(msg_defs.rclpy_class(name), SEED, 3)
        theirs = bytes(store.serialize_cdr(to_rosbags(sample, store), name))
        wire = received[name]
        # RTPS carries serialized payloads in multiples of 4 bytes: the wire form is rosbags' encoding
        # followed by at most 3 zero bytes of padding.
        assert wire[: len(theirs)] == theirs, name
        assert wire[len(theirs):] == bytes(len(wire) - len(theirs)) and len(wire) - len(theirs) < 4, name
        assert len(wire) % 4 == 0, name
        assert bytes(store.serialize_cdr(store.deserialize_cdr(wire, name), name)) == theirs, name
        infos = peer.get_publishers_info_by_topic("/peer/" + name.split("/")[-1])
        assert infos, name
        announced = infos[0].topic_type_hash
        assert str(announced) == store.hash_rihs01(name) == msg_defs.generated_type_hash(name), name


def test_services_and_action_cross_processes(peer):
    hold = msg_defs.rclpy_class("bench_msgs/srv/Hold")
    stop = msg_defs.rclpy_class("bench_msgs/srv/Stop")
    ramp = msg_defs.rclpy_class("bench_msgs/action/LoadRamp")
    c_hold = peer.create_client(hold, "/peer/hold")
    c_stop = peer.create_client(stop, "/peer/stop")
    assert c_hold.wait_for_service(timeout_sec=20) and c_stop.wait_for_service(timeout_sec=20)
    f1 = c_hold.call_async(hold.Request())
    f2 = c_stop.call_async(stop.Request(reason="test"))
    assert _spin_until(peer, lambda: f1.done() and f2.done())
    assert f1.result().success and f1.result().load_pct == 42.5
    assert f2.result().message == "stopping: test"

    client = ActionClient(peer, ramp, "/peer/load_ramp")
    assert client.wait_for_server(timeout_sec=20)
    feedback = []
    goal = ramp.Goal(target_load_pct=75.0, duration_s=0.2)
    fut = client.send_goal_async(goal, feedback_callback=lambda fb: feedback.append(fb.feedback))
    assert _spin_until(peer, fut.done)
    handle = fut.result()
    assert handle.accepted
    res_fut = handle.get_result_async()
    assert _spin_until(peer, res_fut.done)
    result = res_fut.result().result
    assert result.success and result.final_load_pct == 75.0
    assert [f.current_load_pct for f in feedback] == [10.0, 11.0, 12.0]
