"""In-process plant: six cylinders, fuel pump + governor, brake + shaft, air path on the Jacobi block schedule.

Schedule (docs/components.md): block k covers engine degrees (kK, (k+1)K].  Every component advances block
k from the **block k-1 outputs of the others** (block -1 = their ``initial_output()``):

* cylinder i  <- shaft ``speed_rad_s[-1]``; intake and exhaust manifold (p, T, Y)[-1] and p[-2] (its pressure
  extrapolation); the injection commands for cylinder i issued by the pump in block k-1;
* pump        <- shaft ``speed_rad_s`` (all K samples);
* dyno        <- sum over cylinders of gas + inertia torque and of friction torque (all K samples); the lever
  command is a dyno input set between blocks (``set_lever_ramp``/``hold_speed`` ...);
* air path    <- every cylinder's output (its intake/exhaust flow increments, all K samples; with the flow
  prediction, sim_core.airpath.flow_predictor, it applies block k's predicted from one cycle earlier and
  corrects them a block later) and the shaft output (its ``time_s`` gives the duration of each degree).

Nothing here changes a component's state except through ``advance`` and the documented mode setters, so the
ROS graph running the same schedule reproduces this loop bit for bit.

Bookkeeping (per block only references are kept, so ``step()`` stays cheap at K = 1; each engine cycle is
reduced when it closes):

* **mass closure**: M(k) = cylinders (gas + liquid + prepared fuel, both chambers) + manifolds + the flows of
  block k "in flight" (cylinder exhaust minus intake increments of block k, which the air path only applies in
  block k+1, less what its flow prediction applied ahead: ``AirPath.flows_ahead_kg``); M(k) - M(-1) must
  equal air in - exhaust out + fuel injected.  The residual per engine cycle,
  relative to the mass in the system, is ``mass_closure_rel`` of the cycle summary.
* per **engine cycle** (720 deg of engine angle) and per **cylinder cycle** summaries (see CYCLE_FIELDS and
  CYLINDER_CYCLE_FIELDS);
* a ring buffer of the full block records of the last ``record_cycles`` engine cycles (per-degree results).
"""
from __future__ import annotations

import collections
import math
from dataclasses import dataclass, fields
from typing import Any, Callable, Sequence

import numpy as np

from sim_core.measures.cycle_summary import summarize_cycle
from sim_core.records import (N_CYLINDERS, AirPathOutput, BlockWindow, CylinderOutput, InjectionCommand, PumpOutput,
                              ShaftOutput)
from sim_core.run import schedule
from sim_core.units import RPM_PER_RAD_S

DEG = math.pi / 180.0

CYCLE_FIELDS = (
    "cycle", "start_deg", "end_deg", "time_s", "duration_s",
    "speed_rpm", "speed_min_rpm", "speed_max_rpm",
    "imep_bar", "bmep_bar", "fmep_bar", "torque_nm", "load_torque_nm", "friction_torque_nm", "power_kw",
    "fuel_mg_per_cyl", "bsfc_g_per_kwh", "boost_bar", "exhaust_bar", "tc_speed_rpm",
    "compressor_pressure_ratio", "air_kg_s", "rack_mm", "load_coefficient_nm_s2", "brake_lever",
    "brake_fill", "measured_torque_nm", "pmax_main_bar", "pmax_pre_bar", "mass_closure_rel",
)
CYLINDER_CYCLE_FIELDS = (
    "cylinder", "cycle", "end_deg", "complete", "imep_bar", "fuel_mg", "fuel_burned_mg",
    "pmax_main_bar", "pmax_main_phi_deg", "pmax_pre_bar", "injection_start_deg", "injection_duration_deg",
    "injection_mass_mg", "injection_mean_dp_bar", "injection_rack_mm", "injection_speed_rpm",
)


@dataclass
class PlantComponents:
    """The component objects (real ones from ``build_components``, or test doubles)."""

    cylinders: Sequence[Any]          # 6 objects; cylinders[i] is cylinder number i + 1
    pump: Any
    dyno: Any
    airpath: Any


@dataclass
class BlockOutputs:
    """Everything produced in one block (the block k-1 inputs of the next one)."""

    window: BlockWindow
    cylinders: list          # CylinderOutput, index i -> cylinder i + 1
    pump: PumpOutput
    shaft: ShaftOutput
    air: AirPathOutput


