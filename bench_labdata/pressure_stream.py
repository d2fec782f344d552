"""Pressure analysis of a DAQ stream: the per-cycle analysis of ``bench analyse-pressure``
(bench_labdata.heat_release.analyse_cycle) fed message by message, as the analyser node's ``pressure`` mode
receives /daq/crank and /daq/time (live, or from a replayed lab bag).

The stream is the DAQ node's contract (docs/daq.md): crank-angle channels on the *engine* crank angle, time
channels on sim time. Channels are taken by their bench names (``cyl<i>_main_p``, ``cyl<i>_pre_p``, the port
pressures ``cyl<i>_intake_p``, ``cyl<i>_exhaust_p``; ``speed_rpm``, ``air_flow_kg_s``, ``exhaust_manifold_t_k``,
``intake_manifold_t_k``) and converted to the bench units by pint; a
channel map (config/labdata/*.yaml) renames lab channels and applies their unit, gain and offset first (its
crank-angle reference and time alignment are not used: the stream is already on the engine's axes).

A cylinder's cycle (phi = engine angle − the cylinder's offset, 0 = BDC before compression, as
bench_labdata.bag_io.cylinder_angle) is analysed when it has at least ``FULL_CYCLE`` of its 720 one-degree
samples (the file analysis's rule), once a sample of a later cycle has arrived and the time channels have
reached its end, or at ``finish``. Its conditions are given (speed, trapped mass) or the means of the time
channels over the cycle's own sim-time window (the stamps of its first and last DAQ block); so the result
depends on the data only, never on how the two topics' messages interleave on arrival. (The file analysis
takes the means of the whole record: the same in steady running.) With the cylinder's port pressures the
trapped mass comes from the gas exchange (bench_labdata.gas_exchange), from EVO of the cycle before (its
samples are kept for that) or, for the first cycle, from the cycle's own exhaust and intake strokes, as the
file analysis does when the cycle before is not complete.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from bench_labdata import pressure, units
from bench_labdata.align import FULL_CYCLE
from bench_labdata.bag_io import cylinder_angle
from bench_labdata.channel_map import BENCH_UNITS, ChannelMap
from bench_labdata.heat_release import Conditions, analyse_cycle_pair, gas_exchange_between, heat_params
from sim_core.measures.daq_channels import CRANK_NAMES

CONDITION_CHANNELS = ("speed_rpm", "air_flow_kg_s", "exhaust_manifold_t_k", "intake_manifold_t_k")
PORTS = ("intake", "exhaust")


@dataclass
class _Trace:
    """The samples of one crank-angle channel not yet analysed: cylinder cycle, phi, value and the sim time
    (stamp) of the DAQ block each came in."""

    cylinder: int
    parts: list = field(default_factory=list)

    def add(self, engine_deg: np.ndarray, values: np.ndarray, stamp_s: float) -> None:
        c, phi = cylinder_angle(engine_deg, self.cylinder)
        self.parts.append((c, phi, np.asarray(values, dtype=float), np.full(len(c), float(stamp_s))))

    def arrays(self):
        if not self.parts:
            return (np.zeros(0, np.int64),) + (np.zeros(0),) * 3
        return tuple(np.concatenate(x) for x in zip(*self.parts))

    def take(self, cycles) -> dict[int, tuple[np.ndarray, np.ndarray, float, float]]:
        """{cycle: (phi sorted, values, first stamp, last stamp)} of ``cycles``, removed from the trace."""
        c, phi, v, t = self.arrays()
        out = {}
        for k in cycles:
            sel = c == k
            if sel.any():
                order = np.argsort(phi[sel], kind="stable")
                out[int(k)] = (phi[sel][order], v[sel][order], float(t[sel].min()), float(t[sel].max()))
        keep = ~np.isin(c, list(cycles))
        self.parts = [(c[keep], phi[keep], v[keep], t[keep])]
        return out


class PressureStream:
    """Per-cycle heat release, MFB, imep and second-law terms of measured pressure arriving in blocks."""

    def __init__(self, speed_rpm: float | None = None, trapped_mass_mg: float | None = None, filter_deg: int = 0,
                 peg_bar: float | None = None, engine_file=None, channel_map: ChannelMap | None = None) -> None:
        self.speed_rpm, self.filter_deg, self.peg_bar = speed_rpm, int(filter_deg), peg_bar
        self.trapped_mass_kg = None if trapped_mass_mg is None else trapped_mass_mg * 1e-6
        self.geom, self.ht = pressure.geometry(engine_file), heat_params(engine_file)
        self.map = channel_map
        self._time: dict[str, list] = {n: [] for n in CONDITION_CHANNELS}   # name -> [(time_s, values)]
        self._time_reached_s = -np.inf
        self._traces: dict[str, _Trace] = {}
        self._last: dict[str, tuple[int, list]] = {}   # main channel -> (cycle, its traces with the ports')

    # --- input -------------------------------------------------------------------------------------
    def _bench(self, name: str, unit: str, values) -> tuple[str, np.ndarray]:
        """(bench name, values in the bench unit) of a stream channel."""
        values = np.asarray(values, dtype=float)
        spec = next((c for c in self.map.channels if c.lab == name), None) if self.map else None
        if spec is not None:
            unit = spec.unit or unit
            values, name = spec.gain * values + spec.offset, spec.bench
        target = BENCH_UNITS.get(name)
        if target is None or not unit:
            return name, values
        return name, units.convert(values, unit, target, f"DAQ channel {name!r}")

    def feed_time(self, names, unit_names, time_s, values: np.ndarray) -> list[dict]:
        """One /daq/time message (``values`` n_channels x n_samples at ``time_s``): the results of the cycles
        that were waiting for the time channels to reach their end."""
        time_s = np.asarray(time_s, dtype=float)
        for name, unit, v in zip(names, unit_names, np.asarray(values, dtype=float)):
            bench, v = self._bench(name, unit, v)
            if bench in self._time and v.size:
                self._time[bench].append((time_s, v))
        if time_s.size:
            self._time_reached_s = max(self._time_reached_s, float(time_s.max()))
        return self._analyse(last=False)

    def feed_crank(self, names, unit_names, engine_deg, values: np.ndarray, stamp_s: float) -> list[dict]:
        """One /daq/crank message (``values`` n_channels x n_samples on ``engine_deg``, its block's sim time
        ``stamp_s``): the results of the cycles it completes."""
        engine_deg = np.asarray(engine_deg, dtype=float)
        for name, unit, v in zip(names, unit_names, np.asarray(values, dtype=float)):
            bench, v = self._bench(name, unit, v)
            if bench in CRANK_NAMES:
                self._traces.setdefault(bench, _Trace(int(bench[3]))).add(engine_deg, v, stamp_s)
        return self._analyse(last=False)

    def finish(self) -> list[dict]:
        """The results of the cycles still held (the last one, when complete)."""
        return self._analyse(last=True)

    # --- analysis ----------------------------------------------------------------------------------
    def _mean(self, name: str, t0: float, t1: float) -> float | None:
        parts = [v[(t >= t0) & (t <= t1)] for t, v in self._time[name]]
        n = sum(p.size for p in parts)
        return float(sum(p.sum() for p in parts) / n) if n else None

    def conditions(self, t0: float = -np.inf, t1: float = np.inf) -> Conditions:
        """The conditions of a cycle spanning sim time [t0, t1]."""
        speed = self.speed_rpm if self.speed_rpm is not None else self._mean("speed_rpm", t0, t1)
        if speed is None:
            raise ValueError(f"pressure analysis: no engine speed for {t0:.4f}..{t1:.4f} s (no speed_rpm on "
                             f"/daq/time and no speed_rpm given)")
        return Conditions(speed, self.trapped_mass_kg, self._mean("air_flow_kg_s", t0, t1),
                          self._mean("exhaust_manifold_t_k", t0, t1), self.filter_deg, self.peg_bar,
                          self._mean("intake_manifold_t_k", t0, t1))

    def _ready(self, main: _Trace) -> list[int]:
        c, _phi, _v, t = main.arrays()
        if not c.size:
            return []
        done = [int(k) for k in np.unique(c) if k < c.max()]
        return [k for k in done if t[c == k].max() <= self._time_reached_s]

    def _analyse(self, last: bool) -> list[dict]:
        out = []
        for name in sorted(n for n in self._traces if n.endswith("_main_p")):
            main = self._traces[name]
            cycles = sorted(int(k) for k in np.unique(main.arrays()[0])) if last else self._ready(main)
            if not cycles:
                continue
            taken = main.take(cycles)
            pre, *ports = (self._take(name.replace("_main_", f"_{k}_"), cycles) for k in ("pre",) + PORTS)
            for c, (phi, p, t0, t1) in taken.items():
                if len(phi) < FULL_CYCLE * 720:
                    continue
                cond = self.conditions(t0, t1)
                row = analyse_cycle_pair(phi, p, pre.get(c), cond, self.geom, self.ht,
                                         self._gas_exchange(name, c, (phi, p), [k.get(c) for k in ports]))
                row.pop("_curves")
                out.append({"channel": name, "cylinder": main.cylinder, "cycle": c, "speed_rpm": cond.speed_rpm,
                            "stamp_s": t1, **row})
        self._trim()
        return out

    def _take(self, name: str, cycles) -> dict:
        """{cycle: (phi, values)} of the complete ``cycles`` of a channel's trace, removed from it."""
        trace = self._traces.get(name)
        taken = trace.take(cycles) if trace is not None else {}
        return {c: v[:2] for c, v in taken.items() if len(v[0]) >= FULL_CYCLE * 720}

    def _gas_exchange(self, name: str, c: int, main, ports):
        """The gas exchange before IVC of cycle ``c`` of a main channel when both its ports are complete in it
        (else None); the cycle's traces are kept for cycle c + 1's."""
        if None in ports:
            return None
        cycle = [main, *ports]
        last = self._last.get(name)
        self._last[name] = (c, cycle)
        return gas_exchange_between(last[1] if last is not None and last[0] == c - 1 else cycle, cycle, self.geom)

    def _trim(self) -> None:
        """Forget the time samples before the oldest crank sample still held."""
        held = [t.min() for tr in self._traces.values() for *_x, t in [tr.arrays()] if t.size]
        if held:
            oldest = min(held)
            for name, parts in self._time.items():
                self._time[name] = [(t, v) for t, v in parts if t.size and t.max() >= oldest]
