"""bench_wire.codec: the bytes it encodes are the DDS wire bytes (rosbags' serialize_cdr + zero padding
to 4, and what a real rclpy publisher sends), and it decodes wire bytes back to the record exactly."""
from __future__ import annotations

import dataclasses
import time

import numpy as np
import pytest
from bench_msgs.msg import AirPathState, BrakeState, CylinderState, InjectionCommand, PumpState, ShaftState
from sample_messages import fill, to_rosbags

from bench_wire import convert
from bench_bag.typestore import typestore
from bench_wire import messages as msg_defs
from bench_wire.cdr import _walk_pads, canonical, compile_plan, decode_message, encode_message
from bench_wire.codec import MessageCodec, RecordCodec
from bench_wire.header import Header, read_header
from sim_core.records import N_SPECIES, AirPathOutput, BlockWindow, CylinderOutput, PumpOutput, ShaftOutput
from sim_core.records import InjectionCommand as Cmd

CASES = [
    (CylinderOutput, (CylinderState,), {"cylinder": 3}),
    (AirPathOutput, (AirPathState,), {}),
    (ShaftOutput, (ShaftState, BrakeState), {}),
    (PumpOutput, (PumpState,), {}),
]
IDS = [c[0].__name__ for c in CASES]
WINDOW = BlockWindow(7, 70, 10)
STAMP_S = 1.25


def _random_record(cls, k, rng, scalars, n_commands=0):
    kwargs = dict(scalars)
    for f in dataclasses.fields(cls):
        if f.name in kwargs:
            continue
        if f.name == "commands":
            kwargs[f.name] = [
                Cmd(cylinder=int(rng.integers(1, 7)), cycle=int(rng.integers(-5, 1000)),
                    start_deg=float(rng.normal()), duration_deg=float(rng.normal()), mass_kg=float(rng.normal()),
                    mean_dp_pa=float(rng.normal()), rack_mm=float(rng.normal()), speed_rpm=float(rng.normal()))
                for _ in range(n_commands)]
        elif f.name == "cycle":
            kwargs[f.name] = rng.integers(-2**31, 2**31 - 1, k).astype(np.int32)
        elif f.metadata.get("shape") == (N_SPECIES,):
            kwargs[f.name] = rng.normal(size=(k, N_SPECIES))
        else:
            kwargs[f.name] = rng.normal(size=k) * 10.0 ** rng.integers(-12, 12, k)
    return cls(**kwargs)


def _convert_msgs(record, msg_classes, header: Header, extra=None):
    """The rclpy messages the nodes build today (convert.record_to_msgs + header + scalars)."""
    msgs = [m() for m in msg_classes]
    convert.record_to_msgs(record, *msgs)
    for m in msgs:
        h = m.header
        h.block_index, h.start_deg, h.n_deg = header.block_index, header.start_deg, header.n_deg
        h.stamp.sec, h.stamp.nanosec = header.sec, header.nanosec
        if isinstance(m, CylinderState):
            m.cylinder = record.cylinder
        if isinstance(m, PumpState):
            m.commands = [convert.command_to_msg(c, InjectionCommand) for c in record.commands]
        for name, value in (extra or {}).items():
            if hasattr(m, name):
                setattr(m, name, np.asarray(value, dtype=np.float64).tolist())
    return msgs


def _rosbags_wire(msg) -> bytes:
    store = typestore()
    name = f"bench_msgs/msg/{type(msg).__name__}"
    raw = bytes(store.serialize_cdr(to_rosbags(msg, store), name))
    return raw + bytes(-len(raw) % 4)


def _as_tuple(x):
    return x if isinstance(x, tuple) else (x,)


def _assert_record_equal(cls, back, record, fields=None):
    for f in dataclasses.fields(cls):
        want = getattr(record, f.name)
        got = getattr(back, f.name)
        if fields is not None and f.name not in fields and not (f.name == "cylinder" and got == want):
            assert got is None, f.name
            continue
        if isinstance(want, np.ndarray):
            assert isinstance(got, np.ndarray), f.name
            assert got.shape == want.shape and got.dtype == want.dtype, (f.name, got.shape, got.dtype)
            assert np.array_equal(got, want), f.name
        else:
            assert got == want, f.name


