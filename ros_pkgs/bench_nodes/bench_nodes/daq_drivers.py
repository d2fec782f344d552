"""DAQ driver interface: where real test-bed hardware plugs into the bench.

A driver is configured, started, read block by block, and stopped. The ``daq`` node publishes whatever
the driver returns on /daq/crank and /daq/time. Drivers shipped here:

* ``sim``: simulated sensors on the physical topics of the graph (sim_core.measures.daq_channels);
* ``replay``: time-based channels from a CSV file of recorded lab data (header ``time_s,<name>[unit],...``),
  released as the sim clock passes their time stamps.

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
        out = [("crank", daq_channels.crank_channels(shaft, cyl)),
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


BUILTIN = {"sim": SimDriver, "replay": ReplayDriver}


def load_driver(name: str) -> DaqDriver:
    if name in BUILTIN:
        return BUILTIN[name]()
    for ep in entry_points(group="virtual_bench.daq_drivers"):
        if ep.name == name:
            return ep.load()()
    known = sorted(set(BUILTIN) | {ep.name for ep in entry_points(group="virtual_bench.daq_drivers")})
    raise ValueError(f"daq driver = {name!r}: unknown (known: {', '.join(known)})")
