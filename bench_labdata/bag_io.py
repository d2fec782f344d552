"""Bags (rosbag2 layout or a bare .mcap, the bench's or any with standard messages) as rasters of channels,
decoded with rosbags and the ROS-free bench type store (bench_bag.typestore); no rclpy.

A *raster* is one topic's samples on one axis:

* ``angle``: a block topic (a ``header`` BlockHeader and per-degree arrays): axis = engine crank angle
  [deg], never wrapped, one sample per degree; a K x n array field becomes n channels ``field[j]``;
* ``time``: every other topic: numeric scalar fields (nested ones as ``a.b``), one sample per message,
  axis = the log time [s] (under sim time the message's own stamp, docs/bags.md);
* ``/daq/time`` and ``/daq/crank`` are unpacked into their named channels (``speed_rpm``, ``cyl1_main_p``).

Channel units come from the message (/daq/*) or from the ``[unit]`` of the .msg field comment.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bench_bag.typestore import field_units, typestore
from bench_labdata.channels import CrankChannel, Measurement, TimeChannel
from bench_labdata.errors import LabDataError

DAQ_TIME, DAQ_CRANK = "/daq/time", "/daq/crank"
UNIT_ALIASES = {"degCA": "deg"}
SKIP = {"header", "stamp"}


@dataclass
class Raster:
    """One topic's channels on a common axis (``kind`` = ``time`` [s] or ``angle`` [deg])."""

    topic: str
    kind: str
    axis: list = field(default_factory=list)
    channels: dict = field(default_factory=dict)   # name -> list of arrays (one per message)
    units: dict = field(default_factory=dict)

    def arrays(self) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        axis = np.concatenate(self.axis) if self.axis else np.zeros(0)
        return axis, {k: np.concatenate(v) for k, v in self.channels.items()}


def _fields(msg) -> list[str]:
    return list(getattr(msg, "__dataclass_fields__", {}))


def _flatten(msg, prefix=""):
    """(dotted name, value) of every numeric scalar or numeric array field, recursively."""
    for name in _fields(msg):
        if name.startswith("__"):
            continue
        v = getattr(msg, name)
        key = f"{prefix}{name}"
        if isinstance(v, np.ndarray):
            if v.dtype.kind in "fiub":
                yield key, v
        elif isinstance(v, (bool, int, float)) and not isinstance(v, bool):
            yield key, v
        elif _fields(v) and name not in SKIP:
            yield from _flatten(v, key + ".")


def _stamp_s(msg) -> float | None:
    st = getattr(msg, "stamp", None) or getattr(getattr(msg, "header", None), "stamp", None)
    if st is None or not hasattr(st, "sec"):
        return None
    return st.sec + st.nanosec * 1e-9


def _unit(units: dict, key: str) -> str:
    u = units.get(key, "")
    return UNIT_ALIASES.get(u, u)


def read_rasters(bag: str | Path, topics=None, require: bool = True) -> dict[str, Raster]:
    """Every (or the ``topics``) topic of ``bag`` as rasters, in log-time order; a missing one of ``topics``
    is refused when ``require``."""
    from rosbags.highlevel import AnyReader

    path = Path(bag)
    if not path.exists():
        raise LabDataError(f"bag {str(path)!r}: no such file or folder")
    out: dict[str, Raster] = {}
    try:
        reader_cm = AnyReader([path], default_typestore=typestore())
        reader = reader_cm.__enter__()
    except Exception as exc:
        raise LabDataError(f"bag {path}: cannot be opened ({exc})") from None
    try:
        conns = [c for c in reader.connections if topics is None or c.topic in topics]
        if topics is not None and require:
            missing = sorted(set(topics) - {c.topic for c in conns})
            if missing:
                raise LabDataError(f"bag {path}: no topic {', '.join(missing)} (has {', '.join(sorted({c.topic for c in reader.connections}))})")
        for conn, log_ns, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            _add(out, conn.topic, conn.msgtype, msg, log_ns * 1e-9)
    except LabDataError:
        raise
    except Exception as exc:
        raise LabDataError(f"bag {path}: cannot be read ({exc.__class__.__name__}: {exc}); a bag whose writer "
                           f"was killed needs `bench recover` first") from None
    finally:
        reader_cm.__exit__(None, None, None)
    return out


# the DAQ channel messages: (topic, type suffix) -> (raster kind, axis field)
_DAQ_RASTERS = {(DAQ_TIME, "/DaqTimeChannels"): ("time", "time_s"),
                (DAQ_CRANK, "/DaqCrankChannels"): ("angle", "crank_angle_deg")}