def _extra_for(cls, k, rng):
    return {"load_pct": rng.normal(size=k)} if cls is ShaftOutput else {}


# ---------------------------------------------------------------------------------------------------------
# encode == rosbags, decode == record (no DDS)
# ---------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("k", [0, 1, 10])
@pytest.mark.parametrize("cls, msg_classes, scalars", CASES, ids=IDS)
def test_encode_equals_rosbags_and_decode_is_exact(cls, msg_classes, scalars, k):
    rng = np.random.default_rng(100 + k)
    for n_commands in ([0, 1, 5] if cls is PumpOutput else [0]):
        record = _random_record(cls, k, rng, scalars, n_commands)
        header = Header.of_window(BlockWindow(7, 70, k), STAMP_S)
        extra = _extra_for(cls, k, rng)
        codec = RecordCodec(cls, *msg_classes)
        wire = _as_tuple(codec.encode(record, header, **extra))
        msgs = _convert_msgs(record, msg_classes, header, extra)
        assert len(wire) == len(msgs)
        for raw, msg in zip(wire, msgs):
            assert isinstance(raw, bytes) and len(raw) % 4 == 0
            assert raw == _rosbags_wire(msg), (type(msg).__name__, k, n_commands)
            assert raw == encode_message(msg)
            assert read_header(raw) == header
        back = codec.decode(*wire)
        _assert_record_equal(cls, back, record)
        # the same as convert's path through rclpy messages
        ref = convert.msgs_to_record(cls, *msgs, **scalars)
        if cls is PumpOutput:
            ref.commands = [convert.msg_to_command(c) for c in msgs[0].commands]
        _assert_record_equal(cls, back, ref)


