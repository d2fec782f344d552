"""Compute time of the analyser node's per-block work, in process, at 1180 rpm and 75 % load.

Per block: the six cylinders' availability terms (AvailabilityAnalyser.feed, Eqs. 7-20), the plant balance
(PlantBalance.feed) and the /analyser/rates messages built and published (rclpy, no subscriber).  Prints CPU
milliseconds per block and per engine cycle for each K (--blocks), and the ratio to the engine cycle's real
duration: an analyser slower than the graph falls behind it and holds a growing backlog in its DDS readers
(docs/reliability.md, "Soak").  No assertions.

    .venv/bin/python benchmarks/bench_analyser.py [--cycles 4] [--blocks 10 60]
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from sim_core.run.scenario_config import load_scenario  # noqa: E402
from sim_core.run.scenarios import build_plant  # noqa: E402
from sim_core.second_law.availability import AvailabilityAnalyser  # noqa: E402
from sim_core.second_law.plant_balance import BlockParts, PlantBalance, PlantBalanceParams  # noqa: E402

SPEED_RPM = 1180.0


def _blocks(block_deg: int, cycles: int):
    loaded = load_scenario(ROOT / "config/scenarios/steady.yaml",
                           [f"speed_rpm={SPEED_RPM}", "load_pct=75", f"block_deg={block_deg}", "record_cycles=1"])
    plant = build_plant(loaded.engine, loaded.scenario)
    plant.run_cycles(2)                               # past the start transient
    n = cycles * 720 // block_deg
    return loaded.engine, [plant.prev] + [plant.step() for _ in range(n)]


def measure(block_deg: int, cycles: int, publisher=None) -> dict[str, float]:
    """CPU ms per block of (feed, plant balance, messages) over ``cycles`` engine cycles after a warm-up pass."""
    from bench_msgs.msg import AvailabilityRates

    from bench_nodes.analyser import rates_wire
    from bench_wire.codec import MessageCodec
    from bench_wire.header import Header

    engine, blocks = _blocks(block_deg, cycles)
    best = {}
    for _ in range(2):                                # the first pass compiles and warms the caches
        analysers = [AvailabilityAnalyser(initial=c) for c in blocks[0].cylinders]
        balance = PlantBalance(PlantBalanceParams.from_engine(engine))
        balance.start(BlockParts(blocks[0].cylinders, blocks[0].air, blocks[0].shaft))
        spent = dict.fromkeys(("feed", "balance", "messages"), 0.0)
        codec = MessageCodec(AvailabilityRates)
        for n, b in enumerate(blocks[1:], 1):
            c0 = time.process_time()
            rates = [a.feed(c)[0] for a, c in zip(analysers, b.cylinders)]
            c1 = time.process_time()
            balance.feed(BlockParts(b.cylinders, b.air, b.shaft), rates)
            c2 = time.process_time()
            header = Header.make(n, 0, block_deg, 0.0)
            for i, r in enumerate(rates, 1):
                out = rates_wire(codec, header, i, r)      # as the node does
                if publisher is not None:
                    publisher.publish(out)
            c3 = time.process_time()
            for key, dt in zip(spent, (c1 - c0, c2 - c1, c3 - c2)):
                spent[key] += dt
        best = {k: v * 1e3 / (len(blocks) - 1) for k, v in spent.items()}
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=4)
    ap.add_argument("--blocks", type=int, nargs="+", default=(10, 60), metavar="K")
    args = ap.parse_args()
    import rclpy
    from bench_msgs.msg import AvailabilityRates
    from bench_wire.qos import LOCKSTEP_QOS

    rclpy.init()
    node = rclpy.create_node("bench_analyser")
    pub = node.create_publisher(AvailabilityRates, "/bench_analyser/rates", LOCKSTEP_QOS)
    cycle_ms = 120.0 / SPEED_RPM * 1e3
    print(f"analyser per-block work at {SPEED_RPM:.0f} rpm (an engine cycle lasts {cycle_ms:.1f} ms), CPU time, "
          f"{args.cycles} cycles after a warm-up pass")
    for k in args.blocks:
        ms = measure(k, args.cycles, pub)
        per_block = sum(ms.values())
        per_cycle = per_block * 720 / k
        print(f"K = {k:3d}: {per_block:6.2f} ms/block (feed {ms['feed']:.2f}, plant balance {ms['balance']:.2f}, "
              f"messages {ms['messages']:.2f}) = {per_cycle:6.1f} ms per engine cycle, "
              f"{cycle_ms / per_cycle:5.2f} x real time")
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
