"""Channel map (``config/labdata/*.yaml``): which lab channel is which bench channel, in what unit.

    channels:
      <lab channel>:
        bench: speed_rpm          # a bench channel: a /daq/time name, cyl<i>_main_p / cyl<i>_pre_p,
                                  # cyl<i>_intake_p / cyl<i>_exhaust_p (port pressures, crank angle),
                                  # or <topic>/<field> of a scalar topic; or give cylinder + chamber
        cylinder: 1               # (pressure) 1..6, with chamber: main | pre
        unit: rpm                 # the lab channel's unit (pint); must agree with the file's own unit
        gain: 1.0                 # physical = gain * recorded + offset, in ``unit`` (optional)
        offset: 0.0
        delay_s: 0.0              # sensor delay: a sample stamped t measured the quantity at t - delay_s
    crank:                        # crank-angle channels (optional)
      tdc_deg: 0.0                # lab crank angle of the firing TDC of the channel's cylinder
      cycle_offset: null          # bench cycle = lab cycle + cycle_offset (null: first cycles matched)
      tdc_fit: true               # fit a TDC offset per channel (shape match on tdc_fit_window_deg)
      tdc_fit_window_deg: [-60.0, 60.0]   # around firing TDC
      tdc_fit_max_deg: 5.0
    time:                         # time alignment (optional)
      align: xcorr                # xcorr | trigger | none
      channel: n_eng              # lab channel used for it
      max_shift_s: 0.5
      trigger_level: 200.0        # (trigger) level in the bench unit; first upward crossing in both
    windows:                      # steady windows [bench time, s] whose means are compared (optional)
      - {name: before_ramp, start_s: 2.75, end_s: 2.85}

Refused (LabDataError -> exit 2), always naming the channel: a map channel missing from the lab file, an
unknown bench channel, a unit pint does not know, a missing unit (neither file nor map), a map unit that
differs from the file's own unit (``bar`` for a column the file labels ``kPa``), a unit that cannot be
converted to the bench channel's unit.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bench_labdata import units
from bench_labdata.channels import CrankChannel, Measurement, TimeChannel
from bench_labdata.errors import LabDataError
from sim_core.config import read_yaml
from sim_core.measures.daq_channels import CRANK_NAMES, TIME_NAMES, TIME_UNITS

# crank-angle channels: the DAQ's chamber pressures and each cylinder's intake and exhaust port pressure on
# its crank angle (for the gas-exchange analysis of `bench analyse-pressure`)
BENCH_UNITS = {**dict(zip(TIME_NAMES, TIME_UNITS)), **{n: "bar" for n in CRANK_NAMES}}
CHANNEL_KEYS = {"bench", "cylinder", "chamber", "unit", "gain", "offset", "delay_s", "comment"}
CRANK_KEYS = {"tdc_deg", "cycle_offset", "tdc_fit", "tdc_fit_window_deg", "tdc_fit_max_deg"}
TIME_KEYS = {"align", "channel", "max_shift_s", "trigger_level"}


@dataclass(frozen=True)
class ChannelSpec:
    lab: str
    bench: str
    unit: str | None = None
    gain: float = 1.0
    offset: float = 0.0
    delay_s: float = 0.0


@dataclass(frozen=True)
class CrankSpec:
    tdc_deg: float = 0.0
    cycle_offset: int | None = None
    tdc_fit: bool = True
    tdc_fit_window_deg: tuple = (-60.0, 60.0)
    tdc_fit_max_deg: float = 5.0


@dataclass(frozen=True)
class TimeSpec:
    align: str = "none"
    channel: str | None = None
    max_shift_s: float = 0.5
    trigger_level: float | None = None


@dataclass(frozen=True)
class Window:
    name: str
    start_s: float
    end_s: float


@dataclass(frozen=True)
class ChannelMap:
    path: str
    channels: tuple = ()
    crank: CrankSpec = CrankSpec()
    time: TimeSpec = TimeSpec()
    windows: tuple = ()
    extra: dict = field(default_factory=dict)

    def spec(self, lab: str) -> ChannelSpec:
        return next(c for c in self.channels if c.lab == lab)


def _num(v, where: str, kind=float):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise LabDataError(f"{where} = {v!r}: must be a number")
    return kind(v)


def _keys(d, allowed: set, where: str) -> dict:
    if not isinstance(d, dict):
        raise LabDataError(f"{where}: must be a mapping, got {type(d).__name__}")
    bad = sorted(set(d) - allowed)
    if bad:
        raise LabDataError(f"{where}.{bad[0]}: unknown key (known: {', '.join(sorted(allowed))})")
    return d


def _bench_name(lab: str, d: dict, where: str) -> str:
    if "cylinder" in d or "chamber" in d:
        cyl, chamber = d.get("cylinder"), d.get("chamber", "main")
        if cyl not in range(1, 7) or isinstance(cyl, bool):
            raise LabDataError(f"{where}.cylinder = {cyl!r}: must be 1..6")
        if chamber not in ("main", "pre"):
            raise LabDataError(f"{where}.chamber = {chamber!r}: must be main or pre")
        name = f"cyl{cyl}_{chamber}_p"
        if "bench" in d and d["bench"] != name:
            raise LabDataError(f"{where}.bench = {d['bench']!r}: contradicts cylinder/chamber ({name})")
        return name
    name = d.get("bench")
    if not isinstance(name, str) or not name:
        raise LabDataError(f"{where}.bench: missing (a bench channel such as speed_rpm, or cylinder + chamber)")
    if name not in BENCH_UNITS and "/" not in name:
        raise LabDataError(f"{where}.bench = {name!r}: unknown bench channel (known: {', '.join(sorted(BENCH_UNITS))},"
                           f" or <topic>/<field>)")
    return name


def load_map(path: str | Path) -> ChannelMap:
    path = Path(path)
    data = _keys(read_yaml(path), {"channels", "crank", "time", "windows", "description"}, str(path))
    chans = data.get("channels")
    if not isinstance(chans, dict) or not chans:
        raise LabDataError(f"{path}: channels: missing or empty")
    specs = []
    for lab, d in chans.items():
        where = f"{path}: channels.{lab}"
        d = _keys(d or {}, CHANNEL_KEYS, where)
        unit = d.get("unit")
        if unit is not None:
            units.parse(str(unit), f"{where}.unit")
        specs.append(ChannelSpec(str(lab), _bench_name(str(lab), d, where), None if unit is None else str(unit),
                                 _num(d.get("gain", 1.0), f"{where}.gain"), _num(d.get("offset", 0.0), f"{where}.offset"),
                                 _num(d.get("delay_s", 0.0), f"{where}.delay_s")))
    benches = [s.bench for s in specs]
    dup = sorted({b for b in benches if benches.count(b) > 1})
    if dup:
        raise LabDataError(f"{path}: bench channel {dup[0]!r} is mapped from more than one lab channel")
    c = _keys(data.get("crank") or {}, CRANK_KEYS, f"{path}: crank")
    win = c.get("tdc_fit_window_deg", (-60.0, 60.0))
    if not (isinstance(win, (list, tuple)) and len(win) == 2 and win[0] < win[1]):
        raise LabDataError(f"{path}: crank.tdc_fit_window_deg = {win!r}: must be [start, end] with start < end")
    co = c.get("cycle_offset")
    crank = CrankSpec(_num(c.get("tdc_deg", 0.0), f"{path}: crank.tdc_deg"),
                      None if co is None else _num(co, f"{path}: crank.cycle_offset", int),
                      bool(c.get("tdc_fit", True)), (float(win[0]), float(win[1])),
                      _num(c.get("tdc_fit_max_deg", 5.0), f"{path}: crank.tdc_fit_max_deg"))
    t = _keys(data.get("time") or {}, TIME_KEYS, f"{path}: time")
    align = t.get("align", "none")
    if align not in ("xcorr", "trigger", "none"):
        raise LabDataError(f"{path}: time.align = {align!r}: must be xcorr, trigger or none")
    ch = t.get("channel")
    if align != "none" and ch not in chans:
        raise LabDataError(f"{path}: time.channel = {ch!r}: must be one of the mapped lab channels")
    if align == "trigger" and t.get("trigger_level") is None:
        raise LabDataError(f"{path}: time.trigger_level: needed for align: trigger")
    tl = t.get("trigger_level")
    time = TimeSpec(align, ch, _num(t.get("max_shift_s", 0.5), f"{path}: time.max_shift_s"),
                    None if tl is None else _num(tl, f"{path}: time.trigger_level"))
    windows = []
    for k, w in enumerate(data.get("windows") or []):
        w = _keys(w, {"name", "start_s", "end_s"}, f"{path}: windows[{k}]")
        s, e = _num(w.get("start_s"), f"{path}: windows[{k}].start_s"), _num(w.get("end_s"), f"{path}: windows[{k}].end_s")
        if not e > s:
            raise LabDataError(f"{path}: windows[{k}]: end_s = {e!r} must be > start_s = {s!r}")
        windows.append(Window(str(w.get("name", f"window_{k}")), s, e))
    return ChannelMap(str(path), tuple(specs), crank, time, tuple(windows))


def apply_map(cmap: ChannelMap, lab: Measurement, bench: Measurement | None = None) -> Measurement:
    """The lab measurement under bench names and in bench units (gain, offset, delay and TDC reference
    applied). ``bench`` (when given) supplies the units of ``<topic>/<field>`` channels."""
    out = Measurement(lab.source)
    for s in cmap.channels:
        where = f"channel {s.lab!r} (-> {s.bench}) of {lab.source}"
        ch = lab.time.get(s.lab) or lab.crank.get(s.lab)
        if ch is None:
            raise LabDataError(f"{where}: not in the lab file (it has {', '.join(lab.names())})")
        file_unit, unit = ch.unit, s.unit
        if unit is None and file_unit is None:
            raise LabDataError(f"{where}: no unit (neither the file nor the map {cmap.path} gives one)")
        if unit is not None and file_unit is not None and not units.same_unit(unit, file_unit, where):
            raise LabDataError(f"{where}: the map {cmap.path} says unit {unit!r}, the file says {file_unit!r}")
        unit = unit or file_unit
        target = BENCH_UNITS.get(s.bench)
        if target is None and bench is not None and s.bench in bench.time:
            target = bench.time[s.bench].unit
        if target is None:
            raise LabDataError(f"{where}: bench channel {s.bench!r} has no known unit")
        values = units.convert(s.gain * np.asarray(ch.values, dtype=float) + s.offset, unit, target, where)
        is_crank = s.bench in CRANK_NAMES
        if is_crank != isinstance(ch, CrankChannel):
            kind = "crank-angle" if is_crank else "time"
            raise LabDataError(f"{where}: bench channel {s.bench} is a {kind} channel, the lab channel is not")
        if isinstance(ch, TimeChannel):
            out.time[s.bench] = TimeChannel(s.bench, target, ch.time_s - s.delay_s, values, ch.comment)
        else:
            phi = ch.crank_deg - cmap.crank.tdc_deg + 180.0
            cycle = ch.cycle + np.floor(phi / 720.0).astype(np.int64)
            out.crank[s.bench] = CrankChannel(s.bench, target, cycle, phi - 720.0 * np.floor(phi / 720.0), values,
                                              ch.comment)
    return out


