"""Node ``analyser``: second-law analysis (sim_core.second_law.availability) of every cylinder and chamber.

Subscribes only to state topics (the cylinders, /airpath/state, /shaft/state, /brake/state), so it runs
identically live, on a replayed bag or on another machine. Publishes per block the availability rate terms of
each cylinder (J/deg) on /analyser/rates, when a cylinder completes a cycle its cumulative terms on
/analyser/cycle, and per engine cycle the plant-wide balance (sim_core.second_law.plant_balance: manifolds,
compressor, aftercooler, turbine, T/C, shaft) on /analyser/plant_cycle. The plant balance's constants
(ambient, volumes, inertias) come from the run's initial state (parameter ``snapshot``), else from
``engine_file``. Not part of the lock-step: it keeps up through the reliable keep-all QoS of the state topics.
"""
from __future__ import annotations

import dataclasses

import numpy as np
from bench_msgs.msg import (
    AirPathState,
    AvailabilityCycle,
    AvailabilityRates,
    AvailabilityTerms,
    BrakeState,
    CylinderState,
    PlantAvailabilityCycle,
    ShaftState,
)

from diagnostic_msgs.msg import DiagnosticArray

from bench_nodes import parameters
from bench_nodes.limit_monitor import LimitMonitor, declare_limits
from bench_nodes.observer import ObserverNode, run_observer
from bench_wire import convert, topics
from bench_wire.codec import MessageCodec, RecordCodec
from bench_wire.header import Header, read_header
from sim_core.records import AirPathOutput, CylinderOutput, ShaftOutput
from sim_core.run import snapshot as snapshots
from sim_core.run.engine_config import DEFAULT_ENGINE_FILE, EngineConfig
from sim_core.second_law.availability import AvailabilityAnalyser
from sim_core.second_law.plant_balance import BlockParts, PlantBalance, PlantBalanceParams

TERM_FIELDS = ("work", "heat", "fuel", "control_volume", "irreversibility", "irreversibility_entropy")
_EMPTY = np.zeros(0)


def _flat(a) -> np.ndarray:
    """float64, 1-D, contiguous (None: empty)."""
    return _EMPTY if a is None else np.ascontiguousarray(a, dtype=np.float64).reshape(-1)


def _seq(a) -> list:
    return convert.to_seq(_flat(a))


def term_arrays(terms) -> dict:
    """{message path: per-degree array} of a sim_core CylinderTerms as AvailabilityRates carries it: the main
    chamber's terms with intake in, exhaust out and the throat flow prechamber -> main into it; the
    prechamber's without work and flow arrays (constant volume, no valves, its throat term the main's negative:
    they stay empty, docs/interfaces.md). The whole cylinder is main + pre."""
    out = {f"main.{name}_j": getattr(terms.main, name) for name in TERM_FIELDS}
    out.update({"main.intake_flow_j": terms.intake_flow, "main.exhaust_flow_j": terms.exhaust_flow,
                "main.throat_flow_j": terms.throat_flow})
    out.update({f"pre.{name}_j": getattr(terms.pre, name) for name in TERM_FIELDS[1:]})
    return out


def rates_msgs(terms) -> tuple[AvailabilityTerms, AvailabilityTerms]:
    """(main, pre) AvailabilityTerms of a CylinderTerms (``term_arrays``)."""
    chambers = {"main": AvailabilityTerms(), "pre": AvailabilityTerms()}
    for path, values in term_arrays(terms).items():
        chamber, field = path.split(".")
        setattr(chambers[chamber], field, _seq(values))
    return chambers["main"], chambers["pre"]


def rates_wire(codec: MessageCodec, header: Header, cylinder: int, terms) -> bytes:
    """/analyser/rates straight to CDR bytes with bench_wire's codec (``codec`` = MessageCodec(AvailabilityRates):
    the header, then ``cylinder``, then the sequences): the bytes ``encode_message`` gives for the message
    ``rates_msgs`` fills, at a fifth of its CPU."""
    arrays = term_arrays(terms)
    arrays["crank_angle_deg"] = terms.crank_angle_deg
    return codec.encode_arrays((*header.wire_values, cylinder), [_flat(arrays.get(leaf.path)) for leaf in codec.body])


def _summed(obj):
    """The same dataclass with every per-degree array replaced by its one-element sum (cumulative terms)."""
    if dataclasses.is_dataclass(obj):
        return type(obj)(**{f.name: _summed(getattr(obj, f.name)) for f in dataclasses.fields(obj)})
    return np.asarray([obj.sum()]) if isinstance(obj, np.ndarray) else obj


def cycle_msg(result, stamp) -> AvailabilityCycle:
    s = result.summary
    main, pre = rates_msgs(_summed(result.terms))
    msg = AvailabilityCycle(stamp=stamp, cylinder=result.cylinder, cycle=result.cycle, main=main, pre=pre)
    for key in ("fuel_availability_injected_j", "fuel_availability_burned_j", "work_pct", "heat_loss_pct",
                "irreversibility_pct", "main_irreversibility_share_pct", "prechamber_heat_loss_share_pct",
                "throat_flow_availability_pct", "exhaust_pct", "cycle_closure_pct",
                "entropy_route_mismatch_pct"):
        setattr(msg, key, float(s[key]))
    return msg