class _CylCycle:
    __slots__ = ("cycle", "n", "work", "fuel", "burned", "unburned", "pmax_m", "phi_m", "pmax_p")

    def __init__(self, cycle: int):
        self.cycle = cycle
        self.n = 0
        self.work = self.fuel = self.burned = self.unburned = 0.0
        self.pmax_m = self.pmax_p = 0.0
        self.phi_m = math.nan


class _Chunk:
    """The per-degree arrays of one cylinder over several blocks, concatenated (only what the summaries use)."""

    __slots__ = ("cycle", "crank_angle_deg", "main_p_pa", "pre_p_pa", "work_j", "fuel_injected_kg", "burned_kg",
                 "engine_torque_nm", "friction_torque_nm", "unburned_kg")

    def __init__(self, recs: Sequence[CylinderOutput]):
        cat = np.concatenate
        self.cycle = cat([r.cycle for r in recs])
        self.crank_angle_deg = cat([r.crank_angle_deg for r in recs])
        self.main_p_pa = cat([r.main_p_pa for r in recs])
        self.pre_p_pa = cat([r.pre_p_pa for r in recs])
        self.work_j = cat([r.work_j for r in recs])
        self.fuel_injected_kg = cat([r.fuel_injected_kg for r in recs])
        self.burned_kg = cat([r.main_fuel_burned_kg for r in recs]) + cat([r.pre_fuel_burned_kg for r in recs])
        self.engine_torque_nm = cat([r.gas_torque_nm for r in recs]) + cat([r.inertia_torque_nm for r in recs])
        self.friction_torque_nm = cat([r.friction_torque_nm for r in recs])
        self.unburned_kg = cat([np.zeros(len(r.cycle)) if getattr(r, "fuel_unburned_exhausted_kg", None) is None
                                else r.fuel_unburned_exhausted_kg for r in recs])


