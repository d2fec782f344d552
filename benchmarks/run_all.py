"""`make bench`: every benchmark of issue 12's targets, measured in one run, printed as one table.

    .venv/bin/python benchmarks/run_all.py [--cycles N]

Rows: the in-process plant at 1500 rpm (K = 720 and 10, x real time), the analyser's per-block work
(K = 10, x real time), the physics graph at 1180 rpm (K = 10,
9 processes + recorder), the demo graph (`bench up` of the load ramp: all 12 nodes) with its bag size per
simulated second (full and lab recording profiles), and its replay at --rate 0 into a recorder (bench_replay). Each row names its target and whether this run met it. Prints figures; asserts nothing.
"""
from __future__ import annotations

import argparse
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))


def plant_rows(cycles: int) -> list[tuple]:
    import bench_plant

    rows = []
    for k, target in ((720, 25.0), (10, 10.0)):
        ms, ratio = bench_plant.measure(k, cycles, warm=2)
        rows.append((f"in-process plant, 1500 rpm, K = {k}: x real time ({ms:.1f} ms/cycle)", ratio, f">= {target:g}",
                     ratio >= target))
    return rows


def analyser_rows(cycles: int) -> list[tuple]:
    """The analyser's per-block work at K = 10 (bench_analyser, in process, no ROS): to keep up with a
    real-time graph it must be at least real time itself."""
    import bench_analyser

    ms = sum(bench_analyser.measure(10, cycles).values())
    ratio = 120.0 / bench_analyser.SPEED_RPM * 1e3 / (ms * 72)
    return [(f"analyser work, 1180 rpm, K = 10: x real time ({ms:.2f} ms/block)", ratio, ">= 1", ratio >= 1.0)]


def graph_rows(cycles: int, tmp: Path) -> list[tuple]:
    import bench_graph

    plant = bench_graph.plant_at(1180.0, 75.0, 10)
    wall, sim, _ = bench_graph.graph_wall(plant, cycles, True, tmp)
    rtf = sim / wall
    return [("physics graph, 9 processes + recorder, K = 10: RTF", rtf, ">= 1", rtf >= 1.0)]


def _bench_up(cycles: int, bag: Path, profile: str):
    """`bench up` of the load ramp into ``bag`` with a recording profile; the CompletedProcess."""
    return subprocess.run([sys.executable, "-m", "bench", "up", str(ROOT / "config/scenarios/load_ramp.yaml"),
                           "--cycles", str(cycles), "--out", str(bag), "--profile", profile, "-q"], cwd=ROOT,
                          capture_output=True, text=True)


def _mb_per_sim_s(bag: Path) -> tuple[float, float]:
    """(MB of the bag's .mcap files per simulated second, simulated seconds) from metadata.yaml's duration."""
    import bench_bag_size

    sim_s = bench_bag_size.sim_seconds(bag)
    return sum(f.stat().st_size for f in bag.glob("*.mcap")) / 1e6 / sim_s, sim_s


def demo_rows(cycles: int, tmp: Path) -> list[tuple]:
    bag = tmp / "demo_bag"
    proc = _bench_up(cycles, bag, "full")
    if proc.returncode != 0:
        return [("demo graph (bench up): failed", float("nan"), proc.stderr[-300:], False)]
    log = (bag.with_name(bag.name + "_run") / "dyno.log").read_text()
    blocks, wall = re.search(r"lockstep: dyno (\d+) blocks in ([0-9.]+) s", log).groups()
    mb, sim_s = _mb_per_sim_s(bag)
    rtf = sim_s / float(wall)
    import bench_replay

    r = bench_replay.measure(bag, tmp)
    rows = [(f"demo graph, 12 nodes, K = 10: RTF ({blocks} blocks)", rtf, ">= 1", rtf >= 1.0),
            ("demo bag, full profile: MB per simulated second", mb, "<= 12", mb <= 12.0)]
    lab = tmp / "demo_lab_bag"
    proc = _bench_up(cycles, lab, "lab")
    if proc.returncode != 0:
        rows.append(("demo graph, lab profile (bench up): failed", float("nan"), proc.stderr[-300:], False))
    else:
        lab_mb, _ = _mb_per_sim_s(lab)
        rows.append(("demo bag, lab profile: MB per simulated second", lab_mb, "<= 3", lab_mb <= 3.0))
    return rows + [(f"replay --rate 0 into a recorder: x real time ({r['lost']} lost)", r["x_real_time"], ">= 10",
                    r["x_real_time"] >= 10.0 and r["lost"] == 0)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=6, help="engine cycles per measurement")
    args = ap.parse_args()
    rows = plant_rows(args.cycles) + analyser_rows(args.cycles)
    with tempfile.TemporaryDirectory() as tmp:
        rows += graph_rows(args.cycles, Path(tmp))
        rows += demo_rows(args.cycles, Path(tmp))
    width = max(len(r[0]) for r in rows)
    print(f"\n{'figure':{width}s}  {'measured':>9s}  {'target':>7s}  met")
    for name, value, target, met in rows:
        print(f"{name:{width}s}  {value:9.2f}  {target:>7s}  {'yes' if met else 'NO'}")


if __name__ == "__main__":
    main()
