"""Fast block codec: sim_core block records <-> CDR bytes (see ``bench_wire.cdr`` for the wire form and the layers)."""
from __future__ import annotations

import dataclasses
import math
import operator
import struct

import numpy as np

from bench_wire.cdr import _U32, ENCAPSULATION, ORIGIN, Plan, _getpath, _pad, _read, _write, compile_plan
from bench_wire.header import Header, read_header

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
        pre = header.wire_values if c.has_header else ()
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