class Plant:
    """Six cylinders + pump/governor + dyno + air path advanced block by block (see module docstring)."""

    def __init__(self, components: PlantComponents, block_deg: int, swept_volume_m3: float,
                 record_cycles: int = 2, manifold_mass: Callable[[Any], tuple[float, float]] | None = None,
                 prev: BlockOutputs | None = None, next_block: int = 0):
        """``prev``/``next_block``: continue from a run standing before block ``next_block`` whose last
        outputs are ``prev`` (see ``resume``); by default start at theta = 0 from the initial outputs."""
        if block_deg < 1 or 720 % block_deg:
            raise ValueError(f"block_deg = {block_deg!r}: must be a positive divisor of 720")
        if len(components.cylinders) != N_CYLINDERS:
            raise ValueError(f"need {N_CYLINDERS} cylinders, got {len(components.cylinders)}")
        self.c = components
        self.K = int(block_deg)
        self.blocks_per_cycle = 720 // self.K
        self.vd = float(swept_volume_m3)        # per cylinder
        self.k = int(next_block)                # index of the next block
        self._manifold_mass = manifold_mass or _default_manifold_mass
        if prev is None:
            if self.k != 0:
                raise ValueError("next_block != 0 needs the previous block's outputs (prev)")
            prev = BlockOutputs(
                BlockWindow(-1, -self.K, self.K),
                [cyl.initial_output() for cyl in components.cylinders],
                components.pump.initial_output(),
                components.dyno.initial_output(),
                components.airpath.initial_output(),
            )
        self.prev = prev
        self._pending = schedule.commands_by_cylinder(self.prev.pump)
        # mass bookkeeping
        self._fuel_closed = 0.0                 # fuel injected in the closed engine cycles
        self._fuel_exhausted_closed = 0.0       # fuel unburned at EVO (left with the exhaust), closed cycles
        self._m0 = self.system_mass(self.prev)
        self._air0 = float(self.prev.air.air_in_kg[-1])
        self._exh0 = float(self.prev.air.exhaust_out_kg[-1])
        self._closure_at_cycle_start = 0.0
        # summaries: the blocks of the running engine cycle are kept and reduced when it closes
        self.cycles: list[dict] = []
        self.cylinder_cycles: list[dict] = []
        self._cycle_blocks: list[BlockOutputs] = []
        self._cycle_start = (self.k * self.K, float(self.prev.shaft.time_s[-1]), self._air0)
        self._cyl_acc = [None] * N_CYLINDERS
        self._cmd_by_key: dict = {}
        self.record_cycles = int(record_cycles)
        # (the block before the cycle, the cycle's blocks) of the last record_cycles engine cycles
        self._records: collections.deque = collections.deque(maxlen=max(self.record_cycles, 1))
        self._block_before_cycle = self.prev
        self.on_cycle: list[Callable[[dict], None]] = []
        self._trace: list | None = None
        self._trace_prev: BlockOutputs | None = None

    @classmethod
    def resume(cls, snapshot, swept_volume_m3: float, record_cycles: int = 2) -> "Plant":
        """Continue a run from a ``sim_core.run.snapshot.PlantSnapshot`` (components, prev, next_block, block_deg);
        the bookkeeping (mass closure, cycle summaries) restarts there."""
        return cls(snapshot.components, snapshot.block_deg, swept_volume_m3, record_cycles,
                   prev=snapshot.prev, next_block=snapshot.next_block)

    # ------------------------------------------------------------------------------------------------
    def start_trace(self) -> None:
        """From now on keep every block (for ``trace()``: compact per-degree channels of the whole run)."""
        self._trace = []
        self._trace_prev = self.prev

    def trace_blocks(self) -> tuple:
        """``(block before the trace, [every block since start_trace()])``: the full block records (the
        first element's last samples are the start states, as block 0 of a graph run)."""
        return getattr(self, "_trace_prev", None), list(self._trace or [])

    def trace(self) -> dict[str, np.ndarray]:
        """Compact per-degree channels (shaft, rack, manifolds, T/C, chamber pressures) since start_trace."""
        return compact_channels(self._trace or [])

    # ------------------------------------------------------------------------------------------------
    def system_mass(self, b: BlockOutputs) -> float:
        """Cylinders + manifolds + in-flight flows at the end of block ``b`` (kg)."""
        m = 0.0
        for c in b.cylinders:
            m += (c.main_mass_kg[-1].sum() + c.pre_mass_kg[-1].sum() + c.main_fuel_liquid_kg[-1]
                  + c.main_fuel_prepared_kg[-1] + c.pre_fuel_liquid_kg[-1] + c.pre_fuel_prepared_kg[-1])
            m += c.exhaust_mass_kg.sum() - c.intake_mass_kg.sum()
        mi, me = self._manifold_mass(self.c.airpath, b.air)
        return float(m + mi + me)

    @property
    def fuel_injected_total(self) -> float:
        """Fuel injected since theta = 0 (kg)."""
        return self._fuel_closed + sum(float(o.fuel_injected_kg.sum()) for blk in self._cycle_blocks
                                       for o in blk.cylinders)

    @property
    def fuel_exhausted_total(self) -> float:
        """Fuel unburned at EVO since theta = 0, gone with the exhaust (kg)."""
        return self._fuel_exhausted_closed + sum(float(getattr(o, "fuel_unburned_exhausted_kg", None).sum())
                                                 for blk in self._cycle_blocks for o in blk.cylinders
                                                 if getattr(o, "fuel_unburned_exhausted_kg", None) is not None)

    def mass_residual(self, b: BlockOutputs | None = None) -> float:
        """M(k) - M(-1) - (air in - exhaust out + fuel injected - unburned fuel exhausted) after block ``b``."""
        b = b or self.prev
        boundary = (float(b.air.air_in_kg[-1]) - self._air0 - (float(b.air.exhaust_out_kg[-1]) - self._exh0)
                    + self.fuel_injected_total - self.fuel_exhausted_total)
        return self.system_mass(b) - self._m0 - boundary

    # ------------------------------------------------------------------------------------------------
    def step(self) -> BlockOutputs:
        """Advance every component over the next block from the others' previous-block outputs
        (sim_core.run.schedule: the same calls the ROS nodes make)."""
        w = BlockWindow(self.k, self.k * self.K, self.K)
        prev, c = self.prev, self.c
        cyl_out = [schedule.step_cylinder(cyl, w, prev.shaft.speed_rad_s, prev.air, self._pending[i])
                   for i, cyl in enumerate(c.cylinders)]
        pump_out = schedule.step_pump(c.pump, w, prev.shaft.speed_rad_s)
        shaft_out = schedule.step_dyno(c.dyno, w, prev.cylinders)
        air_out = schedule.step_airpath(c.airpath, w, prev.cylinders, prev.shaft)
        cur = BlockOutputs(w, cyl_out, pump_out, shaft_out, air_out)
        self._pending = schedule.commands_by_cylinder(pump_out)
        self.prev = cur
        self.k += 1
        self._account(cur)
        return cur

    def run_blocks(self, n: int) -> None:
        for _ in range(n):
            self.step()

    def run_cycles(self, n: int = 1) -> list[dict]:
        """Advance ``n`` whole engine cycles (from a cycle boundary); return their summaries."""
        start = len(self.cycles)
        while len(self.cycles) < start + n:
            self.step()
        return self.cycles[start:]

    @property
    def crank_angle_deg(self) -> int:
        return self.k * self.K

    # ------------------------------------------------------------------------------------------------
    def _account(self, b: BlockOutputs) -> None:
        """Per block only keep references (cheap at K = 1); the engine cycle is reduced when it closes."""
        self._cycle_blocks.append(b)
        for cmd in b.pump.commands:
            self._cmd_by_key[(cmd.cylinder, cmd.cycle)] = cmd
        if self._trace is not None:
            self._trace.append(b)
        if (self.k % self.blocks_per_cycle) == 0:
            self._close_cycle(b)

    def _account_cylinder(self, i: int, o: _Chunk, base_deg: int) -> None:
        """Per-cylinder-cycle sums over the samples of ``o`` (engine angles base_deg + 1 ...)."""
        cyc = o.cycle
        acc = self._cyl_acc[i]
        bounds = np.flatnonzero(np.diff(cyc)) + 1
        starts = np.concatenate(([0], bounds))
        ends = np.concatenate((bounds, [len(cyc)]))
        for s, e in zip(starts, ends):
            cid = int(cyc[s])
            if acc is None or acc.cycle != cid:
                if acc is not None:
                    self._close_cyl_cycle(i, acc, base_deg + s)
                acc = _CylCycle(cid)
            self._cyl_add(acc, o, slice(s, e))
        self._cyl_acc[i] = acc

    @staticmethod
    def _cyl_add(acc: _CylCycle, o: _Chunk, sl: slice) -> None:
        pm = o.main_p_pa[sl]
        acc.n += len(pm)
        acc.work += float(o.work_j[sl].sum())
        acc.fuel += float(o.fuel_injected_kg[sl].sum())
        acc.burned += float(o.burned_kg[sl].sum())
        acc.unburned += float(o.unburned_kg[sl].sum())
        j = int(np.argmax(pm))
        if pm[j] > acc.pmax_m:
            acc.pmax_m = float(pm[j])
            acc.phi_m = float(o.crank_angle_deg[sl][j])
        pp = float(o.pre_p_pa[sl].max())
        if pp > acc.pmax_p:
            acc.pmax_p = pp

    def _line_injection(self, i: int, cycle: int | None = None):
        """The injection line's record (fuel_pump.model: moc) of cylinder i + 1 for ``cycle`` (None: the
        latest) as an InjectionCommand-like row, or None (map model: the pump's command is the record)."""
        log = getattr(self.c.cylinders[i], "injection_log", None)
        for row in reversed(log or ()):
            if cycle is None or row["cycle"] == cycle:
                return InjectionCommand(i + 1, row["cycle"], row["start_deg"], row["duration_deg"], row["mass_kg"],
                                        row["mean_dp_pa"], row["rack_mm"], math.nan)
        return None

    def _close_cyl_cycle(self, i: int, acc: _CylCycle, end_deg: int) -> None:
        cmd = self._line_injection(i, acc.cycle) or self._cmd_by_key.get((i + 1, acc.cycle))
        self.cylinder_cycles.append({
            "cylinder": i + 1, "cycle": acc.cycle, "end_deg": end_deg, "complete": int(acc.n == 720),
            "imep_bar": acc.work / self.vd * 1e-5, "fuel_mg": acc.fuel * 1e6, "fuel_burned_mg": acc.burned * 1e6,
            "fuel_unburned_at_evo_mg": acc.unburned * 1e6,
            "pmax_main_bar": acc.pmax_m * 1e-5, "pmax_main_phi_deg": acc.phi_m, "pmax_pre_bar": acc.pmax_p * 1e-5,
            "injection_start_deg": cmd.start_deg if cmd else math.nan,
            "injection_duration_deg": cmd.duration_deg if cmd else math.nan,
            "injection_mass_mg": cmd.mass_kg * 1e6 if cmd else math.nan,
            "injection_mean_dp_bar": cmd.mean_dp_pa * 1e-5 if cmd else math.nan,
            "injection_rack_mm": cmd.rack_mm if cmd else math.nan,
            "injection_speed_rpm": cmd.speed_rpm if cmd else math.nan,
        })

    def _close_cycle(self, b: BlockOutputs) -> None:
        blocks = self._cycle_blocks
        start_deg, t_start, air0 = self._cycle_start
        for i in range(N_CYLINDERS):
            self._account_cylinder(i, _Chunk([x.cylinders[i] for x in blocks]), start_deg)
        self._cycle_blocks = []
        end_deg = self.k * self.K
        load_fraction = getattr(self.c.dyno, "load_fraction", None)
        summary = {"cycle": len(self.cycles), "start_deg": start_deg, "end_deg": end_deg}
        summary.update(summarize_cycle(blocks, t_start, self.vd, load_fraction))
        self._fuel_closed += summary["fuel_kg"]
        self._fuel_exhausted_closed += summary["fuel_unburned_at_evo_kg"]
        t_end, dur = summary["time_s"], summary["duration_s"]
        air_now = float(b.air.air_in_kg[-1])
        resid = self.mass_residual(b)
        m_sys = self.system_mass(b)
        summary["air_kg_s"] = (air_now - air0) / dur if dur > 0 else math.nan
        summary["mass_closure_rel"] = (resid - self._closure_at_cycle_start) / m_sys if m_sys > 0 else math.nan
        cmds = {c.cylinder: c for x in blocks for c in x.pump.commands}
        for i in range(N_CYLINDERS):        # per cylinder: its latest injection (line record, or the command)
            inj = self._line_injection(i) or cmds.get(i + 1)
            summary[f"injection_mg_c{i + 1}"] = inj.mass_kg * 1e6 if inj else math.nan
            summary[f"injection_start_deg_c{i + 1}"] = inj.start_deg if inj else math.nan
            summary[f"injection_duration_deg_c{i + 1}"] = inj.duration_deg if inj else math.nan
        self._closure_at_cycle_start = resid
        self.cycles.append(summary)
        if self.record_cycles:
            self._records.append((self._block_before_cycle, blocks))
        self._block_before_cycle = blocks[-1]
        self._cycle_start = (end_deg, t_end, air_now)
        if len(self._cmd_by_key) > 64:
            newest = max(c for _, c in self._cmd_by_key)
            self._cmd_by_key = {k: v for k, v in self._cmd_by_key.items() if k[1] >= newest - 3}
        for cb in self.on_cycle:
            cb(summary)

    # ------------------------------------------------------------------------------------------------
    def recorded_blocks(self) -> list[BlockOutputs]:
        """Block outputs of the last ``record_cycles`` complete engine cycles, in order."""
        return [b for _, cyc in self._records for b in cyc]

    @property
    def record_lead(self) -> BlockOutputs | None:
        """The block before the oldest recorded cycle (None without records): a plant balance of the records
        starts from it (the air path's flow prediction reaches one engine cycle + one block back)."""
        return self._records[0][0] if self._records else None

    def clear_records(self) -> None:
        self._records.clear()

    def per_degree(self) -> dict[str, np.ndarray]:
        """Concatenate the recorded blocks into per-degree arrays, named ``<component>.<field>``."""
        return per_degree_of(self.recorded_blocks())

    def record_lead_per_degree(self) -> dict[str, np.ndarray]:
        """``record_lead``'s arrays, named ``lead.<component>.<field>`` (empty without records)."""
        lead = self.record_lead
        return {} if lead is None else {f"lead.{k}": v for k, v in per_degree_of([lead]).items()}

    def injection_commands(self) -> list:
        return [cmd for b in self.recorded_blocks() for cmd in b.pump.commands]


