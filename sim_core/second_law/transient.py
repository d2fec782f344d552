"""Transient second law: the availability terms of every cylinder and chamber per cylinder cycle through a run
(SAE 2005-01-1131, Figs. 11-13).

Each cylinder's per-degree records are fed, in order, to an ``AvailabilityAnalyser`` (Eqs. 7-20, see
``sim_core.second_law.availability``); every complete cycle (phi 0 -> 720 of that cylinder) gives one row: the
cycle sums of ``cycle_summary`` -- fuel availability (injected, burned; main and prechamber), work, heat loss
(main, prechamber), exhaust (leaving the cylinder), throat flow, irreversibility (main, prechamber; balance and entropy
routes), the cycle closure sum dA -- and the same reduced to the injected fuel availability (``*_pct``).
In a transient sum dA over a cycle is not zero (the cylinder's stored availability changes from one cycle to
the next); the paper bounds it by 0.40 % of the fuel availability.

Sources of records (same rows from both, the graph computes the in-process plant bit for bit):

* ``analyse_plant_trace(plant)``: the blocks kept by ``Plant.start_trace()`` (``bench run`` of a load ramp),
  the block before the trace giving each cylinder's start state;
* ``TransientAnalysis.start`` / ``feed`` with decoded ``CylinderState`` messages of a bag (block 0 of a graph
  run is each cylinder's start state, as the analyser node treats it).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from sim_core.records import CylinderOutput
from sim_core.second_law.availability import AvailabilityAnalyser, CycleResult, RunAnalysis
from sim_core.second_law.terms import DeadState

ROW_KEYS_FIRST = ("cylinder", "cycle")


@dataclass
class TransientAnalysis:
    """Per-cycle availability rows of every cylinder, fed per-degree records in order (one analyser per
    cylinder).  ``rows()`` is sorted by (cylinder, cycle); ``last_cycles`` keeps each cylinder's last complete
    cycle with its per-degree terms (for the Figs. 4-7 style figures and the table of ``bench analyse``)."""

    dead: DeadState = field(default_factory=DeadState)
    a_fch: float | None = None
    analysers: dict = field(default_factory=dict)
    results: list = field(default_factory=list)        # cycle summaries (dicts)
    last_cycles: dict = field(default_factory=dict)    # cylinder -> CycleResult

    def _analyser(self, cylinder: int) -> AvailabilityAnalyser:
        if cylinder not in self.analysers:
            self.analysers[cylinder] = AvailabilityAnalyser(self.dead, self.a_fch)
        return self.analysers[cylinder]

    def start(self, cylinder: int, record: CylinderOutput) -> None:
        """``record``'s last sample is the cylinder's start state (its increments are not analysed)."""
        self._analyser(int(cylinder)).reset(record)

    def feed(self, cylinder: int, record: CylinderOutput) -> list[CycleResult]:
        _, cycles = self._analyser(int(cylinder)).feed(record)
        for c in cycles:
            self.results.append(c.summary)
            self.last_cycles[c.cylinder] = c
        return cycles

    def rows(self) -> list[dict]:
        rows = sorted(self.results, key=lambda s: (s["cylinder"], s["cycle"]))
        out = []
        for s in rows:
            row = {"cylinder": int(s["cylinder"]), "cycle": int(s["cycle"])}
            row.update({k: v for k, v in s.items() if k not in ROW_KEYS_FIRST})
            out.append(row)
        return out

    def run_analysis(self) -> RunAnalysis:
        """The last complete cycles as a ``RunAnalysis`` (its ``summary()`` is ``bench analyse``'s table)."""
        return RunAnalysis(rates={}, cycles={c: [r] for c, r in sorted(self.last_cycles.items())})


def analyse_plant_trace(plant, dead: DeadState = DeadState(), a_fch: float | None = None) -> TransientAnalysis:
    """Per-cycle rows of the blocks a ``Plant`` kept since ``start_trace()`` (a load ramp's transient)."""
    prev, blocks = plant.trace_blocks()
    out = TransientAnalysis(dead, a_fch)
    if prev is not None:
        for rec in prev.cylinders:
            out.start(rec.cylinder, rec)
    for b in blocks:
        for rec in b.cylinders:
            out.feed(rec.cylinder, rec)
    return out


__all__ = ["TransientAnalysis", "analyse_plant_trace"]
