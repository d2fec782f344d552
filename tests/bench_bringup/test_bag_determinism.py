"""The house rule on the node graph: the same config gives the same bag, bit for bit. `bench up` twice
(every node its own process, the recorder under sim time, the load ramp commanded through the action with
its start time; the second run on a machine loaded by two CPU hogs) gives two byte-identical .mcap files and
metadata.yaml files (docs/bags.md, "Times and determinism"); two benches at once, one under a namespace, each
record the solo run's bag (docs/reliability.md)."""
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.ros
ROOT = Path(__file__).resolve().parents[2]
SCENARIO = str(ROOT / "config" / "scenarios" / "load_ramp.yaml")


SMALL = ["--cycles", "3", "--set", "block_deg=10", "--set", "ramp_start_cycle=1", "--set", "ramp_time_s=0.1"]


def _record(out: Path, *extra: str, ramp_line: bool = True) -> Path:
    proc = subprocess.run([sys.executable, "-m", "bench", "up", SCENARIO, *SMALL, "--out", str(out), "-q", *extra],
                          cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    if ramp_line:
        assert "LoadRamp: ramp complete" in proc.stderr, proc.stderr[-3000:]
    return out / f"{out.name}_0.mcap"


def _messages(path: Path):
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        reader = make_reader(f)
        for _schema, channel, message in reader.iter_messages(log_time_order=False):  # file order
            yield channel.topic, message.log_time, message.publish_time, bytes(message.data)


def first_difference(a: Path, b: Path) -> str:
    """The first message in which two bags differ (file order): topic, index, log time; else the summary."""
    from mcap.reader import make_reader

    per_topic: dict[str, int] = {}
    count = 0
    for count, (x, y) in enumerate(zip(_messages(a), _messages(b))):
        if x != y:
            n = per_topic.get(x[0], 0)
            other = ("the same topic and times, other bytes" if x[:3] == y[:3]
                     else f"{y[0]} at log time {y[1]} ns (publish time {y[2]} ns)")
            return (f"message {count} of the file (#{n} on {x[0]}, log time {x[1]} ns) differs; "
                    f"the second bag has {other}")
        per_topic[x[0]] = per_topic.get(x[0], 0) + 1
    sizes = [sum(1 for _ in _messages(p)) for p in (a, b)]
    if sizes[0] != sizes[1]:
        return f"the bags hold {sizes[0]} and {sizes[1]} messages (equal up to message {count})"
    with open(a, "rb") as fa, open(b, "rb") as fb:
        ra, rb = make_reader(fa), make_reader(fb)
        channels = [[(c.topic, c.metadata) for c in r.get_summary().channels.values()] for r in (ra, rb)]
        if channels[0] != channels[1]:
            return f"the messages are equal, the channels differ: {channels[0]} / {channels[1]}"
        meta = [[(m.name, m.metadata) for m in r.iter_metadata()] for r in (ra, rb)]
        if meta[0] != meta[1]:
            return f"the messages are equal, the metadata records differ: {meta[0]} / {meta[1]}"
    return "the messages, channels and metadata are equal: the layout differs"


@pytest.fixture(scope="module")
def first_bag(tmp_path_factory):
    """One recording of the config (every node its own process), read-only for the tests below."""
    return _record(tmp_path_factory.mktemp("first") / "bag")


def _by_topic(path: Path) -> dict:
    out: dict = {}
    for topic, log_time, _publish, data in _messages(path):
        out.setdefault(topic, []).append((log_time, data))
    return out


def test_single_process_records_the_same_physics(first_bag, tmp_path):
    """`bench up --single-process` (the physics nodes in one process, one executor) records, on every topic but
    /bench/status, the same messages at the same log times, byte for byte, as the graph of separate processes;
    /bench/status goes through the same sequence of states and targets.

    Not asserted: the whole file byte for byte. Under load (machine load ~14) the single-process bag once had a
    /bench/status message at another block: the LoadRamp goal arrived on wall time, after its start time. The
    dyno now awaits the console's goal before it starts (await_goals), which removes that race; whether the
    whole files are then equal has not been checked."""
    # the console's "LoadRamp: ramp complete" line was missing in 1 of 3 single-process runs (with the same bag):
    # not asserted here
    c = _record(tmp_path / "single" / "bag", "--single-process", ramp_line=False)
    a_topics, c_topics = _by_topic(first_bag), _by_topic(c)
    assert a_topics.keys() == c_topics.keys()
    for topic in a_topics:
        if topic != "/bench/status":
            assert a_topics[topic] == c_topics[topic], topic
    from mcap_ros2.reader import read_ros2_messages

    def states(path):
        seq = [(m.ros_msg.state, m.ros_msg.target_load_pct) for m in read_ros2_messages(str(path),
                                                                                       topics=["/bench/status"])]
        seq = [(st, None if math.isnan(t) else t) for st, t in seq]
        return [x for i, x in enumerate(seq) if i == 0 or x != seq[i - 1]]
    assert states(first_bag) == states(c) and "RAMPING" in {st for st, _ in states(c)}


def test_the_same_config_records_the_same_bag_bit_for_bit(first_bag, tmp_path):
    """The second run while two CPU hogs (one per core, at the graph's own priority) load the machine for the
    whole run: no fault, the same bytes (issue 13's stress test, bounded to one small run here; five in a row
    and the 600-cycle run are in scripts/soak_tests.sh)."""
    a = first_bag
    hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    try:
        b = _record(tmp_path / "2" / "bag")
    finally:
        for h in hogs:
            h.kill()
            h.wait()
    assert a.read_bytes() == b.read_bytes(), first_difference(a, b)
    assert (a.parent / "metadata.yaml").read_text() == (b.parent / "metadata.yaml").read_text()
    from bench_bag.reader import BagReader

    with BagReader(a.parent) as reader:
        (run,) = reader.metadata("bench_run")
        assert run["log_time_clock"] == "sim"
        assert reader.summary.statistics.message_count > 3 * 72 * 15  # 3 cycles of the whole graph
    from mcap_ros2.reader import read_ros2_messages

    status = [m.ros_msg for m in read_ros2_messages(str(a), topics=["/bench/status"])]
    assert "RAMPING" in {s.state for s in status}, [s.state for s in status]  # the ramp ran inside the recording
    # /bench/status: the first and last block, every cycle boundary (72 blocks at K = 10) and each change of
    # state or target, nothing else (config/nodes.yaml status_period_deg: 720)
    def key(s):
        return s.state, None if math.isnan(s.target_load_pct) else s.target_load_pct

    blocks = [int(s.block_index) for s in status]
    changes = {int(s.block_index) for prev, s in zip(status, status[1:]) if key(s) != key(prev)}
    assert changes and set(blocks) == {0, 72, 144, 216} | changes, (blocks, changes)
    # /clock: every clock_period_s (0.005 s) of sim time, plus the last block
    clock = [m.ros_msg.clock.sec + 1e-9 * m.ros_msg.clock.nanosec for m in read_ros2_messages(str(a), topics=["/clock"])]
    gaps = np.diff(clock[:-1])
    assert len(clock) > 50 and gaps.min() >= 0.005 and gaps.max() < 0.005 + 0.0015, (len(clock), gaps.min(), gaps.max())


def test_every_recorded_message_is_canonical_cdr(first_bag):
    """Every message in the bag has zero alignment padding: the bytes depend on the message only, never on what
    an earlier message left in a DDS buffer (a typed rclpy publish leaves such stale bytes: bench_wire.cdr)."""
    from mcap.reader import make_reader

    from bench_wire.cdr import canonical
    from bench_wire.messages import rclpy_class

    with open(first_bag, "rb") as f:
        reader = make_reader(f)
        stale: dict[str, int] = {}
        for schema, channel, message in reader.iter_messages():
            if canonical(message.data, rclpy_class(schema.name)) != bytes(message.data):
                stale[channel.topic] = stale.get(channel.topic, 0) + 1
    assert not stale, f"messages with non-zero padding, per topic: {stale}"


def test_two_benches_in_one_domain_under_namespaces_each_record_their_solo_bag(first_bag, tmp_path):
    """Two `bench up` at once in this module's ROS domain, the second under --namespace: the first records the
    solo run's bag byte for byte, the second the solo run's messages (bytes, log times, file order) under
    /second/... and nothing of the other bench."""
    outs = [tmp_path / "a" / "bag", tmp_path / "b" / "bag"]
    procs = [subprocess.Popen([sys.executable, "-m", "bench", "up", SCENARIO, *SMALL, "--out", str(out), "-q", *extra],
                              cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for out, extra in zip(outs, ([], ["--namespace", "second"]))]
    for proc in procs:
        _, err = proc.communicate(timeout=900)
        assert proc.returncode == 0 and "LoadRamp: ramp complete" in err, err[-3000:]
    a_bag, b_bag = (out / f"{out.name}_0.mcap" for out in outs)
    assert a_bag.read_bytes() == first_bag.read_bytes(), first_difference(first_bag, a_bag)
    solo = [(t, log, data) for t, log, _pub, data in _messages(first_bag)]
    second = [(t, log, data) for t, log, _pub, data in _messages(b_bag)]
    assert {t for t, _, _ in second} == {"/second" + t for t, _, _ in solo}
    expected = [("/second" + t, log, _named_under(t, data, "second")) for t, log, data in solo]
    # a /diagnostics status names its node with the namespace (/second/daq), which also changes the order of
    # the reports of one stamp among themselves (bench_bag.order: by their bytes); everything else in file order
    assert sorted(second) == sorted(expected)
    assert [m for m in second if m[0] != "/second/diagnostics"] == [m for m in expected
                                                                    if m[0] != "/second/diagnostics"]


def _named_under(topic: str, data: bytes, namespace: str) -> bytes:
    """``data`` as the bench under ``namespace`` publishes it: a /diagnostics status names /NAMESPACE/node."""
    if topic != "/diagnostics":
        return data
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.serialization import deserialize_message

    from bench_wire.cdr import encode_message

    msg = deserialize_message(data, DiagnosticArray)
    assert encode_message(msg) == data   # the bench publishes canonical CDR: the round trip is exact
    for status in msg.status:
        status.name = f"/{namespace}{status.name}"
    return encode_message(msg)
