"""Canonical bag content (bench_bag.order): the table of types that carry their own stamp matches the
interface definitions, stamps and cylinders are read from the wire bytes, and the writer and `recover`
give the same bytes whatever the arrival order of the messages, the order of the topics and the flushes."""
import random

import pytest
from rclpy.serialization import serialize_message
from sample_messages import fill

from bench_bag import format as fmt
from bench_bag import order as bag_order
from bench_bag.reader import BagReader
from bench_bag.recover import recover
from bench_bag.writer import DEFAULT_CHUNK_SIZE, BagWriter
from bench_wire import messages as msg_defs

STAMP_FIRST = {"BlockHeader", "bench_msgs/BlockHeader", "builtin_interfaces/Time"}


def _first_field_type(type_name: str) -> str:
    for line in fmt.msg_text(type_name).splitlines():
        words = line.split("#")[0].split()
        if words:
            return words[0]
    return ""


def _stamp_of(msg):
    for name in ("header", "stamp", "clock"):
        if hasattr(msg, name):
            part = getattr(msg, name)
            return part.stamp if name == "header" else part
    raise AssertionError(type(msg))


def test_stamped_table_is_every_type_that_starts_with_a_time_or_block_header():
    bench = {n for n in msg_defs.message_names() if _first_field_type(n) in STAMP_FIRST}
    assert {n for n in bag_order.STAMPED if n.startswith("bench_msgs/")} == bench
    assert _first_field_type("rosgraph_msgs/msg/Clock") == "builtin_interfaces/Time"
    assert bag_order.is_stamped("rosgraph_msgs/msg/Clock")
    # /diagnostics: every bench node stamps its reports with the sim time of its block (bench_nodes.limit_monitor)
    assert _first_field_type("diagnostic_msgs/msg/DiagnosticArray") == "std_msgs/Header"
    assert bag_order.is_stamped("diagnostic_msgs/msg/DiagnosticArray")


@pytest.mark.parametrize("type_name", sorted(bag_order.STAMPED))
def test_stamp_and_cylinder_are_read_from_the_wire_bytes(type_name):
    msg = fill(msg_defs.rclpy_class(type_name), seed=4)
    stamp = _stamp_of(msg)
    stamp.sec, stamp.nanosec = 1234, 567_890_123
    if hasattr(msg, "cylinder"):
        msg.cylinder = 5
    data = serialize_message(msg)
    assert bag_order.stamp_ns(data) == 1234_567_890_123
    # the analyser's topics carry all cylinders; a cylinder's own topic needs no tie-break; /diagnostics
    # (several nodes' reports with one stamp) is ordered by the bytes
    expected = bytes(data) if type_name in bag_order.BYTES_TIE else (5 if bag_order.STAMPED[type_name] is not None
                                                                      else 0)
    assert bag_order.tie_key(type_name, data) == expected
    assert bag_order.stamp_ns(data[:8]) is None
    stamp.sec = -1
    assert bag_order.stamp_ns(serialize_message(msg)) is None


# ---- synthetic recordings --------------------------------------------------------------------------
TYPES = {"/clock": "rosgraph_msgs/msg/Clock", "/shaft/state": "bench_msgs/msg/ShaftState",
         "/analyser/rates": "bench_msgs/msg/AvailabilityRates", "/bench/status": "bench_msgs/msg/BenchStatus",
         "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray", "/unused": "bench_msgs/msg/PumpState"}


def _stamped(topic: str, t_ns: int, **fields) -> bytes:
    msg = msg_defs.rclpy_class(TYPES[topic])()
    if bag_order.is_stamped(TYPES[topic]):
        stamp = _stamp_of(msg)
        stamp.sec, stamp.nanosec = divmod(t_ns, 1_000_000_000)
    for key, value in fields.items():
        setattr(msg, key, value)
    return serialize_message(msg)


def _streams(n_blocks: int = 12) -> dict[str, list]:
    """Per topic, the (data, log_time) a publisher sends in its own order; rates: one per cylinder and
    stamp, in canonical (cylinder) order here; status: two messages of one stamp at the end."""
    dt = 5_000_000
    out = {t: [] for t in TYPES}
    for b in range(n_blocks):
        t = 10**9 + b * dt
        out["/clock"].append((_stamped("/clock", t + dt), t + dt))
        out["/shaft/state"].append((_stamped("/shaft/state", t), t))
        out["/analyser/rates"] += [(_stamped("/analyser/rates", t, cylinder=c), t) for c in (1, 2, 3)]
        out["/bench/status"].append((_stamped("/bench/status", t + dt, state="RUNNING"), t + dt))
        if b % 4 == 1:  # a node's report, stamped with its block's sim time
            out["/diagnostics"].append((_stamped("/diagnostics", t + dt), t + dt))
    t_end = out["/bench/status"][-1][1]
    out["/bench/status"].append((_stamped("/bench/status", t_end, state="STOPPED"), t_end))
    return out


def _canonical(streams) -> list[tuple]:
    items = [(m[1], topic, bag_order.tie_key(TYPES[topic], m[0]), k, topic, m[0])
             for topic, msgs in streams.items() for k, m in enumerate(msgs)]
    return [(topic, data, t) for t, *_, topic, data in sorted(items)]