@pytest.mark.parametrize("cls, msg_classes, scalars", CASES, ids=IDS)
def test_decode_field_subsets(cls, msg_classes, scalars):
    rng = np.random.default_rng(7)
    record = _random_record(cls, 10, rng, scalars, n_commands=3)
    codec = RecordCodec(cls, *msg_classes)
    wire = _as_tuple(codec.encode(record, Header.of_window(WINDOW, STAMP_S), **_extra_for(cls, 10, rng)))
    names = [f.name for f in dataclasses.fields(cls)]
    subsets = [names[:1], names[-1:], names[::3], names[1::2], [names[len(names) // 2]], list(reversed(names))]
    for fields in subsets:
        back = codec.decode(*wire, fields=fields)
        _assert_record_equal(cls, back, record, fields=set(fields))
    with pytest.raises(KeyError, match="no_such_field"):
        codec.decode(*wire, fields=["no_such_field"])


def test_decoded_arrays_are_aligned_writable_copies_or_read_only_views():
    rng = np.random.default_rng(3)
    record = _random_record(CylinderOutput, 10, rng, {"cylinder": 2})
    codec = RecordCodec(CylinderOutput, CylinderState)
    raw = codec.encode(record, Header.of_window(WINDOW, STAMP_S))
    rw = codec.decode(raw)
    for f in dataclasses.fields(CylinderOutput):
        a = getattr(rw, f.name)
        if isinstance(a, np.ndarray):
            assert a.flags.writeable and a.flags.aligned and a.flags.c_contiguous, f.name
    assert rw.main_mass_kg.shape == (10, N_SPECIES) and rw.cycle.dtype == np.int32
    rw.main_p_pa[:] = 0.0
    rw.main_mass_kg[0, 0] = -1.0
    assert np.array_equal(rw.main_t_k, record.main_t_k)            # fields do not overlap
    assert np.array_equal(codec.decode(raw).main_p_pa, record.main_p_pa)  # raw untouched, copies private
    # the same numba types as convert's arrays: kernels warmed up on records are not re-compiled
    import numba
    from rclpy.serialization import deserialize_message, serialize_message

    (msg,) = _convert_msgs(record, (CylinderState,), Header(1, 0, 10))
    ref = convert.msgs_to_record(CylinderOutput, deserialize_message(serialize_message(msg), CylinderState),
                                 cylinder=2)
    for f in dataclasses.fields(CylinderOutput):
        if isinstance(getattr(ref, f.name), np.ndarray):
            assert numba.typeof(getattr(rw, f.name)) == numba.typeof(getattr(ref, f.name)), f.name
    ro = codec.decode(raw, copy=False)
    assert not ro.main_p_pa.flags.writeable and not ro.main_mass_kg.flags.writeable
    _assert_record_equal(CylinderOutput, ro, record)
    _assert_record_equal(CylinderOutput, codec.decode(raw, fields=["cycle", "main_mass_kg"], copy=False), record,
                         fields={"cycle", "main_mass_kg"})


def test_split_record_and_partial_inputs():
    """ShaftOutput spans ShaftState + BrakeState; a node subscribed to the shaft only gets None for the rest
    (like convert.msgs_to_record(..., partial=True))."""
    rng = np.random.default_rng(5)
    record = _random_record(ShaftOutput, 10, rng, {})
    codec = RecordCodec(ShaftOutput, ShaftState, BrakeState)
    shaft, brake = codec.encode(record, Header.of_window(WINDOW, STAMP_S), load_pct=np.arange(10.0))
    back = codec.decode(shaft)
    assert np.array_equal(back.speed_rad_s, record.speed_rad_s) and back.load_torque_nm is None
    back = codec.decode(None, brake, fields=["brake_lever"])
    assert np.array_equal(back.brake_lever, record.brake_lever) and back.time_s is None
    assert np.array_equal(MessageCodec(BrakeState).decode_fields(brake, ["load_pct"])["load_pct"], np.arange(10.0))
    # load_pct not given: an empty sequence (what an unset rclpy field serializes to)
    _, brake0 = codec.encode(record, Header(1, 0, 10))
    assert MessageCodec(BrakeState).decode_fields(brake0)["load_pct"].size == 0


def test_edge_cases_empty_and_uneven_sequences():
    """Sequences of different lengths in one message (incl. empty ones between full ones) and a layout
    cache that sees many shapes: every encode equals rosbags and decodes back."""
    rng = np.random.default_rng(9)
    codec = RecordCodec(CylinderOutput, CylinderState)
    for trial in range(40):
        record = _random_record(CylinderOutput, 10, rng, {"cylinder": int(rng.integers(0, 256))})
        for f in dataclasses.fields(CylinderOutput):
            value = getattr(record, f.name)
            if isinstance(value, np.ndarray) and rng.random() < 0.5:
                n = int(rng.integers(0, 4))
                setattr(record, f.name, value[:n].copy())
        header = Header(int(rng.integers(0, 2**63)), int(rng.integers(-2**62, 2**62)),
                        int(rng.integers(0, 2**32)), int(rng.integers(-2**31, 2**31)), int(rng.integers(0, 10**9)))
        raw = codec.encode(record, header)
        (msg,) = _convert_msgs(record, (CylinderState,), header)
        assert raw == _rosbags_wire(msg), trial
        _assert_record_equal(CylinderOutput, codec.decode(raw), record)
        assert read_header(raw) == header


def test_input_arrays_are_coerced_like_convert():
    """Non-contiguous, transposed-then-copied, int64 or float32 inputs give the same bytes as convert."""
    rng = np.random.default_rng(11)
    record = _random_record(CylinderOutput, 10, rng, {"cylinder": 1})
    codec = RecordCodec(CylinderOutput, CylinderState)
    header = Header.of_window(WINDOW, STAMP_S)
    ref = codec.encode(record, header)
    odd = dataclasses.replace(record)
    odd.crank_angle_deg = np.repeat(record.crank_angle_deg, 2)[::2]     # strided view
    odd.main_mass_kg = np.asfortranarray(record.main_mass_kg)             # F-order (K, 4)
    odd.cycle = record.cycle.astype(np.int64)                             # convert casts to int32
    odd.work_j = list(record.work_j)                                      # a plain list
    assert not odd.crank_angle_deg.flags.c_contiguous
    assert codec.encode(odd, header) == ref
    # a field left None travels as an empty sequence (convert skips it: the message field stays empty)
    odd.work_j = None
    (msg,) = _convert_msgs(odd, (CylinderState,), header)
    assert codec.encode(odd, header) == _rosbags_wire(msg)
    assert codec.decode(codec.encode(odd, header)).work_j.size == 0


def test_message_scalars_and_extras_by_keyword():
    rng = np.random.default_rng(12)
    record = _random_record(CylinderOutput, 10, rng, {"cylinder": 2})
    codec = RecordCodec(CylinderOutput, CylinderState)
    raw = codec.encode(record, Header(1, 0, 10), cylinder=6)
    assert codec.decode(raw).cylinder == 6 and codec.decode(raw, cylinder=1).cylinder == 1
    with pytest.raises(TypeError, match="load_pc"):
        RecordCodec(ShaftOutput, ShaftState, BrakeState).encode(
            _random_record(ShaftOutput, 10, rng, {}), Header(1, 0, 10), load_pc=np.zeros(10))


def test_header_helpers_match_convert():
    for window, t in [(None, 0.0), (BlockWindow(0, 0, 10), 0.123456789), (BlockWindow(41, 410, 10), 3.5e3)]:
        h = Header.of_window(window, t)
        msg = CylinderState()
        convert.fill_header(msg, window, t)
        assert (h.block_index, h.start_deg, h.n_deg, h.sec, h.nanosec) == (
            msg.header.block_index, msg.header.start_deg, msg.header.n_deg, msg.header.stamp.sec,
            msg.header.stamp.nanosec)
        assert h.window == convert.window_of(msg) and h.stamp_s == convert.time_seconds(msg.header.stamp)


@pytest.mark.parametrize("name", msg_defs.message_names())
@pytest.mark.parametrize("n", [0, 1, 3])
def test_generic_plan_every_message_type(name, n):
    """The generic plan encoder/decoder over every bench_msgs type (strings, string[], nested messages,
    sequences of messages) against rosbags."""
    cls = msg_defs.rclpy_class(name)
    msg = fill(cls, 5, n)
    raw = encode_message(msg)
    assert raw == _rosbags_wire(msg), name
    flat = decode_message(raw, cls)
    for leaf in compile_plan(cls).leaves:
        value = msg
        for part in leaf.path.split("."):
            value = getattr(value, part)
        got = flat[leaf.path]
        if leaf.kind in ("seq", "array"):
            assert np.array_equal(got, np.asarray(value, dtype=leaf.dtype)), leaf.path
        elif leaf.kind == "msgseq":
            assert len(got) == len(value)
            assert [encode_message(v) for v in value] == [
                encode_message(type(v)(**d)) for v, d in zip(value, got)], leaf.path
        else:
            assert got == (list(value) if leaf.kind == "strseq" else value), leaf.path


def test_strings_with_utf8_and_empty():
    from bench_msgs.msg import BenchStatus, DaqTimeChannels

    for msg in [BenchStatus(state="", scenario="ünïcode ✓", message="x" * 37),
                DaqTimeChannels(driver="sim", names=["", "a", "speed_rpm"], units=["rpm", "", "°C"], time_s=[1.0],
                                values=[2.0, 3.0])]:
        raw = encode_message(msg)
        assert raw == _rosbags_wire(msg)
        flat = decode_message(raw, type(msg))
        for leaf in compile_plan(type(msg)).leaves:
            if leaf.kind in ("string", "strseq"):
                want = getattr(msg, leaf.path)
                assert flat[leaf.path] == (list(want) if leaf.kind == "strseq" else want)


def test_bad_input_is_refused():
    codec = RecordCodec(CylinderOutput, CylinderState)
    rng = np.random.default_rng(1)
    raw = codec.encode(_random_record(CylinderOutput, 10, rng, {"cylinder": 1}), Header(1, 0, 10))
    with pytest.raises(ValueError, match="encapsulation"):
        codec.decode(b"\x01\x01\x00\x00" + raw[4:])
    with pytest.raises(ValueError, match="truncated|bytes"):
        codec.decode(raw[: len(raw) // 2])
    with pytest.raises(ValueError):
        codec.decode(raw[:-8])
    record = _random_record(CylinderOutput, 10, rng, {"cylinder": 1})
    record.main_mass_kg = np.zeros(7)  # not K x 4
    with pytest.raises(ValueError, match="multiple of 4"):
        codec.decode(codec.encode(record, Header(1, 0, 10)))


# ---------------------------------------------------------------------------------------------------------
# over real DDS: a typed rclpy publisher's wire bytes == encode; our raw bytes published == the message
# ---------------------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def dds():
    import rclpy
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    rclpy.init()
    node = Node("cdr_codec_test")
    qos = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
    channels = {}

    def channel(msg_cls):
        if msg_cls not in channels:
            topic = f"/cdr_codec_test/{msg_cls.__name__}"
            got_raw, got_typed = [], []
            pub = node.create_publisher(msg_cls, topic, qos)
            node.create_subscription(msg_cls, topic, got_raw.append, qos, raw=True)
            node.create_subscription(msg_cls, topic, got_typed.append, qos)
            assert _spin_until(node, lambda: pub.get_subscription_count() >= 2)
            channels[msg_cls] = (pub, got_raw, got_typed)
        return channels[msg_cls]

    def send(msg_cls, payload):
        """Publish (a message or raw bytes); return (raw bytes, typed message) as received."""
        pub, got_raw, got_typed = channel(msg_cls)
        got_raw.clear()
        got_typed.clear()
        pub.publish(payload)
        assert _spin_until(node, lambda: got_raw and got_typed), msg_cls
        return got_raw[0], got_typed[0]

    yield send
    node.destroy_node()
    rclpy.shutdown()


def _spin_until(node, predicate, timeout_s=20.0):
    import rclpy

    deadline = time.monotonic() + timeout_s
    while not predicate() and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    return bool(predicate())


@pytest.mark.ros
@pytest.mark.parametrize("k", [1, 10])
@pytest.mark.parametrize("cls, msg_classes, scalars", CASES, ids=IDS)
def test_encode_equals_rclpy_wire_and_raw_publish_round_trips(dds, cls, msg_classes, scalars, k):
    rng = np.random.default_rng(200 + k)
    for n_commands in ([0, 4] if cls is PumpOutput else [0]):
        record = _random_record(cls, k, rng, scalars, n_commands)
        header = Header.of_window(BlockWindow(12, 120, k), 7.000000001)
        extra = _extra_for(cls, k, rng)
        codec = RecordCodec(cls, *msg_classes)
        ours = _as_tuple(codec.encode(record, header, **extra))
        msgs = _convert_msgs(record, msg_classes, header, extra)
        received, typed_wires = [], []
        for raw, msg in zip(ours, msgs):
            wire, _ = dds(type(msg), msg)            # what rclpy + DDS put on the wire for the message
            # equal up to the alignment padding, where a typed rclpy publisher leaves stale bytes
            assert len(wire) == len(raw)
            assert canonical(wire, type(msg)) == raw == _rosbags_wire(msg), (type(msg).__name__, k)
            typed_wires.append(wire)
            wire2, typed = dds(type(msg), raw)       # our bytes through publish_raw
            assert wire2 == raw
            assert encode_message(typed) == raw      # rclpy's typed subscriber read the same content
            received.append(wire2)
        _assert_record_equal(cls, codec.decode(*received), record)
        _assert_record_equal(cls, codec.decode(*typed_wires), record)


@pytest.mark.ros
def test_typed_publisher_padding_is_not_canonical_but_decodes(dds):
    """Documents the rclpy/rmw_fastrtps behaviour the codec works around: after a message with other
    content, the padding bytes of a typed publish are stale; canonical() zeroes them, decode ignores them."""
    rng = np.random.default_rng(42)
    codec = RecordCodec(CylinderOutput, CylinderState)
    for k in (10, 1, 10):
        record = _random_record(CylinderOutput, k, rng, {"cylinder": 4})
        header = Header.of_window(BlockWindow(3, 30, k), 0.5)
        (msg,) = _convert_msgs(record, (CylinderState,), header)
        wire, _ = dds(CylinderState, msg)
        ours = codec.encode(record, header)
        diff = [i for i in range(len(ours)) if wire[i] != ours[i]]
        spans = []
        end = 4 + _walk_pads(compile_plan(CylinderState), ours, 0, spans)
        pads = set(range(end, len(ours)))  # RTPS padding to 4
        for start, n in spans:
            pads.update(range(start, start + n))
        assert set(diff) <= pads
        assert canonical(wire, CylinderState) == ours
        _assert_record_equal(CylinderOutput, codec.decode(wire), record)
