"""Micro-benchmark: CylinderState at K samples, bench_wire.codec vs convert.py + rclpy (de)serialization.

    .venv/bin/python benchmarks/bench_codec.py [K] [repeats]

Prints the best-of-repeats time per call in microseconds (the box is loaded: best-of filters the noise).
"""
from __future__ import annotations

import dataclasses
import sys
import timeit
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np  # noqa: E402
from bench_msgs.msg import CylinderState  # noqa: E402
from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402

from bench_wire import convert  # noqa: E402
from bench_wire.codec import RecordCodec  # noqa: E402
from bench_wire.header import Header, read_header  # noqa: E402
from sim_core.records import N_SPECIES, BlockWindow, CylinderOutput  # noqa: E402


def random_cylinder(k: int, rng) -> CylinderOutput:
    kw = {"cylinder": 3}
    for f in dataclasses.fields(CylinderOutput):
        if f.name == "cylinder":
            continue
        if f.name == "cycle":
            kw[f.name] = rng.integers(0, 100, k).astype(np.int32)
        elif f.metadata.get("shape") == (N_SPECIES,):
            kw[f.name] = rng.normal(size=(k, N_SPECIES))
        else:
            kw[f.name] = rng.normal(size=k)
    return CylinderOutput(**kw)


def best_us(fn, number: int, repeats: int) -> float:
    return min(timeit.repeat(fn, number=number, repeat=repeats)) / number * 1e6


def main() -> None:
    k = int(sys.argv[1]) if len(sys.argv) > 1 else 10
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 7
    n = 2000
    rng = np.random.default_rng(0)
    record = random_cylinder(k, rng)
    window = BlockWindow(7, 70, k)

    def build_msg():
        msg = CylinderState(cylinder=3)
        convert.record_to_msgs(record, msg)
        convert.fill_header(msg, window, 1.25)
        return msg

    msg = build_msg()
    ser = serialize_message(msg)
    back = deserialize_message(ser, CylinderState)

    codec = RecordCodec(CylinderOutput, CylinderState)
    header = Header.of_window(window, 1.25)
    raw = codec.encode(record, header)
    subset = ("crank_angle_deg", "gas_torque_nm", "inertia_torque_nm", "friction_torque_nm")

    rows = [
        ("convert.record_to_msgs (build msg)", lambda: build_msg()),
        ("rclpy serialize_message", lambda: serialize_message(msg)),
        ("rclpy deserialize_message", lambda: deserialize_message(ser, CylinderState)),
        ("convert.msgs_to_record", lambda: convert.msgs_to_record(CylinderOutput, back, cylinder=3)),
        None,
        ("cdr_codec encode (record -> wire bytes)", lambda: codec.encode(record, header)),
        ("cdr_codec decode, all fields", lambda: codec.decode(raw)),
        ("cdr_codec decode, all fields, copy=False", lambda: codec.decode(raw, copy=False)),
        (f"cdr_codec decode, {len(subset)} fields", lambda: codec.decode(raw, fields=subset)),
        (f"cdr_codec decode, {len(subset)} fields, copy=False", lambda: codec.decode(raw, fields=subset, copy=False)),
        ("cdr_codec read_header", lambda: read_header(raw)),
    ]
    print(f"CylinderState, K = {k} ({len(raw)} wire bytes); best of {repeats} x {n} calls, us per call")
    totals = {}
    for row in rows:
        if row is None:
            print("-" * 60)
            continue
        name, fn = row
        us = best_us(fn, n, repeats)
        totals[name] = us
        print(f"  {name:44s} {us:8.2f}")
    old = sum(v for name, v in totals.items() if not name.startswith("cdr_codec"))
    new = totals["cdr_codec encode (record -> wire bytes)"] + totals["cdr_codec decode, all fields"]
    print(f"  publish + one consumer, convert+rclpy: {old:8.2f} us; cdr_codec: {new:8.2f} us ({old / new:.1f}x)")
    old4 = totals["convert.record_to_msgs (build msg)"] + totals["rclpy serialize_message"] + 4 * (
        totals["rclpy deserialize_message"] + totals["convert.msgs_to_record"])
    new4 = totals["cdr_codec encode (record -> wire bytes)"] + 4 * totals["cdr_codec decode, all fields"]
    print(f"  publish + 4 consumers,  convert+rclpy: {old4:8.2f} us; cdr_codec: {new4:8.2f} us ({old4 / new4:.1f}x)")

    publish_costs(msg, raw, repeats)


def publish_costs(msg, raw: bytes, repeats: int) -> None:
    """rclpy Publisher.publish of the typed message (serialized in C) vs of the codec's bytes (publish_raw),
    no subscriber matched: the cost on the publishing node's thread."""
    import os

    import rclpy
    from rclpy.node import Node

    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    rclpy.init()
    try:
        node = Node("bench_codec")
        pub = node.create_publisher(CylinderState, "/bench_codec/cylinder", 10)
        typed = best_us(lambda: pub.publish(msg), 500, repeats)
        rawed = best_us(lambda: pub.publish(raw), 500, repeats)
        print(f"  rclpy publish(msg) {typed:8.2f} us   publish(raw bytes) {rawed:8.2f} us   (no subscriber)")
        node.destroy_node()
    finally:
        rclpy.shutdown()


if __name__ == "__main__":
    main()
