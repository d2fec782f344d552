"""Second-law (availability) analysis of the cylinders, per degree and per cycle (SAE 2005-01-1131, Eqs. 7-20).

Per-degree terms are computed by ``sim_core.second_law.terms`` (Eqs. 8-12, 14-20 and the balance
residuals of Eqs. 7a, 7b and 13, plus the entropy-generation route); this module groups them into cycles
and reduces them to the fuel chemical availability.  Derivation and choices: docs/second_law.md.

Usage
-----
Incremental (what the ROS analyser node wraps)::

    an = AvailabilityAnalyser(initial=cylinder.initial_output())   # initial state optional
    for block in blocks:                     # CylinderOutput blocks of ONE cylinder, in order
        rates, cycles = an.feed(block)       # CylinderTerms for the block's degrees, list of CycleResult
        for c in cycles: c.summary           # a cylinder completed a cycle (phi 720 -> 0)

Batch over a whole run (blocks of any cylinders, in order): ``analyse_run(blocks, initial=...)``.

A cycle is phi 0 -> 720 on the paper's axis (0 BDC before compression, 180 firing TDC); the sample with
phi = 0 closes it.  Only complete cycles (all 720 degrees seen) are reported.  Without an initial state the
first sample fed only provides the start state (its increments are not used).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Mapping

import numpy as np

from sim_core.records import CylinderOutput
from sim_core.second_law.terms import (
    ChamberTerms,
    CylinderTerms,
    DeadState,
    chamber_availability,
    cylinder_terms,
    flow_availability,
    fuel_chemical_availability,
    paper_axis_deg,
)

__all__ = [
    "DeadState", "fuel_chemical_availability", "flow_availability", "chamber_availability",
    "ChamberTerms", "CylinderTerms", "CycleResult", "AvailabilityAnalyser", "RunAnalysis", "analyse_run",
    "cycle_summary", "engine_mean", "validate_summary", "concat_records", "SUMMARY_PCT_KEYS",
]

# percentage keys reduced to the injected fuel availability; each also exists as <key>_burned
SUMMARY_PCT_KEYS = ("work_pct", "heat_loss_pct", "irreversibility_pct", "throat_flow_availability_pct",
                    "throat_flow_availability_gross_pct", "exhaust_pct", "intake_flow_availability_pct",
                    "cycle_closure_pct", "irreversibility_entropy_route_pct", "main_irreversibility_pct",
                    "pre_irreversibility_pct", "main_heat_loss_pct", "pre_heat_loss_pct",
                    "main_fuel_availability_pct", "pre_fuel_availability_pct",
                    "combustion_irreversibility_estimate_pct", "main_combustion_irreversibility_estimate_pct",
                    "pre_combustion_irreversibility_estimate_pct")


def _pct(num: float, den: float) -> float:
    return 100.0 * num / den if den != 0.0 else float("nan")


def cycle_summary(terms: CylinderTerms, a_fch: float | None = None) -> dict[str, float]:
    """Per-cycle sums [J], fuel masses [kg] and percentages of one cylinder's 720 degrees.

    Reported signs follow the paper's figures: work = delivered work sum (p - p0) dV, heat loss = availability
    leaving with the heat sum -(A_L), irreversibility = sum I (balance route) -- all positive in normal
    operation.  ``*_pct`` are % of the injected fuel chemical availability a_fch m_f,inj, ``*_pct_burned``
    of a_fch m_f,burned; shares are % of the cylinder total.  ``throat_flow_availability`` is the net
    cumulative flow availability prechamber -> main over the cycle (the paper's Fig. 7 cumulative curve at
    720), ``..._gross`` the sum of its absolute per-degree values.  ``entropy_route_mismatch_pct`` is
    sum over degrees and chambers of |I - T0 S_gen - D| in % of the cylinder irreversibility.
    """
    a_fch = fuel_chemical_availability() if a_fch is None else a_fch
    m, p = terms.main, terms.pre
    i_m, i_p = float(m.irreversibility.sum()), float(p.irreversibility.sum())
    i_cyl = i_m + i_p
    hl_m, hl_p = -float(m.heat.sum()), -float(p.heat.sum())
    fuel_inj = float(terms.fuel_injected_kg.sum())
    fuel_b = float(m.fuel_burned_kg.sum() + p.fuel_burned_kg.sum())
    phi = terms.crank_angle_deg
    expansion = (phi > 180.0) & (phi < 296.0)
    cv_rate = terms.total("control_volume")
    out = {
        "cylinder": float(terms.cylinder),
        "cycle": float(terms.cycle[0]),
        "n_deg": float(len(terms)),
        "fuel_injected_kg": fuel_inj,
        "fuel_burned_kg": fuel_b,
        "fuel_availability_injected_j": a_fch * fuel_inj,
        "fuel_availability_burned_j": float(m.fuel.sum() + p.fuel.sum()),
        "main_fuel_availability_j": float(m.fuel.sum()),
        "pre_fuel_availability_j": float(p.fuel.sum()),
        "work_j": -float(m.work.sum()),
        "heat_loss_j": hl_m + hl_p,
        "main_heat_loss_j": hl_m,
        "pre_heat_loss_j": hl_p,
        "irreversibility_j": i_cyl,
        "main_irreversibility_j": i_m,
        "pre_irreversibility_j": i_p,
        "throat_flow_availability_j": float(terms.throat_flow.sum()),
        "throat_flow_availability_gross_j": float(np.abs(terms.throat_flow).sum()),
        "exhaust_j": float(terms.exhaust_flow.sum()),
        "intake_flow_availability_j": float(terms.intake_flow.sum()),
        "cycle_closure_j": float(cv_rate.sum()),
        "irreversibility_entropy_route_j": float(terms.total("irreversibility_entropy").sum()),
        "main_irreversibility_entropy_route_j": float(m.irreversibility_entropy.sum()),
        "pre_irreversibility_entropy_route_j": float(p.irreversibility_entropy.sum()),
        "reference_combustion_j": float(terms.total("reference_combustion").sum()),
        "reference_mixing_j": float(terms.total("reference_mixing").sum()),
        "reference_remainder_j": float(terms.total("reference_remainder").sum()),
        "energy_residual_j": float(terms.total("energy_residual").sum()),
        "entropy_route_mismatch_j": float(np.abs(m.mismatch).sum() + np.abs(p.mismatch).sum()),
        "combustion_irreversibility_estimate_j": float(terms.total("combustion_estimate").sum()),
        "main_combustion_irreversibility_estimate_j": float(m.combustion_estimate.sum()),
        "pre_combustion_irreversibility_estimate_j": float(p.combustion_estimate.sum()),
        "negative_irreversibility_j": float(-np.minimum(m.irreversibility, 0.0).sum()
                                            - np.minimum(p.irreversibility, 0.0).sum()),
        "negative_irreversibility_entropy_route_j": float(-np.minimum(m.irreversibility_entropy, 0.0).sum()
                                                          - np.minimum(p.irreversibility_entropy, 0.0).sum()),
        "control_volume_rate_expansion_min_deg": float(phi[expansion][np.argmin(cv_rate[expansion])])
        if expansion.any() else float("nan"),
    }
    _add_derived(out)
    return out


def _add_derived(out: dict) -> None:
    """Shares and percentages from the J values of a summary (per cycle or engine mean)."""
    i_cyl = out["irreversibility_j"]
    out["main_irreversibility_share_pct"] = _pct(out["main_irreversibility_j"], i_cyl)
    out["prechamber_irreversibility_share_pct"] = _pct(out["pre_irreversibility_j"], i_cyl)
    out["prechamber_heat_loss_share_pct"] = _pct(out["pre_heat_loss_j"], out["heat_loss_j"])
    out["entropy_route_mismatch_pct"] = _pct(out["entropy_route_mismatch_j"], abs(i_cyl))
    out["entropy_route_raw_difference_pct"] = _pct(i_cyl - out["irreversibility_entropy_route_j"], abs(i_cyl))
    out["entropy_route_expected_difference_pct"] = _pct(
        out["reference_combustion_j"] + out["reference_mixing_j"] + out["reference_remainder_j"], abs(i_cyl))
    out["non_combustion_irreversibility_share_pct"] = _pct(
        i_cyl - out["combustion_irreversibility_estimate_j"], i_cyl)
    out["negative_irreversibility_pct"] = _pct(out["negative_irreversibility_j"], abs(i_cyl))
    for key in SUMMARY_PCT_KEYS:
        j = out[key[:-4] + "_j"]
        out[key] = _pct(j, out["fuel_availability_injected_j"])
        out[key + "_burned"] = _pct(j, out["fuel_availability_burned_j"])


def validate_summary(summary: Mapping[str, float], mismatch_pct: float = 0.5, closure_pct: float = 0.40,
                     negative_pct: float = 0.5) -> list[str]:
    """Consistency checks of a cycle summary; returns the failures (empty when all pass).

    * the two irreversibility routes agree: ``entropy_route_mismatch_pct`` <= ``mismatch_pct``;
    * cycle closure |sum dA| <= ``closure_pct`` % of the injected fuel availability (the paper's transient bound);
    * irreversibility non-negative per degree: the negative part <= ``negative_pct`` % of the total, both routes.
    """
    fails = []
    if not abs(summary["entropy_route_mismatch_pct"]) <= mismatch_pct:
        fails.append(f"entropy_route_mismatch_pct = {summary['entropy_route_mismatch_pct']:.3g} > {mismatch_pct}")
    if not abs(summary["cycle_closure_pct"]) <= closure_pct:
        fails.append(f"|cycle_closure_pct| = {abs(summary['cycle_closure_pct']):.3g} > {closure_pct}")
    for key in ("negative_irreversibility_j", "negative_irreversibility_entropy_route_j"):
        pct = _pct(summary[key], abs(summary["irreversibility_j"]))
        if not pct <= negative_pct:
            fails.append(f"{key} = {summary[key]:.3g} J ({pct:.3g} % of I) > {negative_pct} %")
    return fails


@dataclass
class CycleResult:
    """One complete cycle (phi 0 -> 720) of one cylinder: the 720 per-degree terms and their summary."""

    cylinder: int
    cycle: int
    terms: CylinderTerms
    summary: dict[str, float]


class AvailabilityAnalyser:
    """Incremental second-law analyser of ONE cylinder, fed CylinderOutput blocks in crank order.

    ``feed(block)`` returns ``(rates, cycles)``: the per-degree ``CylinderTerms`` of the block's degrees
    (J/deg; ``None`` if the block only supplied the start state) and the ``CycleResult`` of every cycle that completed inside the block (at the sample
    where phi wraps 720 -> 0).  A block whose first degree does not follow the last one fed raises
    ``ValueError`` (call ``reset()`` to restart from the next block).
    """

    def __init__(self, dead: DeadState = DeadState(), a_fch: float | None = None,
                 initial: CylinderOutput | None = None):
        self.dead = dead
        self.a_fch = fuel_chemical_availability() if a_fch is None else float(a_fch)
        self.reset(initial)

    def reset(self, initial: CylinderOutput | None = None) -> None:
        self._prev: CylinderOutput | None = initial
        self._parts: list[CylinderTerms] = []
        self._cycle_start_ok = initial is not None and paper_axis_deg(initial.crank_angle_deg[-1:])[0] == 720.0
        self.cylinder: int | None = None if initial is None else int(initial.cylinder)

    def feed(self, block: CylinderOutput) -> tuple[CylinderTerms | None, list[CycleResult]]:
        if self.cylinder is not None and int(block.cylinder) != self.cylinder:
            raise ValueError(f"AvailabilityAnalyser of cylinder {self.cylinder} fed cylinder {block.cylinder}")
        self.cylinder = int(block.cylinder)
        if self._prev is None:           # first sample is only the start state
            self._prev = _take(block, slice(0, 1))
            self._cycle_start_ok = paper_axis_deg(block.crank_angle_deg[:1])[0] == 720.0
            block = _take(block, slice(1, None))
            if len(block.crank_angle_deg) == 0:
                return None, []
        last = paper_axis_deg(self._prev.crank_angle_deg[-1:])[0] % 720.0
        first = paper_axis_deg(block.crank_angle_deg[:1])[0]
        if first != last + 1.0:
            raise ValueError(f"cylinder {self.cylinder}: block starts at phi = {first:g} but the last degree fed "
                             f"ended at phi = {last:g} (blocks must be contiguous, 1 deg apart)")
        rates = cylinder_terms(self._prev, block, self.dead, self.a_fch)
        self._prev = block               # its last sample is the next block's start state
        return rates, self._collect(rates)

    def _collect(self, rates: CylinderTerms) -> list[CycleResult]:
        done = []
        ends = np.flatnonzero(rates.crank_angle_deg == 720.0)
        start = 0
        for e in ends:
            self._parts.append(rates.slice(slice(start, e + 1)))
            cyc = CylinderTerms.concatenate(self._parts)
            if self._cycle_start_ok and len(cyc) == 720:
                done.append(CycleResult(cyc.cylinder, int(cyc.cycle[0]), cyc, cycle_summary(cyc, self.a_fch)))
            self._parts, self._cycle_start_ok, start = [], True, e + 1
        if start < len(rates):
            self._parts.append(rates if start == 0 else rates.slice(slice(start, None)))
        return done


def _take(rec: CylinderOutput, sl: slice) -> CylinderOutput:
    kw = {}
    for name in rec.__dataclass_fields__:
        v = getattr(rec, name)
        kw[name] = v[sl] if isinstance(v, np.ndarray) else v
    return CylinderOutput(**kw)


def concat_records(blocks: Iterable[CylinderOutput]) -> CylinderOutput:
    """Concatenate CylinderOutput blocks of one cylinder along the degree axis."""
    blocks = list(blocks)
    if not blocks:
        raise ValueError("concat_records: no blocks")
    kw = {}
    for name in blocks[0].__dataclass_fields__:
        v = getattr(blocks[0], name)
        kw[name] = np.concatenate([getattr(b, name) for b in blocks]) if isinstance(v, np.ndarray) else v
    return CylinderOutput(**kw)


def engine_mean(summaries: Iterable[Mapping[str, float]]) -> dict[str, float]:
    """Engine mean of per-cylinder cycle summaries: J and kg values averaged over the cylinders, percentages
    and shares recomputed from those means (ratio of sums, not mean of ratios)."""
    summaries = list(summaries)
    if not summaries:
        return {}
    keys = [k for k in summaries[0] if k.endswith("_j") or k.endswith("_kg")]
    out = {k: float(np.mean([s[k] for s in summaries])) for k in keys}
    out["n_cylinders"] = float(len(summaries))
    _add_derived(out)
    return out


@dataclass
class RunAnalysis:
    """Result of ``analyse_run``: per cylinder, the per-degree terms of the whole run and the complete cycles."""

    rates: dict[int, CylinderTerms] = field(default_factory=dict)
    cycles: dict[int, list[CycleResult]] = field(default_factory=dict)

    def last_cycles(self) -> dict[int, CycleResult]:
        return {c: cs[-1] for c, cs in self.cycles.items() if cs}

    def summary(self) -> dict:
        """``{"cylinders": {i: summary of its last complete cycle}, "engine": engine_mean(...)}``."""
        last = self.last_cycles()
        per = {c: r.summary for c, r in sorted(last.items())}
        return {"cylinders": per, "engine": engine_mean(per.values())}


def analyse_run(blocks: Iterable[CylinderOutput], initial: Mapping[int, CylinderOutput] | CylinderOutput | None = None,
                dead: DeadState = DeadState(), a_fch: float | None = None) -> RunAnalysis:
    """Batch analysis of a run: ``blocks`` are CylinderOutput records of any cylinders, each cylinder's in order.

    ``initial``: the cylinders' ``initial_output()`` records (a mapping cylinder -> record, a single record or
    a list of records), so that the first degree of the run is analysed too.
    """
    if isinstance(initial, CylinderOutput):
        initial = {int(initial.cylinder): initial}
    elif initial is not None and not isinstance(initial, Mapping):
        initial = {int(r.cylinder): r for r in initial}
    initial = initial or {}
    analysers: dict[int, AvailabilityAnalyser] = {}
    parts: dict[int, list[CylinderTerms]] = {}
    out = RunAnalysis()
    for block in blocks:
        c = int(block.cylinder)
        if c not in analysers:
            analysers[c] = AvailabilityAnalyser(dead, a_fch, initial.get(c))
            parts[c], out.cycles[c] = [], []
        rates, cycles = analysers[c].feed(block)
        if rates is not None:
            parts[c].append(rates)
        out.cycles[c].extend(cycles)
    out.rates = {c: CylinderTerms.concatenate(p) for c, p in parts.items() if p}
    return out
