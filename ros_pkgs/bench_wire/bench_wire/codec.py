"""Plan-based CDR codec: sim_core block records <-> the exact bytes DDS carries, without rclpy messages.

The wire form (docs/interfaces.md) is XCDR1 little endian behind the 4-byte encapsulation header
``00 01 00 00``, alignment counted from the byte after the header, zero padding, the whole payload
padded with zeros to a multiple of 4 bytes (= rosbags ``serialize_cdr`` + RTPS padding). Publish the
bytes with ``Publisher.publish(raw)`` (rclpy's publish_raw) and receive them with
``create_subscription(..., raw=True)``.

Layers:

* ``compile_plan(msg_cls)``: the field list of an rclpy message class (from
  ``get_fields_and_field_types()``, nested fixed messages flattened) as leaves; ``encode_message``
  / ``decode_message`` are the generic (slow, any type) encoder and decoder built on it.
* ``MessageCodec(msg_cls)``: a message split into *prefix* (leading fixed-size scalars, e.g. the
  BlockHeader and ``cylinder``), *body* (the following run of numeric sequences) and *tail* (anything
  else: strings, message sequences, later scalars; handled generically). For a given tuple of body
  sequence lengths the byte layout is fixed: it is compiled once and cached, so encoding is one
  ``struct.pack`` of the prefix plus one ``b"".join`` of cached separators and the numpy arrays, and
  decoding verifies a cached layout with one ``struct.unpack_from`` of the length words and slices
  numpy views of the raw bytes (no per-element Python, sequences not asked for are skipped).
* ``RecordCodec(record_cls, *msg_classes)``: the convert.py field mapping (record field ``f`` ->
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
import importlib
import math
import operator
import re
import struct
from functools import lru_cache
from typing import NamedTuple

import numpy as np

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


def _msg_class(kind: str):
    pkg, _, name = kind.partition("/")
    if "/" in name:  # 'pkg/msg/Name'
        name = name.split("/")[-1]
    return getattr(importlib.import_module(f"{pkg}.msg"), name)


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
            leaves.append(Leaf("msgseq", path, plan=compile_plan(_msg_class(inner))))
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
        sub = compile_plan(_msg_class(kind))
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


# ---------------------------------------------------------------------------------------------------------
# Block header
# ---------------------------------------------------------------------------------------------------------
class Header(NamedTuple):
    """The BlockHeader values: block_index, start_deg, n_deg and the stamp (sec, nanosec)."""

    block_index: int
    start_deg: int
    n_deg: int
    sec: int = 0
    nanosec: int = 0

    @classmethod
    def make(cls, block_index: int, start_deg: int, n_deg: int, stamp_s: float) -> "Header":
        """Stamp from seconds, rounded to the nanosecond like convert.time_msg."""
        ns = int(round(stamp_s * 1e9))
        return cls(int(block_index), int(start_deg), int(n_deg), ns // 1_000_000_000, ns % 1_000_000_000)

    @classmethod
    def of_window(cls, window, start_time_s: float) -> "Header":
        """What convert.fill_header writes: index window.index + 1, or 0/0/0 for ``window`` None."""
        if window is None:
            return cls.make(0, 0, 0, start_time_s)
        return cls.make(window.index + 1, window.start_deg, window.n_deg, start_time_s)

    @property
    def stamp_s(self) -> float:
        """Like convert.time_seconds."""
        return self.sec + self.nanosec * 1e-9

    @property
    def window(self):
        """Like convert.window_of: the sim_core BlockWindow, None for the initial state."""
        from sim_core.records import BlockWindow

        if self.block_index == 0:
            return None
        return BlockWindow(index=self.block_index - 1, start_deg=self.start_deg, n_deg=self.n_deg)


# BlockHeader as the first field: stamp.sec i32 @0, nanosec u32 @4, block_index u64 @8, start_deg i64 @16,
# n_deg u32 @24 (relative to the origin)
_HEADER = struct.Struct("<4xiIQqI")


def read_header(raw) -> Header:
    """The BlockHeader of any message whose first field is ``header: BlockHeader`` (no other decoding)."""
    sec, nanosec, block_index, start_deg, n_deg = _HEADER.unpack_from(raw)
    return Header(block_index, start_deg, n_deg, sec, nanosec)


# ---------------------------------------------------------------------------------------------------------
# Fast per-message codec
# ---------------------------------------------------------------------------------------------------------
_DTYPE = operator.attrgetter("dtype")
_SIZE = operator.attrgetter("size")
_MAX_LAYOUTS = 64


class _Layout:
    """The byte layout of a message's body for one tuple of sequence lengths."""

    __slots__ = ("counts", "template", "check", "end", "bases", "flat", "shaped", "index")

    def __init__(self, codec: "MessageCodec", counts: tuple) -> None:
        self.counts = counts
        rel = codec.prefix_size
        seps, check, last = [], "<", 0
        base_ids: dict = {}
        flat = ([], [], [])            # names, base ids, slices      (1-D fields)
        shaped = ([], [], [], [])      # names, base ids, slices, shapes (K x width fields)
        self.index = {}                # every body field: name -> (base id, slice, shape or None)
        keep = codec.default_names
        for leaf, width, name, n in zip(codec.body, codec.widths, codec.names, counts):
            p = _pad(rel, 4)
            rel += p
            lpos = ORIGIN + rel
            check += f"{lpos - last}xI" if lpos > last else "I"
            last = lpos + 4
            rel += 4
            q = _pad(rel, leaf.size) if n else 0
            rel += q
            seps.append(bytes(p) + _U32.pack(n) + bytes(q))
            first = rel // leaf.size
            bid = base_ids.setdefault(np.dtype(leaf.dtype), len(base_ids))
            sl = slice(first, first + n) if n else slice(0, 0)
            if width != 1 and n % width:
                raise ValueError(f"{leaf.path}: {n} values, not a multiple of {width}")
            shape = (n // width, width) if width != 1 else None
            self.index[name] = (bid, sl, shape)
            if keep is None or name in keep:
                group = flat if shape is None else shaped
                group[0].append(name)
                group[1].append(bid)
                group[2].append(sl)
                if shape is not None:
                    shaped[3].append(shape)
            rel += n * leaf.size
        self.end = rel
        self.check = struct.Struct(check)
        self.template = [None]
        for s in seps:
            self.template += [s, None]
        self.template.append(bytes(_pad(ORIGIN + rel, 4)) if not codec.tail else b"")
        # one 1-D view per dtype from the origin over the whole body: every field is a slice of it
        self.bases = [(dt, rel // dt.itemsize) for dt in base_ids]
        self.flat, self.shaped = flat, shaped

    def make_views(self, raw) -> list:
        return [np.frombuffer(raw, dt, count, ORIGIN) for dt, count in self.bases]

    def fill(self, raw, out: dict) -> None:
        """All default fields of ``raw`` into ``out``."""
        views = [np.frombuffer(raw, dt, count, ORIGIN) for dt, count in self.bases]
        names, bids, slices = self.flat
        out.update(zip(names, map(operator.getitem, [views[b] for b in bids], slices)))
        names, bids, slices, shapes = self.shaped
        if names:
            out.update(zip(names, map(np.ndarray.reshape,
                                      map(operator.getitem, [views[b] for b in bids], slices), shapes)))


class MessageCodec:
    """Fast encoder/decoder of one message type (see the module doc: prefix, body, tail).

    ``names`` renames body/prefix/tail paths in decoded dicts (default: the dotted path); ``widths``
    gives a row width per body path (4 for the K x 4 species arrays: decoded as (K, 4) views)."""

    def __init__(self, msg_cls, names: dict | None = None, widths: dict | None = None,
                 only_named: bool = False) -> None:
        self.default_names = set(names.values()) if only_named and names else (set() if only_named else None)
        names, widths = names or {}, widths or {}
        self.msg_cls = msg_cls
        self.plan = compile_plan(msg_cls)
        leaves = self.plan.leaves
        i = 0
        while i < len(leaves) and leaves[i].kind == "scalar":
            i += 1
        j = i
        while j < len(leaves) and leaves[j].kind == "seq":
            j += 1
        self.prefix, self.body, self.tail = leaves[:i], leaves[i:j], leaves[j:]
        fmt, rel = "<4s", 0
        for leaf in self.prefix:
            p = _pad(rel, leaf.size)
            fmt += f"{p}x{leaf.code}" if p else leaf.code
            rel += p + leaf.size
        self.prefix_size = rel
        self.prefix_struct = struct.Struct(fmt)
        self.prefix_names = [names.get(leaf.path, leaf.path) for leaf in self.prefix]
        keep = self.default_names
        self.prefix_default = [(i, n) for i, n in enumerate(self.prefix_names) if keep is None or n in keep]
        self.has_header = [leaf.path for leaf in self.prefix[:5]] == [
            "header.stamp.sec", "header.stamp.nanosec", "header.block_index", "header.start_deg", "header.n_deg"]
        self.names = [names.get(leaf.path, leaf.path) for leaf in self.body]
        self.widths = [int(widths.get(leaf.path, 1)) for leaf in self.body]
        self.dtypes = tuple(np.dtype(leaf.dtype) for leaf in self.body)
        self.tail_plan = Plan(msg_cls, self.tail) if self.tail else None
        self.tail_names = {leaf.path: names.get(leaf.path, leaf.path) for leaf in self.tail}
        self._layouts: dict = {}
        self._recent: list = []

    # ---- layouts -------------------------------------------------------------------------------------
    def layout(self, counts: tuple) -> _Layout:
        lay = self._layouts.get(counts)
        if lay is None:
            if len(self._layouts) >= _MAX_LAYOUTS:
                self._layouts.clear()
            lay = self._layouts[counts] = _Layout(self, counts)
        return lay

    def _walk_counts(self, raw) -> tuple:
        rel, counts = self.prefix_size, []
        for leaf in self.body:
            rel += _pad(rel, 4)
            n = _U32.unpack_from(raw, ORIGIN + rel)[0]
            rel += 4
            if n:
                rel += _pad(rel, leaf.size) + n * leaf.size
            counts.append(n)
        return tuple(counts)

    def match(self, raw) -> _Layout:
        """The layout of ``raw`` (verified: every length word at its predicted place)."""
        if raw[0] != 0 or raw[1] != 1:
            raise ValueError(f"encapsulation {bytes(raw[:4]).hex()}: expected CDR little endian (0001)")
        recent = self._recent
        for i, lay in enumerate(recent):
            try:
                if lay.check.unpack_from(raw) == lay.counts:
                    break
            except struct.error:
                pass
        else:
            try:
                counts = self._walk_counts(raw)
            except struct.error as e:
                raise ValueError(f"{self.msg_cls.__name__}: truncated message ({len(raw)} bytes): {e}") from None
            lay = self.layout(counts)
            recent.insert(0, lay)
            del recent[4:]
            i = 0
        if i:  # most recently used first (a swap: harmless if two executor threads race here)
            recent[0], recent[i] = lay, recent[0]
        if len(raw) < ORIGIN + lay.end:
            raise ValueError(f"{self.msg_cls.__name__}: {len(raw)} bytes, the sequences need {ORIGIN + lay.end}")
        return lay

    # ---- encode --------------------------------------------------------------------------------------
    def encode_arrays(self, prefix_values: tuple, arrays, tail_obj=None) -> bytes:
        """Wire bytes from the prefix scalars (in plan order) and the body arrays (in plan order); the tail
        (if any) is read from ``tail_obj`` by attribute (paths renamed by ``names``)."""
        try:
            same = tuple(map(_DTYPE, arrays)) == self.dtypes
        except AttributeError:  # not numpy arrays (lists, array.array ...)
            same = False
        if not same:  # cast like convert (int64 -> int32 ...); None (a field left unset) -> empty
            arrays = [np.zeros(0, dt) if a is None else np.ascontiguousarray(a, dtype=dt)
                      for a, dt in zip(arrays, self.dtypes)]
        lay = self._layouts.get(tuple(map(_SIZE, arrays))) or self.layout(tuple(map(_SIZE, arrays)))
        parts = lay.template.copy()
        parts[0] = self.prefix_struct.pack(ENCAPSULATION, *prefix_values)
        parts[2:-1:2] = arrays
        if self.tail:
            skip = lay.end % 8  # stand-in for the body: only the alignment phase matters
            buf = bytearray(ORIGIN + skip)
            names = self.tail_names
            _write(buf, self.tail_plan, tail_obj, get=lambda o, p: _getpath(o, names[p]))
            del buf[:ORIGIN + skip]
            buf += bytes(_pad(ORIGIN + lay.end + len(buf), 4))
            parts[-1] = bytes(buf)
        try:
            return b"".join(parts)
        except TypeError:  # an array that is not C-contiguous does not export a simple buffer
            parts[2:-1:2] = [np.ascontiguousarray(a) for a in arrays]
            return b"".join(parts)

    # ---- decode --------------------------------------------------------------------------------------
    def decode_prefix(self, raw) -> dict:
        return dict(zip(self.prefix_names, self.prefix_struct.unpack_from(raw)[1:]))

    def decode_tail(self, raw, lay: _Layout) -> dict:
        out: dict = {}
        if self.tail:
            _read(self.tail_plan, raw, lay.end, out)
        keep = self.default_names
        return {self.tail_names[k]: v for k, v in out.items() if keep is None or self.tail_names[k] in keep}

    def decode_fields(self, raw, names=None, out: dict | None = None) -> dict:
        """{name: value} of the body arrays ``names`` (all when None), plus prefix scalars and tail items
        asked for by name; arrays are views on ``raw``."""
        out = {} if out is None else out
        lay = self.match(raw)
        if names is None:
            lay.fill(raw, out)
            if self.prefix_default:
                vals = self.prefix_struct.unpack_from(raw)
                for i, n in self.prefix_default:
                    out[n] = vals[i + 1]
            if self.tail:
                out.update(self.decode_tail(raw, lay))
            return out
        index = lay.index
        views = lay.make_views(raw)
        pre = tail = False
        for name in names:
            item = index.get(name)
            if item is None:
                if name in self.prefix_names:
                    pre = True
                elif name in self.tail_names.values():
                    tail = True
                else:
                    raise KeyError(f"{self.msg_cls.__name__} has no field {name!r}")
                continue
            a = views[item[0]][item[1]]
            out[name] = a if item[2] is None else a.reshape(item[2])
        if pre:
            out.update((k, v) for k, v in self.decode_prefix(raw).items() if k in names)
        if tail:
            out.update((k, v) for k, v in self.decode_tail_all(raw, lay).items() if k in names)
        return out

    def decode_tail_all(self, raw, lay: _Layout) -> dict:
        out: dict = {}
        _read(self.tail_plan, raw, lay.end, out)
        return {self.tail_names[k]: v for k, v in out.items()}


def aligned_copy(raw) -> np.ndarray:
    """A private, writable copy of wire bytes ``raw`` placed so that the CDR origin (byte 4) is 8-byte
    aligned: views of it are aligned, writable arrays (as numpy and numba expect). Returned as a uint8
    array, usable wherever the codec takes raw bytes."""
    n = len(raw)
    buf = np.empty((n + 11) // 8, np.float64).view(np.uint8)  # numpy allocates 8-byte aligned (>= 16)
    out = buf[4:4 + n]
    out[:] = np.frombuffer(raw, np.uint8)
    return out


# ---------------------------------------------------------------------------------------------------------
# Records
# ---------------------------------------------------------------------------------------------------------
def _record_item_type(msg_cls):
    from sim_core import records

    return getattr(records, msg_cls.__name__, None)


class _Part:
    """One message of a record codec: which record fields it carries and where."""

    def __init__(self, msg_cls, mapping: dict, widths: dict, item_types: dict) -> None:
        self.codec = MessageCodec(msg_cls, names=mapping, widths=widths, only_named=True)
        c = self.codec
        # encode sources for body arrays: record field (name in mapping) or extra (keyword / empty)
        self.body_from_record = [leaf.path in mapping for leaf in c.body]
        self.all_from_record = all(self.body_from_record)
        record_body = [mapping[leaf.path] for leaf in c.body if leaf.path in mapping]
        g = operator.attrgetter(*record_body) if record_body else (lambda r: ())
        self.get_body = (lambda r: (g(r),)) if len(record_body) == 1 else g
        self.extra_keys = [(leaf.path, leaf.path.replace(".", "_"), np.zeros(0, leaf.dtype))
                           for leaf in c.body if leaf.path not in mapping]
        start = 5 if c.has_header else 0
        self.prefix_sources = [(leaf.path, c.prefix_names[k], np.dtype(leaf.dtype).type(0).item())
                               for k, leaf in enumerate(c.prefix[start:], start)]
        self.item_types = {}
        for leaf in c.tail:
            if leaf.kind == "msgseq" and leaf.path in mapping:
                t = item_types.get(mapping[leaf.path], _record_item_type(leaf.plan.msg_cls))
                self.item_types[mapping[leaf.path]] = t

    def encode(self, record, header: Header | None, kw: dict) -> bytes:
        c = self.codec
        pre = (header.sec, header.nanosec, header.block_index, header.start_deg, header.n_deg) \
            if c.has_header else ()
        if self.prefix_sources:
            vals = []
            for path, name, default in self.prefix_sources:
                v = kw.get(name, kw.get(path, None))
                if v is None:
                    v = getattr(record, name, default)
                    v = default if v is None or isinstance(v, np.ndarray) else v
                vals.append(v)
            pre = pre + tuple(vals)
        arrays = self.get_body(record)
        if not self.all_from_record:
            it, extras, arrays = iter(arrays), iter(self.extra_keys), []
            for from_record in self.body_from_record:
                if from_record:
                    arrays.append(next(it))
                else:
                    path, alias, empty = next(extras)
                    v = kw.get(path, kw.get(alias, empty))
                    arrays.append(np.ascontiguousarray(v, dtype=empty.dtype).reshape(-1))
        return c.encode_arrays(pre, arrays, record)

    def decode(self, raw, want, out: dict) -> None:
        self.codec.decode_fields(raw, want, out)
        for name, t in self.item_types.items():
            items = out.get(name)
            if items is not None and t is not None:
                out[name] = [t(**d) for d in items]


class RecordCodec:
    """Record ``record_cls`` <-> the wire bytes of ``msg_classes`` (in that order), mapped like convert.py.

    ``encode(record, header, **extra) -> bytes`` (a tuple of bytes, one per message, when the record spans
    several messages) gives exactly the DDS bytes of the message(s) convert.record_to_msgs would fill,
    with ``header`` (a ``Header``) in every message. Message scalars that are not in the header
    (CylinderState.cylinder) and message sequences that no record field carries (BrakeState.load_pct)
    come from ``extra`` (by field name, dotted path, or path with '_' for '.'), else from the record
    attribute of the same name, else 0 / empty.

    ``decode(*raws, fields=None, copy=True, **scalars) -> record``: ``raws`` in ``msg_classes``
    order (None or left out: that message's fields are None); only ``fields`` (record field names) are
    read, the others are None (like convert.msgs_to_record(..., partial=True)); ``scalars`` override /
    fill record fields (message scalars such as ``cylinder`` are decoded). Arrays are views of one
    aligned private copy of each payload (``copy=True``) or zero-copy read-only views on ``raws``
    (``copy=False``), see the module doc."""

    def __init__(self, record_cls, *msg_classes, item_types: dict | None = None) -> None:
        if not msg_classes:
            raise ValueError("RecordCodec needs at least one message class")
        self.record_cls = record_cls
        self.msg_classes = msg_classes
        self.fields = [f.name for f in dataclasses.fields(record_cls)]
        plans = [compile_plan(m) for m in msg_classes]
        top = [{name for name in m.get_fields_and_field_types()} for m in msg_classes]
        mappings: list[dict] = [{} for _ in msg_classes]
        widths: list[dict] = [{} for _ in msg_classes]
        self.field_part: dict[str, int] = {}
        for f in dataclasses.fields(record_cls):
            for k, plan in enumerate(plans):
                paths = {leaf.path: leaf for leaf in plan.leaves}
                prefix, _, rest = f.name.partition("_")
                if f.name in paths and f.name in top[k]:
                    path = f.name
                elif rest and prefix in top[k] and f"{prefix}.{rest}" in paths:
                    path = f"{prefix}.{rest}"
                else:
                    continue
                mappings[k][path] = f.name
                shape = f.metadata.get("shape")
                if shape:
                    widths[k][path] = math.prod(shape)
                self.field_part[f.name] = k
                break
            else:
                if f.type in ("np.ndarray", np.ndarray):
                    raise KeyError(f"record field {record_cls.__name__}.{f.name} has no message field")
        self.parts = [_Part(m, mappings[k], widths[k], item_types or {}) for k, m in enumerate(msg_classes)]
        self._extra_names = set()
        for p in self.parts:
            self._extra_names.update(n for path, n, _ in p.prefix_sources)
            self._extra_names.update(path for path, _, _ in p.prefix_sources)
            for path, alias, _ in p.extra_keys:
                self._extra_names.update((path, alias))
        self._nones = dict.fromkeys(self.fields)
        self._plain = not hasattr(record_cls, "__post_init__") and not hasattr(record_cls, "__slots__") \
            and not record_cls.__dataclass_params__.frozen
        self._wants: dict = {}

    # ---- encode --------------------------------------------------------------------------------------
    def encode(self, record, header: Header | None = None, **extra):
        header = header or Header(0, 0, 0)
        if extra and not self._extra_names.issuperset(extra):
            unknown = sorted(set(extra) - self._extra_names)
            raise TypeError(f"{self.record_cls.__name__} encode: no message field {unknown} outside the record"
                            f" (known: {sorted(self._extra_names)})")
        if len(self.parts) == 1:
            return self.parts[0].encode(record, header, extra)
        return tuple(p.encode(record, header, extra) for p in self.parts)

    # ---- decode --------------------------------------------------------------------------------------
    def _want(self, fields) -> list:
        key = (fields,) if isinstance(fields, str) else tuple(fields)
        want = self._wants.get(key)
        if want is None:
            want = [[] for _ in self.parts]
            for name in key:
                k = self.field_part.get(name)
                if k is None:
                    raise KeyError(f"{self.record_cls.__name__}.{name} is carried by no message of this codec")
                want[k].append(name)
            self._wants[key] = want
        return want

    def decode_dict(self, *raws, fields=None, copy: bool = True) -> dict:
        """The record fields read from ``raws`` as a dict (only those asked for / carried)."""
        out: dict = {}
        want = [None] * len(self.parts) if fields is None else self._want(fields)
        for part, raw, w in zip(self.parts, raws, want):
            if raw is None or (w is not None and not w):
                continue
            part.decode(aligned_copy(raw) if copy else raw, w, out)
        return out

    def decode(self, *raws, fields=None, copy: bool = True, **scalars):
        d = self._nones.copy()
        want = [None] * len(self.parts) if fields is None else self._want(fields)
        for part, raw, w in zip(self.parts, raws, want):
            if raw is None or (w is not None and not w):
                continue
            part.decode(aligned_copy(raw) if copy else raw, w, d)
        if scalars:
            d.update(scalars)
        if self._plain:  # a plain dataclass: its __init__ would only assign these attributes
            obj = object.__new__(self.record_cls)
            obj.__dict__ = d
            return obj
        return self.record_cls(**d)

    @staticmethod
    def header(raw) -> Header:
        return read_header(raw)


@lru_cache(maxsize=None)
def block_codec(record_cls, *msg_classes) -> RecordCodec:
    """A shared RecordCodec per (record class, message classes)."""
    return RecordCodec(record_cls, *msg_classes)
