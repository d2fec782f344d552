"""Plan-based CDR: any rclpy message class <-> the exact bytes DDS carries, without rclpy (de)serialization.

The wire form (docs/interfaces.md) is XCDR1 little endian behind the 4-byte encapsulation header
``00 01 00 00``, alignment counted from the byte after the header, zero padding, the whole payload
padded with zeros to a multiple of 4 bytes (= rosbags ``serialize_cdr`` + RTPS padding). Publish the
bytes with ``Publisher.publish(raw)`` (rclpy's publish_raw) and receive them with
``create_subscription(..., raw=True)``.

Layers:

* ``compile_plan(msg_cls)``: the field list of an rclpy message class (from
  ``get_fields_and_field_types()``, nested fixed messages flattened) as leaves; ``encode_message``
  / ``decode_message`` are the generic (slow, any type) encoder and decoder built on it.
* (in ``bench_wire.codec``) ``MessageCodec(msg_cls)``: a message split into *prefix* (leading fixed-size scalars, e.g. the
  BlockHeader and ``cylinder``), *body* (the following run of numeric sequences) and *tail* (anything
  else: strings, message sequences, later scalars; handled generically). For a given tuple of body
  sequence lengths the byte layout is fixed: it is compiled once and cached, so encoding is one
  ``struct.pack`` of the prefix plus one ``b"".join`` of cached separators and the numpy arrays, and
  decoding verifies a cached layout with one ``struct.unpack_from`` of the length words and slices
  numpy views of the raw bytes (no per-element Python, sequences not asked for are skipped).
* (in ``bench_wire.codec``) ``RecordCodec(record_cls, *msg_classes)``: the convert.py field mapping (record field ``f`` ->
  message field ``f``, else ``prefix.rest``), records split over several messages (ShaftOutput ->
  ShaftState + BrakeState), PumpState's ``InjectionCommand[]`` <-> ``sim_core.records.InjectionCommand``.

Usage in a node::

    codec = RecordCodec(CylinderOutput, CylinderState)          # once (compiles the plan)
    pub = node.create_publisher(CylinderState, topic, LOCKSTEP_QOS)
    pub.publish(codec.encode(record, Header.of_window(window, start_time_s)))   # bytes -> publish_raw

    node.create_subscription(CylinderState, topic, on_raw, LOCKSTEP_QOS, raw=True)
    def on_raw(raw: bytes):
        h = read_header(raw)                    # block_index, start_deg, n_deg, sec, nanosec (0.4 us)
        rec = codec.decode(raw)                 # CylinderOutput, cylinder read from the message
        torques = codec.decode(raw, fields=("gas_torque_nm", "inertia_torque_nm"))  # others None

Decoded arrays: by default (``copy=True``) the payload is copied once (one memcpy, ~1 us for a
CylinderState) into a private buffer placed so that the CDR origin is 8-byte aligned; every array is a
view of that buffer: writable, aligned, C-contiguous, exactly the kind of array convert.py gave (numba
kernels see the same signature; no re-JIT). ``copy=False`` returns zero-copy views on the raw bytes
themselves: read-only (``bytes``) and, for 8-byte types, *misaligned* (CDR puts doubles at absolute
offsets 4 + 8m): fine for numpy reads, but numba compiles a separate (readonly, unaligned)
specialization for them; use it for cheap looks at a few fields.
"""
from __future__ import annotations

import dataclasses
import operator
import re
import struct
from functools import lru_cache

import numpy as np

from bench_wire.messages import rclpy_class

ENCAPSULATION = b"\x00\x01\x00\x00"  # CDR_LE, options 0
ORIGIN = 4  # alignment origin: the byte after the encapsulation header

