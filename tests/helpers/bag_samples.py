"""Bag content for the bag tests: every bench_msgs type on its own topic, as wire bytes (tests only)."""
from __future__ import annotations

from sample_messages import fill, to_rosbags

from bench_bag import format as fmt
from bench_bag.typestore import typestore
from bench_wire import messages as msg_defs

RUN_METADATA = {"scenario": "unit-test", "config_hash": "0123abcd", "git_revision": "deadbeef"}
LATCHED = fmt.qos_dict(depth=1, durability="transient_local")
LOCK_STEP = fmt.qos_dict(depth=1000)


def topic_of(name: str) -> str:
    return "/bag_test/" + name.split("/")[-1]


def wire(store, name: str, msg) -> bytes:
    """What DDS carries: rosbags' CDR followed by RTPS's zero padding to a multiple of 4 bytes."""
    data = bytes(store.serialize_cdr(to_rosbags(msg, store), name))
    return data + bytes(-len(data) % 4)


def messages(per_topic: int = 3, seed: int = 5):
    """[(topic, type, rclpy message, wire bytes, log_time_ns)] in write order: round robin over the
    types, log times strictly increasing (1 ms apart from a non-zero epoch)."""
    store = typestore()
    out = []
    t = 1_700_000_000_000_000_000
    for k in range(per_topic):
        for i, name in enumerate(msg_defs.message_names()):
            msg = fill(msg_defs.rclpy_class(name), seed + 100 * k + i, 1 + (k + i) % 4)
            out.append((topic_of(name), name, msg, wire(store, name, msg), t))
            t += 1_000_000
    return out


def write_bag(path, items, flush_every: int = 0, **kwargs):
    """Write ``items`` (from ``messages``) with BagWriter; flush() after every ``flush_every`` messages."""
    from bench_bag.writer import BagWriter

    w = BagWriter(path, run_metadata=RUN_METADATA, **kwargs)
    for name in msg_defs.message_names():
        qos = [LATCHED] if name.endswith("BenchStatus") else [LOCK_STEP]
        w.add_topic(topic_of(name), name, qos, msg_defs.generated_type_hash(name))
    for j, (topic, _name, _msg, data, t) in enumerate(items):
        w.write(topic, data, t, t + 7)
        if flush_every and (j + 1) % flush_every == 0:
            w.flush()
    return w.close()