def _arrival(streams, rng) -> list[tuple]:
    """A random interleaving that keeps each publisher's order; rates of one stamp in any cylinder order."""
    queues = {}
    for topic, msgs in streams.items():
        msgs = list(msgs)
        if topic == "/analyser/rates":
            groups = [msgs[i:i + 3] for i in range(0, len(msgs), 3)]
            msgs = [m for g in groups for m in rng.sample(g, len(g))]
        queues[topic] = [(topic, d, t) for d, t in msgs]
    out = []
    while any(queues.values()):
        topic = rng.choice([t for t, q in queues.items() if q])
        out.append(queues[topic].pop(0))
    return out


def _write(path, items, topics, rng=None, flush_every=0, chunk_size=2048) -> BagWriter:
    """Write ``items``; with ``rng`` the topics are declared lazily (before their first message, the
    rest at the end) in arrival order, and the writer flushes every ``flush_every`` messages."""
    w = BagWriter(path, run_metadata={"scenario": "order-test"}, chunk_size=chunk_size, flush_period_s=None)
    declare = lambda t: w.add_topic(t, TYPES[t], [fmt.qos_dict()], "")  # noqa: E731
    if rng is None:
        for t in sorted(topics):
            declare(t)
    for j, (topic, data, t) in enumerate(items):
        declare(topic)
        w.write(topic, data, t)
        if flush_every and (j + 1) % flush_every == 0:
            w.flush()
    for t in topics:
        declare(t)
    return w


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_writer_gives_the_canonical_bytes_whatever_the_arrival_order(tmp_path, seed):
    rng = random.Random(seed)
    streams = _streams()
    canonical = _canonical(streams)
    _write(tmp_path / "ref" / "bag", canonical, TYPES).close()
    arrival = _arrival(streams, rng)
    assert arrival != canonical
    _write(tmp_path / "live" / "bag", arrival, list(TYPES)[::-1], rng, flush_every=rng.randint(3, 17)).close()
    ref, live = (tmp_path / d / "bag" / "bag_0.mcap" for d in ("ref", "live"))
    assert live.read_bytes() == ref.read_bytes()
    assert (tmp_path / "live" / "bag" / "metadata.yaml").read_text() == \
        (tmp_path / "ref" / "bag" / "metadata.yaml").read_text()
    with BagReader(tmp_path / "live" / "bag") as reader:
        assert list(reader.topics) == sorted(TYPES)
        got = [(topic, bytes(data), t) for topic, data, t, _ in reader.messages()]
    assert got == canonical
    status = [d for topic, d, _ in got if topic == "/bench/status"]
    assert status[-2:] == [streams["/bench/status"][-2][0], streams["/bench/status"][-1][0]]  # arrival kept


def test_canonical_calls_are_not_rewritten(tmp_path):
    canonical = _canonical(_streams())
    w = _write(tmp_path / "bag", canonical, TYPES)
    assert not w._unordered and not w._irregular
    w.close()
    w = _write(tmp_path / "late" / "bag", canonical, TYPES, rng=random.Random(0))
    assert w._unordered  # a topic declared after the first message
    w.close()


def test_recover_of_a_killed_recording_is_canonical(tmp_path):
    rng = random.Random(7)
    arrival = _arrival(_streams(), rng)[:40]
    kept = sorted({t for t, *_ in arrival})
    w = _write(tmp_path / "live" / "bag", arrival, kept, rng)
    w.flush()
    crashed = tmp_path / "crashed" / "bag"
    crashed.mkdir(parents=True)
    (crashed / "bag_0.mcap").write_bytes(w.path.read_bytes())  # what SIGKILL leaves: no footer
    w.close()
    report = recover(crashed)
    assert not report["complete"] and report["messages"] == len(arrival)
    streams = {t: [(d, lt) for topic, d, lt in arrival if topic == t] for t in kept}
    _write(tmp_path / "ref" / "bag", _canonical(streams), kept, chunk_size=DEFAULT_CHUNK_SIZE).close()
    assert (crashed / "bag_0.mcap").read_bytes() == (tmp_path / "ref" / "bag" / "bag_0.mcap").read_bytes()
    assert (crashed / "metadata.yaml").read_text() == (tmp_path / "ref" / "bag" / "metadata.yaml").read_text()


def test_equal_keys_keep_their_arrival_order_across_chunks(tmp_path):
    first, second = (_stamped("/bench/status", 5, state=s) for s in ("RUNNING", "STOPPED"))
    clock = _stamped("/clock", 1)
    w = BagWriter(tmp_path / "bag", flush_period_s=None)
    for topic in ("/bench/status", "/clock"):
        w.add_topic(topic, TYPES[topic], [], "")
    for topic, data, t in (("/bench/status", first, 5), ("/clock", clock, 1), ("/bench/status", second, 5)):
        w.write(topic, data, t)
        w.flush()  # each message in a chunk of its own
    w.close()
    with BagReader(tmp_path / "bag") as reader:
        assert [bytes(d) for _, d, _, _ in reader.messages()] == [clock, first, second]