# rosidl type name -> (struct code, size, numpy dtype)
PRIMITIVES = {
    "double": ("d", 8, "<f8"), "float": ("f", 4, "<f4"),
    "int8": ("b", 1, "i1"), "uint8": ("B", 1, "u1"), "octet": ("B", 1, "u1"), "boolean": ("?", 1, "?"),
    "int16": ("h", 2, "<i2"), "uint16": ("H", 2, "<u2"), "int32": ("i", 4, "<i4"), "uint32": ("I", 4, "<u4"),
    "int64": ("q", 8, "<i8"), "uint64": ("Q", 8, "<u8"),
}
_U32 = struct.Struct("<I")
_SEQ_RE = re.compile(r"^sequence<(.+?)(?:,\s*\d+)?>$")
_ARR_RE = re.compile(r"^(.+)\[(\d+)\]$")


def _pad(rel: int, align: int) -> int:
    return -rel % align


# ---------------------------------------------------------------------------------------------------------
# Plans: the flattened field list of a message type
# ---------------------------------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Leaf:
    """One wire item. kind: scalar | string | seq | strseq | msgseq | array."""

    kind: str
    path: str               # dotted path from the message root, e.g. "main.p_pa"
    code: str = ""          # struct code of the (element) primitive
    size: int = 0           # its size = alignment
    dtype: str = ""         # numpy dtype of the (element) primitive
    count: int = 0          # fixed array length (kind array)
    plan: "Plan | None" = None  # element plan (kind msgseq)


@dataclasses.dataclass
class Plan:
    msg_cls: type
    leaves: list
    static: dict | None = None  # all-scalar plans: {start rel % 8: (Struct, size)}

    @property
    def paths(self) -> list[str]:
        return [leaf.path for leaf in self.leaves]


def _base(kind: str) -> str:
    return "string" if kind.startswith("string") else kind  # 'string<=10' -> 'string'


def _add_leaves(leaves: list, path: str, kind: str) -> None:
    kind = kind.strip()
    m = _SEQ_RE.match(kind)
    if m:
        inner = _base(m.group(1).strip())
        if inner in PRIMITIVES:
            code, size, dt = PRIMITIVES[inner]
            leaves.append(Leaf("seq", path, code, size, dt))
        elif inner == "string":
            leaves.append(Leaf("strseq", path))
        elif "/" in inner:
            leaves.append(Leaf("msgseq", path, plan=compile_plan(rclpy_class(inner))))
        else:
            raise NotImplementedError(f"{path}: sequence of {inner!r}")
        return
    m = _ARR_RE.match(kind)
    if m:
        inner, n = _base(m.group(1).strip()), int(m.group(2))
        if inner not in PRIMITIVES:
            raise NotImplementedError(f"{path}: array of {inner!r}")
        code, size, dt = PRIMITIVES[inner]
        leaves.append(Leaf("array", path, code, size, dt, count=n))
        return
    kind = _base(kind)
    if kind in PRIMITIVES:
        code, size, dt = PRIMITIVES[kind]
        leaves.append(Leaf("scalar", path, code, size, dt))
    elif kind == "string":
        leaves.append(Leaf("string", path))
    elif "/" in kind:
        sub = compile_plan(rclpy_class(kind))
        for leaf in sub.leaves:  # a fixed nested message is its members, each aligned on its own
            leaves.append(dataclasses.replace(leaf, path=f"{path}.{leaf.path}"))
    else:
        raise NotImplementedError(f"{path}: type {kind!r}")


@lru_cache(maxsize=None)
def compile_plan(msg_cls) -> Plan:
    leaves: list[Leaf] = []
    for name, kind in msg_cls.get_fields_and_field_types().items():
        _add_leaves(leaves, name, kind)
    plan = Plan(msg_cls, leaves)
    if leaves and all(leaf.kind == "scalar" for leaf in leaves):
        plan.static = {}
        for start in range(8):
            rel, fmt = start, "<"
            for leaf in leaves:
                p = _pad(rel, leaf.size)
                fmt += f"{p}x{leaf.code}" if p else leaf.code
                rel += p + leaf.size
            plan.static[start] = (struct.Struct(fmt), rel - start)
    return plan


# ---------------------------------------------------------------------------------------------------------
# Generic encoder / decoder (any plan; used for tails, tests and non-hot types)
# ---------------------------------------------------------------------------------------------------------
def _getpath(obj, path: str):
    for part in path.split("."):
        obj = getattr(obj, part)
    return obj