def per_degree_of(blocks: Sequence[BlockOutputs]) -> dict[str, np.ndarray]:
    """Block outputs concatenated into per-degree arrays, named ``<component>.<field>``."""
    out: dict[str, np.ndarray] = {}
    if not blocks:
        return out
    for name, rec_of in (("shaft", lambda b: b.shaft), ("air", lambda b: b.air), ("pump", lambda b: b.pump)):
        recs = [rec_of(b) for b in blocks]
        for f in fields(recs[0]):
            v0 = getattr(recs[0], f.name)
            if isinstance(v0, np.ndarray):
                out[f"{name}.{f.name}"] = np.concatenate([getattr(r, f.name) for r in recs])
    for i in range(N_CYLINDERS):
        recs = [b.cylinders[i] for b in blocks]
        for f in fields(recs[0]):
            v0 = getattr(recs[0], f.name)
            if isinstance(v0, np.ndarray):
                out[f"cyl{i + 1}.{f.name}"] = np.concatenate([getattr(r, f.name) for r in recs])
    out["theta_deg"] = np.concatenate([b.window.sample_deg for b in blocks])
    return out


def _default_manifold_mass(airpath: Any, air: AirPathOutput) -> tuple[float, float]:
    """Manifold gas masses from the air path (its ``manifold_masses()``), less what they took ahead of the
    cylinders (``flows_ahead_kg()``, the flow prediction): that part is still counted in the cylinders."""
    fn = getattr(airpath, "manifold_masses", None)
    if fn is None:
        raise AttributeError("air path has no manifold_masses(); pass Plant(manifold_mass=...)")
    mi, me = fn()
    ahead = getattr(airpath, "flows_ahead_kg", None)
    if ahead is not None:
        ahead_in, ahead_ex = ahead()
        mi, me = mi + ahead_in, me - ahead_ex
    return mi, me


