"""The analyser's /analyser/rates go out through bench_wire's codec (``rates_wire``): the same bytes as the
message object ``rates_msgs`` fills (encoded by ``encode_message``), and what rclpy's own deserializer reads
back from them is the analyser's terms, the prechamber's work and flow arrays empty."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def rates():
    """Availability rate terms of the six cylinders over a quarter cycle of the nominal point (K = 10)."""
    from sim_core.run.scenario_config import load_scenario
    from sim_core.run.scenarios import build_plant
    from sim_core.second_law.availability import AvailabilityAnalyser

    loaded = load_scenario(ROOT / "config/scenarios/steady.yaml", ["block_deg=10"])
    plant = build_plant(loaded.engine, loaded.scenario)
    analysers = [AvailabilityAnalyser(initial=c) for c in plant.prev.cylinders]
    out = []
    for _ in range(18):
        block = plant.step()
        out.append([a.feed(c)[0] for a, c in zip(analysers, block.cylinders)])
    return out


def test_rates_wire_gives_the_bytes_of_the_message_object_and_decodes_to_the_terms(rates):
    from bench_msgs.msg import AvailabilityRates
    from rclpy.serialization import deserialize_message

    from bench_nodes.analyser import TERM_FIELDS, rates_msgs, rates_wire
    from bench_wire import convert
    from bench_wire.cdr import encode_message
    from bench_wire.codec import MessageCodec
    from bench_wire.header import Header

    codec = MessageCodec(AvailabilityRates)
    for b, block in enumerate(rates, 1):
        header = Header.make(b, 10 * (b - 1), 10, 0.001 * b)
        for i, terms in enumerate(block, 1):
            msg = AvailabilityRates(cylinder=i)
            convert.set_header(msg, header)
            msg.crank_angle_deg = convert.to_seq(terms.crank_angle_deg)
            msg.main, msg.pre = rates_msgs(terms)
            data = rates_wire(codec, header, i, terms)
            assert data == encode_message(msg), (b, i)
            back = deserialize_message(data, AvailabilityRates)
            assert back.cylinder == i and back.header.block_index == b and back.header.n_deg == 10
            assert np.array_equal(back.crank_angle_deg, terms.crank_angle_deg)
            for name in TERM_FIELDS:
                assert np.array_equal(getattr(back.main, f"{name}_j"), getattr(terms.main, name)), name
            assert np.array_equal(back.main.throat_flow_j, terms.throat_flow)
            assert np.array_equal(back.pre.fuel_j, terms.pre.fuel)
            assert len(back.pre.work_j) == len(back.pre.intake_flow_j) == len(back.pre.throat_flow_j) == 0
            assert len(back.main.work_j) == 10