def _align(buf: bytearray, align: int) -> None:
    p = _pad(len(buf) - ORIGIN, align)
    if p:
        buf += bytes(p)


def _write_string(buf: bytearray, s) -> None:
    b = s.encode() if isinstance(s, str) else bytes(s)
    _align(buf, 4)
    buf += _U32.pack(len(b) + 1)
    buf += b
    buf += b"\x00"


def _write_static(buf: bytearray, plan: Plan, getter, obj) -> None:
    st, _ = plan.static[(len(buf) - ORIGIN) % 8]
    buf += st.pack(*getter(obj))


def _write(buf: bytearray, plan: Plan, obj, get=_getpath) -> None:
    """Append ``obj`` (an object with the message's attributes: rclpy/rosbags message, record-like)."""
    for leaf in plan.leaves:
        v = get(obj, leaf.path)
        k = leaf.kind
        if k == "scalar":
            _align(buf, leaf.size)
            if isinstance(v, bytes):   # an rclpy ``byte`` field (e.g. DiagnosticStatus.level) is a 1-byte bytes
                v = v[0]
            buf += struct.pack("<" + leaf.code, v)
        elif k == "string":
            _write_string(buf, v)
        elif k == "seq" or k == "array":
            a = np.ascontiguousarray(v, dtype=leaf.dtype)
            if k == "seq":
                _align(buf, 4)
                buf += _U32.pack(a.size)
            elif a.size != leaf.count:
                raise ValueError(f"{leaf.path}: {a.size} values for a [{leaf.count}] array")
            if a.size:
                _align(buf, leaf.size)
                buf += a.tobytes()
        elif k == "strseq":
            _align(buf, 4)
            buf += _U32.pack(len(v))
            for s in v:
                _write_string(buf, s)
        elif k == "msgseq":
            _align(buf, 4)
            buf += _U32.pack(len(v))
            sub = leaf.plan
            if sub.static is not None:
                getter = operator.attrgetter(*sub.paths)
                if len(sub.paths) == 1:
                    getter = (lambda g: (lambda o: (g(o),)))(getter)
                for e in v:
                    _write_static(buf, sub, getter, e)
            else:
                for e in v:
                    _write(buf, sub, e)


def _finish(buf) -> bytes:
    p = -len(buf) % 4
    return bytes(buf) + bytes(p) if p else bytes(buf)


def encode_message(msg) -> bytes:
    """Wire bytes of any message object (rclpy class instance or same-shaped object)."""
    plan = compile_plan(type(msg))
    buf = bytearray(ENCAPSULATION)
    _write(buf, plan, msg)
    return _finish(buf)


def _read_string(raw, rel: int) -> tuple[str, int]:
    rel += _pad(rel, 4)
    n = _U32.unpack_from(raw, ORIGIN + rel)[0]
    start = ORIGIN + rel + 4
    if n < 1 or start + n > len(raw) or raw[start + n - 1] != 0:
        raise ValueError(f"bad CDR string at {start}")
    return bytes(raw[start:start + n - 1]).decode(), rel + 4 + n


