"""A measurement as data: time channels and crank-angle channels, each with its unit and its axis."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class TimeChannel:
    """Samples of one quantity over time: ``values[k]`` at ``time_s[k]`` (s), in ``unit``."""

    name: str
    unit: str
    time_s: np.ndarray
    values: np.ndarray
    comment: str = ""


@dataclass
class CrankChannel:
    """Samples of one quantity over crank angle: ``values[k]`` at ``crank_deg[k]`` of engine cycle ``cycle[k]``.

    On the bench side ``crank_deg`` is the cylinder angle phi in [0, 720) (0 = BDC before compression, 180 =
    firing TDC, docs/components.md) and ``cycle`` that cylinder's cycle; a lab file uses its own reference,
    which the channel map relates to the bench's (``crank.tdc_deg``).
    """

    name: str
    unit: str
    cycle: np.ndarray
    crank_deg: np.ndarray
    values: np.ndarray
    comment: str = ""

    def cycles(self) -> list[int]:
        return sorted(int(c) for c in np.unique(self.cycle))

    def of_cycle(self, c: int) -> tuple[np.ndarray, np.ndarray]:
        sel = self.cycle == c
        order = np.argsort(self.crank_deg[sel], kind="stable")
        return self.crank_deg[sel][order], self.values[sel][order]


@dataclass
class Measurement:
    """Everything read from one file (or bag or run directory), by channel name."""

    source: str
    time: dict[str, TimeChannel] = field(default_factory=dict)
    crank: dict[str, CrankChannel] = field(default_factory=dict)

    def names(self) -> list[str]:
        return sorted(set(self.time) | set(self.crank))

    def unit_of(self, name: str) -> str:
        ch = self.time.get(name) or self.crank.get(name)
        return ch.unit