def plant_cycle_msg(bal: dict) -> PlantAvailabilityCycle:
    """PlantAvailabilityCycle from a plant balance dict (``PlantBalance.feed``): every ``*_j`` term by name."""
    names = [k[:-2] for k in bal if k.endswith("_j")]
    msg = PlantAvailabilityCycle(stamp=convert.time_msg(bal["end_time_s"]), start_deg=float(bal["start_deg"]),
                                 end_deg=float(bal["end_deg"]), names=names,
                                 values_j=[float(bal[n + "_j"]) for n in names])
    for key in ("fuel_availability_injected_j", "brake_work_pct", "exhaust_to_ambient_pct",
                "plant_irreversibility_pct", "closure_pct"):
        setattr(msg, key, float(bal[key]))
    return msg


class AnalyserNode(ObserverNode):
    """The second-law analyser (docs/second_law.md, paper Eqs. 7-20) of every cylinder and chamber, per block."""

    def __init__(self, **kwargs) -> None:
        super().__init__("analyser", **kwargs)
        parameters.declare(self, "snapshot", "", "the run's initial state, whose engine configuration gives the "
                           "plant balance's constants; per run", read_only=True)
        parameters.declare(self, "engine_file", str(DEFAULT_ENGINE_FILE), "engine configuration used without a "
                           "snapshot (a replayed run); per run", read_only=True)
        self.analysers = {i: AvailabilityAnalyser() for i in range(1, 7)}
        self.plant = PlantBalance(PlantBalanceParams.from_engine(self._engine()))
        self.rates_pub = self.gated_publisher(AvailabilityRates, topics.ANALYSER_RATES)
        self.cycle_pub = self.gated_publisher(AvailabilityCycle, topics.ANALYSER_CYCLE)
        self.plant_pub = self.gated_publisher(PlantAvailabilityCycle, topics.ANALYSER_PLANT_CYCLE)
        # no limits of its own: its periodic /diagnostics summary (bench_nodes.limit_monitor), on sim time
        self.monitor = LimitMonitor(self, declare_limits(self), reaction_delay_blocks=2)
        self.diag_pub = self.gated_publisher(DiagnosticArray, topics.DIAGNOSTICS)
        self.codec = RecordCodec(CylinderOutput, CylinderState)
        self.rates_codec = MessageCodec(AvailabilityRates)
        self.shaft_codec = RecordCodec(ShaftOutput, ShaftState, BrakeState)
        self.air_codec = RecordCodec(AirPathOutput, AirPathState)
        self.blocks: dict[int, dict] = {}      # block index -> parts received (cylinder records and rates, raw)
        for i, topic in enumerate(topics.CYLINDERS, 1):
            self.subscribe_raw(CylinderState, topic, lambda raw, i=i: self.on_block(i, raw))
        for topic, cls in ((topics.SHAFT, ShaftState), (topics.BRAKE, BrakeState), (topics.AIRPATH, AirPathState)):
            self.subscribe_raw(cls, topic, lambda raw, t=topic: self._part(read_header(raw).block_index, t, raw))

    def _engine(self) -> EngineConfig:
        path = self.get_parameter("snapshot").value
        if path:
            engine = snapshots.load(path).engine
            if engine is not None:
                return engine
        return EngineConfig.load(self.get_parameter("engine_file").value)

    def on_block(self, index: int, raw: bytes) -> None:
        record = self.codec.decode(raw)
        header = read_header(raw)
        if header.block_index == 0:
            self.analysers[index].reset(record)
            self._part(0, index, (record, None))
            return
        rates, cycles = self.analysers[index].feed(record)
        stamp = convert.time_msg(header.stamp_s)
        if rates is not None:
            self.rates_pub.publish(rates_wire(self.rates_codec, header, index, rates))
        for result in cycles:
            self.cycle_pub.publish(cycle_msg(result, stamp))
        self._part(header.block_index, index, (record, rates))

    def _part(self, block_index: int, key, value) -> None:
        """Collect one block's parts (6 cylinders with their rates, shaft, brake, air path); feed the plant
        balance in block order as blocks complete (block 0: the start states)."""
        parts = self.blocks.setdefault(block_index, {})
        parts[key] = value
        while True:
            nxt = self._next_block
            parts = self.blocks.get(nxt)
            if parts is None or len(parts) < 9:
                return
            del self.blocks[nxt]
            self._next_block = nxt + 1
            block = BlockParts([parts[i][0] for i in range(1, 7)], self.air_codec.decode(parts[topics.AIRPATH]),
                           self.shaft_codec.decode(parts[topics.SHAFT], parts[topics.BRAKE]))
            if nxt == 0:
                self.plant.start(block)
                continue
            for bal in self.plant.feed(block, [parts[i][1] for i in range(1, 7)]):
                self.plant_pub.publish(plant_cycle_msg(bal))
            for diag in self.monitor.report(nxt, read_header(parts[topics.SHAFT]).stamp_s, []):
                self.diag_pub.publish(diag)

    _next_block = 0


def main(argv: list[str] | None = None) -> int:
    return run_observer("analyser", AnalyserNode, argv)

