"""The live view on a running graph: a client speaking the Foxglove WebSocket protocol subscribes to
/shaft/state and /cylinder_1/state (raw CDR channels with their ros2msg schemas) and to a per-degree channel,
and receives messages that decode (rosbags' independent CDR implementation) to plausible block records."""
import json
import socket
from pathlib import Path

import pytest
from foxglove_client import FoxgloveClient

from bench_bag.typestore import typestore
from bench_wire import topics

pytestmark = pytest.mark.ros
ROOT = Path(__file__).resolve().parents[2]
PER_DEGREE = "/live/degrees"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _snapshot(tmp_path, block_deg=10):
    from sim_core.run import snapshot
    from sim_core.run.scenario_config import load_scenario
    from sim_core.run.scenarios import build_plant

    loaded = load_scenario(ROOT / "config/scenarios/steady.yaml", [f"block_deg={block_deg}"])
    plant = build_plant(loaded.engine, loaded.scenario)
    plant.run_blocks(720 // block_deg)
    return snapshot.save(snapshot.take(plant), tmp_path / "snapshot.pkl")


def _served(run, client, log: str) -> None:
    """The client got >= 5 messages of /shaft/state, /cylinder_1/state and the per-degree channel, each of which
    decodes (rosbags' CDR) to a plausible record timed by its simulation stamp."""
    assert run.ok, {n: (rc, run.stderr[n][-2000:]) for n, rc in run.returncodes.items() if rc}
    assert client.error is None, f"{client.error!r}\n{log[-2000:]}"
    assert client.server_info is not None
    got = {t: len(m) for t, m in client.messages.items()}
    assert all(n >= 5 for n in got.values()), (got, log[-2000:])

    store = typestore()
    for topic, type_name in ((topics.SHAFT, "bench_msgs/msg/ShaftState"),
                             (topics.cylinder_state(1), "bench_msgs/msg/CylinderState")):
        ch = client.channels[topic]
        assert (ch["encoding"], ch["schemaName"], ch["schemaEncoding"]) == ("cdr", type_name, "ros2msg")
        assert "BlockHeader header" in ch["schema"] and "MSG: bench_msgs/BlockHeader" in ch["schema"]
        stamps = []
        for log_time, payload in client.messages[topic]:
            msg = store.deserialize_cdr(payload, type_name)
            n = int(msg.header.n_deg)
            stamps.append(log_time)
            assert log_time == msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
            if topic == topics.SHAFT:
                if msg.header.block_index > 0:
                    assert n == 10 and len(msg.time_s) == n
                assert all(900 < w * 30 / 3.141592653589793 < 1500 for w in msg.speed_rad_s)
            else:
                assert msg.cylinder == 1 and (len(msg.main.p_pa) == n or msg.header.block_index == 0)
                assert all(0.5e5 < p < 200e5 for p in msg.main.p_pa)
        assert stamps == sorted(stamps)
    # the per-degree channel: one CDR sample per degree, schema from the advertisement, timed by the shaft
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    ch = client.channels[PER_DEGREE]
    assert (ch["encoding"], ch["schemaEncoding"]) == ("cdr", "ros2msg")
    flat = get_typestore(Stores.ROS2_JAZZY)
    flat.register(get_types_from_msg(ch["schema"], ch["schemaName"]))
    samples = [(t, flat.deserialize_cdr(p, ch["schemaName"])) for t, p in client.messages[PER_DEGREE]]
    for t, s in samples:
        assert t == round(s.time_s * 1e9)
        assert 0.5 < s.cyl1_main_p_bar < 200 and 0.5 < s.cyl1_pre_p_bar < 200 and 250 < s.cyl1_main_t_k < 3000
        assert 0 <= s.cyl1_crank_angle_deg < 720 and 900 < s.speed_rpm < 1500 and 0.9 < s.boost_bar < 3
    times = [t for t, _ in samples]
    assert times == sorted(times) and len(set(times)) == len(times)
    phis = [s.cyl1_crank_angle_deg for _, s in samples]
    assert all((b - a) % 720 == 1 for a, b in zip(phis, phis[1:])), phis   # consecutive degrees
    assert "messages forwarded" in log


def test_a_foxglove_client_receives_decodable_bench_messages_while_the_graph_runs(tmp_path):
    from bench_bringup import graph
    from bench_bringup.launcher import launch_graph

    snap = _snapshot(tmp_path)
    port = _free_port()
    client = FoxgloveClient(port, [topics.SHAFT, topics.cylinder_state(1), PER_DEGREE], want=5)
    client.start()
    run = launch_graph(graph.physics_nodes() + [graph.live_view_node(port)], snap, 8 * 72, log_dir=tmp_path)
    client.join(timeout=60)
    _served(run, client, (tmp_path / "live_view.log").read_text())


def test_the_recorder_serves_what_it_records_to_a_foxglove_client(tmp_path):
    """``bench up --live`` with the full profile: the recorder's own live server (``--live``), fed with the
    messages it records; the served block messages are the recorded bytes."""
    from bench_bag.reader import BagReader
    from bench_bringup import graph
    from bench_bringup.launcher import Recording, launch_graph

    snap = _snapshot(tmp_path)
    port = _free_port()
    client = FoxgloveClient(port, [topics.SHAFT, topics.cylinder_state(1), PER_DEGREE], want=5)
    client.start()
    nodes = graph.physics_nodes() + [graph.recorder_node([], "full", live_port=port)]
    run = launch_graph(nodes, snap, 8 * 72, recording=Recording(tmp_path / "bag", {}), log_dir=tmp_path)
    client.join(timeout=60)
    log = (tmp_path / "recorder.log").read_text()
    _served(run, client, log)
    assert f"recorder: Foxglove WebSocket server on ws://127.0.0.1:{port}" in log
    with BagReader(tmp_path / "bag") as bag:
        recorded = {bytes(data) for _, data, _, _ in bag.messages([topics.SHAFT])}
    assert all(payload in recorded for _, payload in client.messages[topics.SHAFT])


def test_the_foxglove_layout_plots_fields_that_exist():
    from bench_nodes.live_server import DEGREES, FLAT_FIELDS, LIVE_PREFIX
    from bench_wire import messages

    layout = json.loads((ROOT / "config/foxglove_layout.json").read_text())
    types = {topics.DAQ_CYCLE: "CycleSummary", topics.STATUS: "BenchStatus"}
    paths = [p["value"] for cfg in layout["configById"].values() for p in cfg.get("paths", [])]
    assert len(paths) >= 15
    for path in paths:
        topic, _, field = path.partition(".")
        field = field.split("[")[0]
        if topic.startswith(LIVE_PREFIX):
            assert topic == DEGREES and field in {n for spec in FLAT_FIELDS.values() for n, _, _ in spec}, path
        else:
            text = messages.definition(f"bench_msgs/msg/{types[topic]}")
            assert any(line.split()[1:2] == [field] for line in text.splitlines() if line and line[0] != "#"), path


def test_bench_replay_live_serves_the_replayed_messages_byte_for_byte(tmp_path):
    import subprocess
    import sys

    from bag_samples import messages, topic_of, write_bag

    items = messages(per_topic=40)
    write_bag(tmp_path / "bag", items)
    shaft = topic_of("bench_msgs/msg/ShaftState")
    port = _free_port()
    client = FoxgloveClient(port, [shaft], want=3)
    client.start()
    proc = subprocess.run([sys.executable, "-m", "bench", "replay", str(tmp_path / "bag"), "--rate", "0.02",
                           "--live", str(port)], cwd=ROOT, capture_output=True, text=True, timeout=300)
    client.join(timeout=30)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Foxglove WebSocket server on" in proc.stderr
    assert client.error is None, repr(client.error)
    got = [payload for _, payload in client.messages[shaft]]
    assert len(got) == 3, proc.stderr[-2000:]
    recorded = {data for topic, _, _, data, _ in items if topic == shaft}
    assert all(p in recorded for p in got)


def test_the_player_serves_every_replayed_message_to_a_client_subscribed_before_it_plays(tmp_path):
    """``bench replay --live``: the player's own server gets what the player publishes, so a client that
    subscribed before the replay gets every message, in order, byte for byte (a separate subscriber would miss
    what goes out while it discovers the topics)."""
    import time

    import rclpy

    from bag_samples import messages, topic_of, write_bag
    from bench_bag.reader import BagReader
    from bench_nodes.live_server import LiveServer
    from bench_nodes.player import Player

    items = messages(per_topic=40)
    write_bag(tmp_path / "bag", items)
    shaft = topic_of("bench_msgs/msg/ShaftState")
    rclpy.init()
    live = LiveServer(port=0, owner="player")
    try:
        with BagReader(tmp_path / "bag") as reader:
            node = Player(reader, rate=0.0, live=live)
            client = FoxgloveClient(live.port, [shaft], want=40)
            client.start()
            deadline = time.monotonic() + 60
            while not live.subscribed(shaft) and time.monotonic() < deadline:
                time.sleep(0.01)
            assert live.subscribed(shaft), client.error
            node.play()
            client.join(timeout=60)
            node.destroy_node()
    finally:
        live.close()
        rclpy.shutdown()
    assert client.error is None, repr(client.error)
    assert [payload for _, payload in client.messages[shaft]] == [d for t, _, _, d, _ in items if t == shaft]
    assert live.failed is None and live.messages_forwarded == len(items)


FLAT_TYPES = {topics.SHAFT: "ShaftState", topics.BRAKE: "BrakeState", topics.AIRPATH: "AirPathState",
              topics.PUMP: "PumpState", **{topics.cylinder_state(i): "CylinderState" for i in range(1, 7)}}


def _block(topic: str, b: int, n: int = 4):
    """(CDR bytes, message) of block ``b`` of ``topic``: every field set, n degrees."""
    from sample_messages import fill

    from bench_wire.cdr import encode_message
    from bench_wire.messages import rclpy_class

    msg = fill(rclpy_class(f"bench_msgs/msg/{FLAT_TYPES[topic]}"), seed=b * 13 + len(topic), n=n)
    msg.header.block_index, msg.header.n_deg = b, n
    if topic == topics.SHAFT:
        msg.time_s = [b + j / n for j in range(n)]
    return encode_message(msg), msg


def test_the_flattener_sends_one_message_per_degree_in_block_order_and_marks_a_lost_topic_nan():
    """Block order, late samples dropped, a lost topic as NaN, a new run (a replay started again) taken up."""
    import numpy as np

    from bench_nodes.live_server import FLAT_FIELDS, MAX_PENDING_BLOCKS, NEW_RUN_BLOCKS, RPM, Flattener, flat_schema
    from bench_wire.messages import rclpy_class

    names = [line.split()[1] for line in flat_schema()[1].splitlines()]
    out = []
    flat = Flattener(lambda data, t: out.append((t, dict(zip(names, np.frombuffer(data[4:], np.float64))))),
                     {t: rclpy_class(f"bench_msgs/msg/{c}") for t, c in FLAT_TYPES.items()})
    blocks = {b: {t: _block(t, b) for t in FLAT_TYPES} for b in range(1, MAX_PENDING_BLOCKS + 5)}
    first, *rest = reversed(list(FLAT_TYPES))
    flat.feed(first, blocks[1][first][0])
    for topic in FLAT_TYPES:                        # block 2 complete before block 1: it waits for block 1
        flat.feed(topic, blocks[2][topic][0])
    assert out == []
    for topic in rest:
        flat.feed(topic, blocks[1][topic][0])
    assert [t for t, _ in out] == [round((b + j / 4) * 1e9) for b in (1, 2) for j in range(4)]
    _, shaft = blocks[2][topics.SHAFT]
    _, cyl3 = blocks[2][topics.cylinder_state(3)]
    _, row = out[5]                                 # block 2, its second degree
    assert row["speed_rpm"] == shaft.speed_rad_s[1] * RPM and row["time_s"] == shaft.time_s[1]
    assert row["cyl3_main_p_bar"] == cyl3.main.p_pa[1] * 1e-5 and row["cyl3_pre_t_k"] == cyl3.pre.t_k[1]
    # block 3 loses cylinder 6: it waits until it is MAX_PENDING_BLOCKS behind, then goes with NaN there
    lost = topics.cylinder_state(6)
    for b in range(3, MAX_PENDING_BLOCKS + 5):
        for topic in FLAT_TYPES:
            if (b, topic) != (3, lost):
                flat.feed(topic, blocks[b][topic][0])
        if b == MAX_PENDING_BLOCKS + 3:
            assert len(out) == 8                    # still waiting for block 3
    assert flat.incomplete == 1 and len(out) == 8 + 4 * (MAX_PENDING_BLOCKS + 2)
    rows = [r for _, r in out[8:12]]
    cyl6 = [n for n, _, _ in FLAT_FIELDS[lost]]
    assert all(np.isnan(r[n]) for r in rows for n in cyl6)
    assert not any(np.isnan(r[n]) for r in rows for n in names if n not in cyl6)
    times = [t for t, _ in out]
    assert times == sorted(times) and len(set(times)) == len(times)
    flat.feed(lost, blocks[3][lost][0])            # arriving after later blocks went: dropped
    assert len(out) == 8 + 4 * (MAX_PENDING_BLOCKS + 2) and 3 not in flat.blocks
    for b in range(MAX_PENDING_BLOCKS + 5, NEW_RUN_BLOCKS + 3):
        for topic in FLAT_TYPES:
            flat.feed(topic, _block(topic, b)[0])
    sent = len(out)
    for topic in FLAT_TYPES:                        # block 1 again, far behind: a new run, sent at once
        flat.feed(topic, blocks[1][topic][0])
    assert [t for t, _ in out[sent:]] == [round((1 + j / 4) * 1e9) for j in range(4)]


def test_the_benchmarks_frame_counter_counts_every_message_a_foxglove_server_sends():
    """benchmarks/bench_live_view.py's client (``FrameCounter``) against a foxglove-sdk server in this process:
    every message logged after its subscription is counted once, small and large frames (the 16- and 64-bit
    WebSocket lengths), and it ends when the server stops."""
    import time

    import foxglove
    from foxglove_client import FrameCounter

    context = foxglove.Context()
    server = foxglove.start_server(name="counter-test", host="127.0.0.1", port=0, context=context)
    channel = foxglove.Channel("/probe", message_encoding="cdr", context=context,
                               schema=foxglove.Schema(name="probe", encoding="ros2msg", data=b"uint8[] data\n"))
    counter = FrameCounter(server.port, run_timeout_s=60)
    counter.start()
    deadline = time.monotonic() + 30
    while not channel.has_sinks() and time.monotonic() < deadline:
        time.sleep(0.01)
    assert channel.has_sinks(), counter.error
    sizes = [10, 200, 70_000] * 50
    for i, n in enumerate(sizes):
        channel.log(bytes(n), log_time=i)
    deadline = time.monotonic() + 30
    while counter.received < len(sizes) and time.monotonic() < deadline:
        time.sleep(0.01)
    server.stop()
    counter.join(timeout=30)
    assert counter.error is None
    assert not counter.is_alive()
    assert counter.received == len(sizes)
    assert counter.bytes_received == sum(n + 13 for n in sizes)   # opcode, subscription id, log time, payload


def test_an_unstamped_message_is_logged_at_the_last_simulation_stamp_forwarded(tmp_path):
    """The live view runs with use_sim_time off (rclpy's /clock subscription would wake it per sample): a
    message without a stamp goes out at the last simulation stamp it forwarded (here a /clock sample), and at
    the wall clock before any. Read back from an MCAP sink of the node's Foxglove context (its LiveServer)."""
    import time

    import foxglove
    import rclpy
    from mcap.reader import make_reader
    from rclpy.parameter import Parameter
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import String

    from bench_nodes.live_view import LiveView

    rclpy.init()
    try:
        node = LiveView(parameter_overrides=[Parameter("port", value=0)])
        assert node.get_parameter("use_sim_time").value is False
        live = node.live
        sink = foxglove.open_mcap(tmp_path / "live.mcap", context=live.context)
        live.add_topic("/clock", "rosgraph_msgs/msg/Clock", Clock)
        live.add_topic("/note", "std_msgs/msg/String", String)
        note = serialize_message(String(data="lever moved"))
        clock = Clock()
        clock.clock.sec, clock.clock.nanosec = 12, 500_000_000
        wall_ns = time.time_ns()
        live.forward("/note", note)
        live.forward("/clock", serialize_message(clock))
        live.forward("/note", note)
        sink.close()
        node.close()
        node.destroy_node()
    finally:
        rclpy.shutdown()
    with open(tmp_path / "live.mcap", "rb") as f:
        logged = [(ch.topic, m.log_time) for _, ch, m in make_reader(f).iter_messages(log_time_order=False)]
    assert logged[0][0] == "/note" and abs(logged[0][1] - wall_ns) < 60e9
    assert logged[1:] == [("/clock", 12_500_000_000), ("/note", 12_500_000_000)]
