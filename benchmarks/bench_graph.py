"""Real-time factor of the bench: in-process plant and node graph (each node its own process, recorder on).

    .venv/bin/python benchmarks/bench_graph.py [--speed-rpm 1180] [--cycles 4 12]

RTF = simulated time / wall time. For the graph the wall time is the dyno's block exchange (from its
initial state to its last block, as it logs), so process start-up, JIT warm-up and teardown are excluded.
Prints figures; asserts nothing.
"""
from __future__ import annotations

import argparse
import copy
import re
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


# the dyno's closing line (bench_nodes.run): its blocks and the wall time of its block exchange
LOCKSTEP_LINE = re.compile(r"lockstep: dyno (\d+) blocks in ([0-9.]+) s")


def dyno_lockstep(log: str) -> tuple[int, float] | None:
    """(blocks, wall seconds) from the dyno's lock-step line in ``log``; None if the log has none."""
    m = LOCKSTEP_LINE.search(log)
    return (int(m.group(1)), float(m.group(2))) if m else None


def plant_at(speed_rpm: float, load_pct: float, block_deg: int):
    from sim_core.run.scenario_config import load_scenario
    from sim_core.run.scenarios import build_plant

    loaded = load_scenario(ROOT / "config/scenarios/steady.yaml",
                           [f"speed_rpm={speed_rpm}", f"load_pct={load_pct}", f"block_deg={block_deg}"])
    plant = build_plant(loaded.engine, loaded.scenario)
    plant.run_cycles(3)  # past the start-up transient (numba compiled, caches warm)
    return plant


def in_process_rtf(plant, cycles: int) -> tuple[float, float]:
    p = copy.deepcopy(plant)
    t_sim0 = float(p.prev.shaft.time_s[-1])
    t0 = time.perf_counter()
    p.run_cycles(cycles)
    wall = time.perf_counter() - t0
    sim = float(p.prev.shaft.time_s[-1]) - t_sim0
    return sim / wall, wall / cycles * 1e3


def graph_wall(plant, cycles: int, record: bool, tmp: Path, single: bool = False) -> tuple[float, float, float]:
    from bench_bringup import graph, launcher
    from sim_core.run import snapshot

    run_dir = Path(tempfile.mkdtemp(dir=tmp))
    snap = snapshot.save(snapshot.take(plant), run_dir / "snapshot.pkl")
    n_blocks = cycles * 720 // plant.K
    nodes = graph.physics_nodes() + ([graph.recorder_node([])] if record else [])
    recording = launcher.Recording(run_dir / "bag", {}) if record else None
    run = launcher.launch_graph(nodes, snap, n_blocks, recording=recording, log_dir=run_dir, single_process=single)
    if not run.ok:
        raise RuntimeError({n: run.stderr[n][-500:] for n, rc in run.returncodes.items() if rc})
    log = run.stderr["physics" if single else "dyno"]
    _, wall = dyno_lockstep(log)
    # simulated duration of the run: the in-process reference gives it exactly (same schedule)
    ref = copy.deepcopy(plant)
    t0 = float(ref.prev.shaft.time_s[-1])
    ref.run_blocks(n_blocks)
    return wall, float(ref.prev.shaft.time_s[-1]) - t0, run.wall_s


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speed-rpm", type=float, default=1180.0)
    ap.add_argument("--load-pct", type=float, default=75.0)
    ap.add_argument("--cycles", type=int, default=8, help="engine cycles on the graph")
    ap.add_argument("--blocks", type=int, nargs="+", default=(10, 1), metavar="K")
    args = ap.parse_args()
    print(f"real-time factor at {args.speed_rpm:g} rpm, {args.load_pct:g} % load (simulated s / wall s)")
    with tempfile.TemporaryDirectory() as tmp:
        for K in args.blocks:
            plant = plant_at(args.speed_rpm, args.load_pct, K)
            rtf, ms = in_process_rtf(plant, args.cycles)
            print(f"  K = {K:2d}  {'in-process (sim_core.run.plant)':29s} RTF {rtf:7.2f}   ({ms:6.1f} ms per engine cycle)",
                  flush=True)
            for single, record in ((False, False), (False, True), (True, True)):
                wall, sim, total = graph_wall(plant, args.cycles, record, Path(tmp), single)
                what = ("graph, 1 process " if single else "graph, 9 processes") + (" + recorder" if record else "")
                print(f"  K = {K:2d}  {what:29s} RTF {sim / wall:7.2f}   ({wall / args.cycles * 1e3:6.1f} ms per "
                      f"engine cycle; whole launch {total:4.1f} s)", flush=True)


if __name__ == "__main__":
    main()