def _read(plan: Plan, raw, rel: int, out: dict, prefix: str = "") -> int:
    """Decode ``plan`` from relative offset ``rel``; fill ``out`` (flat, dotted paths); return the end."""
    for leaf in plan.leaves:
        k = leaf.kind
        if k == "scalar":
            rel += _pad(rel, leaf.size)
            out[prefix + leaf.path] = struct.unpack_from("<" + leaf.code, raw, ORIGIN + rel)[0]
            rel += leaf.size
        elif k == "string":
            out[prefix + leaf.path], rel = _read_string(raw, rel)
        elif k == "seq" or k == "array":
            if k == "seq":
                rel += _pad(rel, 4)
                n = _U32.unpack_from(raw, ORIGIN + rel)[0]
                rel += 4
            else:
                n = leaf.count
            if n:
                rel += _pad(rel, leaf.size)
            if ORIGIN + rel + n * leaf.size > len(raw):
                raise ValueError(f"{leaf.path}: sequence of {n} runs past the end of the buffer")
            out[prefix + leaf.path] = np.frombuffer(raw, leaf.dtype, n, ORIGIN + rel)
            rel += n * leaf.size
        elif k == "strseq":
            rel += _pad(rel, 4)
            n = _U32.unpack_from(raw, ORIGIN + rel)[0]
            rel += 4
            items = []
            for _ in range(n):
                s, rel = _read_string(raw, rel)
                items.append(s)
            out[prefix + leaf.path] = items
        elif k == "msgseq":
            rel += _pad(rel, 4)
            n = _U32.unpack_from(raw, ORIGIN + rel)[0]
            rel += 4
            sub = leaf.plan
            items = []
            if sub.static is not None:
                names = sub.paths
                for _ in range(n):
                    st, size = sub.static[rel % 8]
                    items.append(dict(zip(names, st.unpack_from(raw, ORIGIN + rel))))
                    rel += size
            else:
                for _ in range(n):
                    d: dict = {}
                    rel = _read(sub, raw, rel, d)
                    items.append(d)
            out[prefix + leaf.path] = items
    return rel


def decode_message(raw, msg_cls) -> dict:
    """Every leaf of ``msg_cls`` from wire bytes, as {dotted path: value} (arrays are views on ``raw``;
    message sequences are lists of such dicts)."""
    if bytes(raw[:2]) != ENCAPSULATION[:2]:
        raise ValueError(f"encapsulation {bytes(raw[:4]).hex()}: expected CDR little endian (0001)")
    out: dict = {}
    _read(compile_plan(msg_cls), raw, 0, out)
    return out


def _walk_pads(plan: Plan, raw, rel: int, pads: list) -> int:
    """Like _read, but only note the alignment padding as (absolute start, length) in ``pads``."""
    def align(rel: int, a: int) -> int:
        p = _pad(rel, a)
        if p:
            pads.append((ORIGIN + rel, p))
        return rel + p

    for leaf in plan.leaves:
        k = leaf.kind
        if k == "scalar":
            rel = align(rel, leaf.size) + leaf.size
        elif k == "string":
            rel = align(rel, 4)
            rel += 4 + _U32.unpack_from(raw, ORIGIN + rel)[0]
        elif k == "seq" or k == "array":
            n = leaf.count
            if k == "seq":
                rel = align(rel, 4)
                n = _U32.unpack_from(raw, ORIGIN + rel)[0]
                rel += 4
            if n:
                rel = align(rel, leaf.size) + n * leaf.size
        elif k == "strseq":
            rel = align(rel, 4)
            n = _U32.unpack_from(raw, ORIGIN + rel)[0]
            rel += 4
            for _ in range(n):
                rel = align(rel, 4)
                rel += 4 + _U32.unpack_from(raw, ORIGIN + rel)[0]
        elif k == "msgseq":
            rel = align(rel, 4)
            n = _U32.unpack_from(raw, ORIGIN + rel)[0]
            rel += 4
            for _ in range(n):
                rel = _walk_pads(leaf.plan, raw, rel, pads)
    return rel


def canonical(raw, msg_cls) -> bytes:
    """``raw`` with every alignment and trailing padding byte zeroed: the canonical wire form.

    rclpy's typed ``Publisher.publish(msg)`` (rmw_fastrtps, Jazzy) leaves stale bytes from the previous
    message in the alignment padding on the wire, so byte-comparing what a typed publisher sent needs this;
    ``RecordCodec.encode`` / ``encode_message`` always write zero padding."""
    if bytes(raw[:2]) != ENCAPSULATION[:2]:
        raise ValueError(f"encapsulation {bytes(raw[:4]).hex()}: expected CDR little endian (0001)")
    pads: list = []
    end = ORIGIN + _walk_pads(compile_plan(msg_cls), raw, 0, pads)
    out = bytearray(raw[:end])
    out[2:4] = ENCAPSULATION[2:4]
    for start, n in pads:
        out[start:start + n] = bytes(n)
    return _finish(out)
