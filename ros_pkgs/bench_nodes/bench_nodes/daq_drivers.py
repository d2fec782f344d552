"""DAQ driver interface: where real test-bed hardware plugs into the bench.

A driver is configured, started, read block by block, and stopped. The ``daq`` node publishes whatever
the driver returns on /daq/crank and /daq/time. Drivers shipped here:

* ``sim``: simulated sensors on the physical topics of the graph (sim_core.measures.daq_channels);
* ``replay``: time-based channels from a CSV file of recorded lab data (header ``time_s,<name>[unit],...``),
  released as the sim clock passes their time stamps;
* ``mdf``: the channel groups of an ASAM MDF4 file (asammdf): time groups released as the sim clock passes
  their stamps, angle groups (crank-angle master) as the engine turns, the file's first angle put at the
  engine angle of the first block the driver sees.

A real driver is a class with the same four methods, registered under the entry-point group
``virtual_bench.daq_drivers`` (``name = "package.module:Class"``); ``load_driver`` finds it by name.
"""
from __future__ import annotations

import csv
from importlib.metadata import entry_points
from pathlib import Path
from typing import Protocol

import numpy as np

from sim_core.measures import daq_channels
from sim_core.measures.daq_channels import Channels


class DaqDriver(Protocol):
    name: str

    def configure(self, params: dict) -> None: ...

    def start(self) -> None: ...

    def read(self, sim_time_s: float, physical: dict | None) -> list[tuple[str, Channels]]:
        """Channels available now: a list of ("crank" | "time", Channels)."""

    def stop(self) -> None: ...


class SimDriver:
    """Ideal simulated sensors on the physical block records of the graph."""

    name = "sim"

    def configure(self, params: dict) -> None:
        self._t_prev = float(params.get("start_time_s", 0.0))

    def start(self) -> None:
        pass

    def read(self, sim_time_s: float, physical: dict | None) -> list[tuple[str, Channels]]:
        if physical is None:
            return []
        shaft, pump, air, cyl = physical["shaft"], physical["pump"], physical["air"], physical["cylinders"]
        out = [("crank", daq_channels.crank_channels(shaft, cyl, air)),
               ("time", daq_channels.time_channels(shaft, pump, air, cyl, self._t_prev))]
        self._t_prev = float(shaft.time_s[-1])
        return out

    def stop(self) -> None:
        pass


class ReplayDriver:
    """Time-based lab data from a CSV file (first column time_s; other headers ``name[unit]``)."""

    name = "replay"

    def configure(self, params: dict) -> None:
        path = Path(params.get("file", ""))
        if not path.is_file():
            raise ValueError(f"daq driver replay: parameter file = {str(path)!r}: no such file")
        with path.open() as f:
            rows = list(csv.reader(f))
        header, data = rows[0], np.array(rows[1:], dtype=float)
        if not header or header[0] != "time_s":
            raise ValueError(f"daq driver replay: {path}: first column must be time_s, got {header[:1]}")
        self.names = tuple(h.split("[")[0] for h in header[1:])
        self.units = tuple(h.split("[")[1].rstrip("]") if "[" in h else "" for h in header[1:])
        self.time, self.values = data[:, 0], data[:, 1:].T
        self._next = 0

    def start(self) -> None:
        self._next = 0

    def read(self, sim_time_s: float, physical: dict | None) -> list[tuple[str, Channels]]:
        end = int(np.searchsorted(self.time, sim_time_s, side="right"))
        if end <= self._next:
            return []
        sl = slice(self._next, end)
        self._next = end
        return [("time", Channels(self.names, self.units, self.time[sl], self.values[:, sl]))]

    def stop(self) -> None:
        pass


class MdfDriver:
    """Lab data from an ASAM MDF4 file: every channel group, time or crank-angle raster (docs/daq.md)."""

    name = "mdf"

    def configure(self, params: dict) -> None:
        path = Path(params.get("file", ""))
        if not path.is_file():
            raise ValueError(f"daq driver mdf: parameter file = {str(path)!r}: no such file")
        if getattr(self, "_path", None) == path:
            return
        from asammdf import MDF

        try:
            mdf = MDF(str(path))
        except Exception as exc:
            raise ValueError(f"daq driver mdf: {path}: not a readable MDF4 file ({exc})") from None
        self.groups = []                 # (kind, names, units, axis, values n_ch x n)
        try:
            for gi, group in enumerate(mdf.groups):
                master = next((c for c in group.channels if c.channel_type in (2, 3)), None)
                sigs = [mdf.get(group=gi, index=ci) for ci, c in enumerate(group.channels) if c is not master]
                if not sigs:
                    continue
                kind = "crank" if master is not None and master.sync_type == 2 else "time"
                self.groups.append((kind, tuple(s.name for s in sigs), tuple(s.unit for s in sigs),
                                    np.asarray(sigs[0].timestamps, dtype=float),
                                    np.vstack([np.asarray(s.samples, dtype=float) for s in sigs])))
        finally:
            mdf.close()
        self._path = path
        self.start()

    def start(self) -> None:
        self._next = [0] * len(self.groups)
        self._theta0 = None

    def read(self, sim_time_s: float, physical: dict | None) -> list[tuple[str, Channels]]:
        theta = None
        if physical is not None:
            angles = physical["shaft"].crank_angle_deg
            if self._theta0 is None:
                self._theta0 = float(angles[0]) - 1.0       # the block's first sample ends its first degree
            theta = float(angles[-1])
        out = []
        for k, (kind, names, units, axis, values) in enumerate(self.groups):
            if kind == "time":
                end = int(np.searchsorted(axis, sim_time_s, side="right"))
                shifted = axis
            elif theta is None:
                continue
            else:
                shifted = axis - axis[0] + self._theta0
                end = int(np.searchsorted(shifted, theta, side="right"))
            if end > self._next[k]:
                sl = slice(self._next[k], end)
                out.append((kind, Channels(names, units, shifted[sl], values[:, sl])))
                self._next[k] = end
        return out

    def stop(self) -> None:
        pass


BUILTIN = {"sim": SimDriver, "replay": ReplayDriver, "mdf": MdfDriver}


def load_driver(name: str) -> DaqDriver:
    if name in BUILTIN:
        return BUILTIN[name]()
    for ep in entry_points(group="virtual_bench.daq_drivers"):
        if ep.name == name:
            return ep.load()()
    known = sorted(set(BUILTIN) | {ep.name for ep in entry_points(group="virtual_bench.daq_drivers")})
    raise ValueError(f"daq driver = {name!r}: unknown (known: {', '.join(known)})")