def compact_channels(blocks: Sequence[BlockOutputs]) -> dict[str, np.ndarray]:
    """A small per-degree view of ``blocks``: the channels a test-bench DAQ would show."""
    if not blocks:
        return {}
    cat = np.concatenate
    out = {
        "theta_deg": cat([b.window.sample_deg for b in blocks]),
        "time_s": cat([b.shaft.time_s for b in blocks]),
        "speed_rpm": cat([b.shaft.speed_rad_s for b in blocks]) * RPM_PER_RAD_S,
        "engine_torque_nm": cat([b.shaft.engine_torque_nm for b in blocks]),
        "friction_torque_nm": cat([b.shaft.friction_torque_nm for b in blocks]),
        "load_torque_nm": cat([b.shaft.load_torque_nm for b in blocks]),
        "load_coefficient_nm_s2": cat([b.shaft.load_coefficient_nm_s2 for b in blocks]),
        "brake_lever": cat([b.shaft.brake_lever for b in blocks]),
        "brake_fill": cat([b.shaft.brake_fill for b in blocks]),
        "measured_torque_nm": cat([b.shaft.measured_torque_nm for b in blocks]),
        "rack_mm": cat([b.pump.rack_mm for b in blocks]),
        "boost_bar": cat([b.air.intake_p_pa for b in blocks]) * 1e-5,
        "intake_t_k": cat([b.air.intake_t_k for b in blocks]),
        "exhaust_bar": cat([b.air.exhaust_p_pa for b in blocks]) * 1e-5,
        "exhaust_t_k": cat([b.air.exhaust_t_k for b in blocks]),
        "tc_speed_rpm": cat([b.air.tc_speed_rad_s for b in blocks]) * RPM_PER_RAD_S,
    }
    for i in range(N_CYLINDERS):
        out[f"p_main_bar_{i + 1}"] = cat([b.cylinders[i].main_p_pa for b in blocks]) * 1e-5
        out[f"p_pre_bar_{i + 1}"] = cat([b.cylinders[i].pre_p_pa for b in blocks]) * 1e-5
    return out
