"""Node ``analyser``: second-law analysis (sim_core.second_law.availability) of every cylinder and chamber.

Subscribes only to the cylinder state topics, so it runs identically live, on a replayed bag or on
another machine. Publishes per block the availability rate terms of each cylinder (J/deg) on
/analyser/rates and, when a cylinder completes a cycle, its cumulative terms on /analyser/cycle.
Not part of the lock-step: it keeps up through the reliable keep-all QoS of the cylinder topics.
"""
from __future__ import annotations

import dataclasses

import numpy as np
from bench_msgs.msg import AvailabilityCycle, AvailabilityRates, AvailabilityTerms, CylinderState

from bench_nodes.observer import ObserverNode, run_observer
from bench_wire import convert, topics
from bench_wire.codec import RecordCodec
from bench_wire.header import read_header
from sim_core.records import CylinderOutput
from sim_core.second_law.availability import AvailabilityAnalyser

TERM_FIELDS = ("work", "heat", "fuel", "control_volume", "irreversibility", "irreversibility_entropy")


def _seq(a) -> list:
    return convert.to_seq(np.asarray(a, dtype=np.float64).reshape(-1))


def terms_msg(chamber, intake, exhaust, throat) -> AvailabilityTerms:
    """AvailabilityTerms from a sim_core ChamberTerms (or a per-cylinder sum) and its flow terms."""
    msg = AvailabilityTerms()
    for name in TERM_FIELDS:
        setattr(msg, f"{name}_j", _seq(chamber[name] if isinstance(chamber, dict) else getattr(chamber, name)))
    msg.intake_flow_j, msg.exhaust_flow_j, msg.throat_flow_j = _seq(intake), _seq(exhaust), _seq(throat)
    return msg


def rates_msgs(terms):
    """(main, pre, cylinder_total) AvailabilityTerms of a CylinderTerms: intake in, exhaust out, throat into
    the volume (prechamber -> main positive for the main chamber)."""
    zero = np.zeros(len(terms))
    main = terms_msg(terms.main, terms.intake_flow, terms.exhaust_flow, terms.throat_flow)
    pre = terms_msg(terms.pre, zero, zero, -terms.throat_flow)
    total = terms_msg({n: terms.total(n) for n in TERM_FIELDS}, terms.intake_flow, terms.exhaust_flow, zero)
    return main, pre, total


def _summed(obj):
    """The same dataclass with every per-degree array replaced by its one-element sum (cumulative terms)."""
    if dataclasses.is_dataclass(obj):
        return type(obj)(**{f.name: _summed(getattr(obj, f.name)) for f in dataclasses.fields(obj)})
    return np.asarray([obj.sum()]) if isinstance(obj, np.ndarray) else obj


def cycle_msg(result, stamp) -> AvailabilityCycle:
    s = result.summary
    main, pre, total = rates_msgs(_summed(result.terms))
    msg = AvailabilityCycle(stamp=stamp, cylinder=result.cylinder, cycle=result.cycle, main=main, pre=pre,
                            cylinder_total=total)
    for key in ("fuel_availability_injected_j", "fuel_availability_burned_j", "work_pct", "heat_loss_pct",
                "irreversibility_pct", "main_irreversibility_share_pct", "prechamber_heat_loss_share_pct",
                "throat_flow_availability_pct", "exhaust_to_ambient_pct", "cycle_closure_pct",
                "entropy_route_mismatch_pct"):
        setattr(msg, key, float(s[key]))
    return msg


class AnalyserNode(ObserverNode):
    """The second-law analyser (docs/second_law.md, paper Eqs. 7-20) of every cylinder and chamber, per block."""

    def __init__(self, **kwargs) -> None:
        super().__init__("analyser", **kwargs)
        self.analysers = {i: AvailabilityAnalyser() for i in range(1, 7)}
        self.rates_pub = self.gated_publisher(AvailabilityRates, topics.ANALYSER_RATES)
        self.cycle_pub = self.gated_publisher(AvailabilityCycle, topics.ANALYSER_CYCLE)
        self.codec = RecordCodec(CylinderOutput, CylinderState)
        for i, topic in enumerate(topics.CYLINDERS, 1):
            self.subscribe_raw(CylinderState, topic, lambda raw, i=i: self.on_block(i, raw))

    def on_block(self, index: int, raw: bytes) -> None:
        record = self.codec.decode(raw)
        header = read_header(raw)
        if header.block_index == 0:
            self.analysers[index].reset(record)
            return
        rates, cycles = self.analysers[index].feed(record)
        stamp = convert.time_msg(header.stamp_s)
        if rates is not None:
            out = AvailabilityRates(cylinder=index)
            convert.set_header(out, header)
            out.crank_angle_deg = _seq(rates.crank_angle_deg)
            out.main, out.pre, out.cylinder_total = rates_msgs(rates)
            self.rates_pub.publish(out)
        for result in cycles:
            self.cycle_pub.publish(cycle_msg(result, stamp))


def main(argv: list[str] | None = None) -> int:
    return run_observer("analyser", AnalyserNode, argv)