def _add(out: dict, topic: str, msgtype: str, msg, log_s: float) -> None:
    for (daq_topic, suffix), (kind, axis_field) in _DAQ_RASTERS.items():
        if topic == daq_topic or msgtype.endswith(suffix):
            r = out.setdefault(topic, Raster(topic, kind))
            axis = np.asarray(getattr(msg, axis_field), dtype=float)
            r.axis.append(axis)
            vals = np.asarray(msg.values, dtype=float).reshape(len(msg.names), len(axis))
            for name, unit, v in zip(msg.names, msg.units, vals):
                r.channels.setdefault(name, []).append(v)
                r.units[name] = unit
            return
    header = getattr(msg, "header", None)
    units = field_units(msgtype)
    if header is not None and hasattr(header, "n_deg") and hasattr(header, "start_deg"):
        k = int(header.n_deg)
        if k == 0:
            return                                   # the initial-state block holds one sample at start_deg
        r = out.setdefault(topic, Raster(topic, "angle"))
        r.axis.append(np.arange(header.start_deg + 1, header.start_deg + k + 1, dtype=float))
        for key, v in _flatten(msg):
            if key.startswith("header.") or not isinstance(v, np.ndarray) or v.size % k:
                continue
            cols = np.asarray(v, dtype=float).reshape(k, -1)
            for j in range(cols.shape[1]):
                name = key if cols.shape[1] == 1 else f"{key}[{j}]"
                r.channels.setdefault(name, []).append(cols[:, j].copy())
                r.units[name] = _unit(units, key)
        return
    r = out.setdefault(topic, Raster(topic, "time"))
    stamp = _stamp_s(msg)
    r.axis.append(np.array([stamp if stamp is not None else log_s]))
    for key, v in _flatten(msg):
        if isinstance(v, np.ndarray):
            for j, x in enumerate(np.asarray(v, dtype=float).reshape(-1)):
                name = f"{key}[{j}]"
                r.channels.setdefault(name, []).append(np.array([x]))
                r.units[name] = _unit(units, key)
        else:
            r.channels.setdefault(key, []).append(np.array([float(v)]))
            r.units[key] = _unit(units, key)


def _complete(r: Raster) -> Raster:
    """Drop channels missing from some messages (a variable-length array) so every channel fits the axis."""
    n = sum(len(a) for a in r.axis)
    r.channels = {k: v for k, v in r.channels.items() if sum(len(a) for a in v) == n}
    return r


def cylinder_angle(engine_deg: np.ndarray, cylinder: int) -> tuple[np.ndarray, np.ndarray]:
    """(cycle, phi) of ``cylinder`` at engine angles: phi = (theta - offset) mod 720 (sim_core.records)."""
    from sim_core.records import cylinder_offset_deg

    rel = np.asarray(engine_deg, dtype=float) - cylinder_offset_deg(cylinder)
    cycle = np.floor(rel / 720.0).astype(np.int64)
    return cycle, rel - 720.0 * cycle


def read_bag(bag: str | Path, topics=None) -> Measurement:
    """The bench channels of a bag: /daq/time channels by name, /daq/crank pressures per cylinder on the
    cylinder angle; scalar topics as ``<topic>/<field>`` time channels. ``topics``: read only these (those
    missing from the bag are skipped)."""
    rasters = {k: _complete(r) for k, r in read_rasters(bag, topics, require=False).items()}
    out = Measurement(str(bag))
    for topic, r in rasters.items():
        axis, chans = r.arrays()
        if topic == DAQ_CRANK:
            for name, v in chans.items():
                cyl = int(name[3]) if name.startswith("cyl") and name[3].isdigit() else None
                if cyl is None:
                    continue
                cycle, phi = cylinder_angle(axis, cyl)
                out.crank[name] = CrankChannel(name, r.units[name], cycle, phi, v)
        elif topic == DAQ_TIME:
            for name, v in chans.items():
                out.time[name] = TimeChannel(name, r.units[name], axis, v)
        elif r.kind == "time":
            for name, v in chans.items():
                out.time[f"{topic}/{name}"] = TimeChannel(f"{topic}/{name}", r.units[name], axis, v)
    if not out.time and not out.crank:
        raise LabDataError(f"bag {bag}: no channels found (no /daq/time, /daq/crank or scalar topics)")
    return out


def group_by_topic(rasters: dict[str, Raster]) -> dict[str, Raster]:
    return {k: _complete(r) for k, r in rasters.items()}


