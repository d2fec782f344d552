"""`make bench`: every benchmark of issue 12's targets, measured in one run, printed as one table.

    .venv/bin/python benchmarks/run_all.py [--cycles N] [--no-block-sweep]

Rows: the in-process plant at 1500 rpm (K = 720 and 10, x real time), the analyser's per-block work
(K = 10, x real time), the physics graph at 1180 rpm (K = 10, 9 processes + recorder), the demo graph
(`bench up` of the load ramp: all 12 nodes) with its bag size per simulated second (full and lab recording
profiles), its replay at --rate 0 into a recorder (bench_replay), and the demo graph at larger K until one
reaches RTF 1, with that K's agreement with K = 1 over the in-process load ramp (bench_block_size). Each row
names its target and whether this run met it. After the table, what the floors are made of: the plant's time
per component (bench_plant.breakdown), the demo graph's CPU per node and thread and block
(bench_graph_cpu), the bag's lock-step share (bench_bag_size), the replay's time per message. Prints figures;
asserts nothing.
"""
from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

TARGET_K = 10   # the block size of issue 12's graph targets


def plant_rows(cycles: int, floors: list[str]) -> list[tuple]:
    import bench_plant

    rows = []
    for k, target in ((720, 25.0), (10, 10.0)):
        ms, ratio = bench_plant.measure(k, cycles, warm=2)
        rows.append((f"in-process plant, 1500 rpm, K = {k}: x real time ({ms:.1f} ms/cycle)", ratio, f">= {target:g}",
                     ratio >= target))
        parts = bench_plant.breakdown(k, cycles)
        floors.append(f"in-process plant, K = {k}: ms per engine cycle (real time {bench_plant.CYCLE_MS:.0f} ms; "
                      f"the target needs {bench_plant.CYCLE_MS / target:.1f})")
        floors += [f"  {name:46s} {v:7.2f}" for name, v in parts.items()]
        floors.append(f"  {'total':46s} {sum(parts.values()):7.2f}")
    return rows


def analyser_rows(cycles: int) -> list[tuple]:
    """The analyser's per-block work at K = 10 (bench_analyser, in process, no ROS): to keep up with a
    real-time graph it must be at least real time itself."""
    import bench_analyser

    ms = sum(bench_analyser.measure(TARGET_K, cycles).values())
    ratio = 120.0 / bench_analyser.SPEED_RPM * 1e3 / (ms * 72)
    return [(f"analyser work, 1180 rpm, K = {TARGET_K}: x real time ({ms:.2f} ms/block)", ratio, ">= 1", ratio >= 1.0)]


def graph_rows(cycles: int, tmp: Path) -> list[tuple]:
    import bench_graph

    plant = bench_graph.plant_at(1180.0, 75.0, TARGET_K)
    wall, sim, _ = bench_graph.graph_wall(plant, cycles, True, tmp)
    rtf = sim / wall
    return [(f"physics graph, 9 processes + recorder, K = {TARGET_K}: RTF", rtf, ">= 1", rtf >= 1.0)]


LOCK_STEP_TOPICS = re.compile(r"^/(cylinder_\d|airpath|brake|shaft|fuel_pump)/state$")


CYCLE_LINE = re.compile(r"graph cycle\s+(\d+)\s+\S+\s+speed\s+([0-9.]+) rpm")


def _bench_up(cycles: int, bag: Path, profile: str, block_deg: int = TARGET_K, sample_cpu: bool = False) -> dict:
    """`bench up` of the load ramp into ``bag`` with a recording profile at block size ``block_deg``: {code,
    tail (of stderr), lockstep (blocks, wall s) from the dyno's log or None, lines}: per console line of a graph
    cycle (cycle, arrival time [s, monotonic], speed [rpm], every node's CPU per thread then
    (bench_graph_cpu.node_threads) if ``sample_cpu`` else None)."""
    from bench_graph import dyno_lockstep
    from bench_graph_cpu import node_threads

    cmd = [sys.executable, "-m", "bench", "up", str(ROOT / "config/scenarios/load_ramp.yaml"), "--cycles",
           str(cycles), "--out", str(bag), "--profile", profile, "--set", f"block_deg={block_deg}"]
    lines, tail = [], []
    with tempfile.TemporaryFile("w+") as out:
        proc = subprocess.Popen(cmd, cwd=ROOT, stdout=out, stderr=subprocess.PIPE, text=True)
        for line in proc.stderr:          # the console flushes each line
            tail = (tail + [line])[-5:]
            m = CYCLE_LINE.search(line)
            if m:
                lines.append((int(m.group(1)), time.monotonic(), float(m.group(2)),
                              node_threads(str(bag), kinds=None) if sample_cpu else None))
        proc.wait()
    log = bag.with_name(bag.name + "_run") / "dyno.log"
    return {"code": proc.returncode, "tail": "".join(tail)[-300:], "lines": lines,
            "lockstep": dyno_lockstep(log.read_text()) if log.exists() else None}


def _running_rtf(lines: list) -> float:
    """RTF from the first graph-cycle line after cycle 0 to the last: simulated time (120 / speed a cycle, at
    each cycle's console speed) over the wall time between the lines; the start-up (processes, discovery, the
    first exchange) is left out, as a long test-bed run amortizes it. NaN with fewer than two such lines."""
    run = [ln for ln in lines if ln[0] >= 1]
    if len(run) < 2:
        return float("nan")
    sim = sum(120.0 / ln[2] for ln in run[1:]) * (run[-1][0] - run[0][0]) / max(len(run) - 1, 1)
    return sim / (run[-1][1] - run[0][1])


def _mb_per_sim_s(bag: Path) -> tuple[float, float]:
    """(MB of the bag's .mcap files per simulated second, simulated seconds) from metadata.yaml's duration."""
    import bench_bag_size

    sim_s = bench_bag_size.sim_seconds(bag)
    return sum(f.stat().st_size for f in bag.glob("*.mcap")) / 1e6 / sim_s, sim_s


def _cpu_floor(lines: list, block_deg: int) -> list[str]:
    """The per-node CPU table between the first graph-cycle line after cycle 0 and the one before the last
    (the last comes while the nodes exit)."""
    import bench_graph_cpu

    usable = [ln for ln in lines if ln[0] >= 1][:-1]
    if len(usable) < 2 or usable[-1][0] <= usable[0][0]:
        return ["  (too few graph cycles to sample: run with more --cycles)"]
    (c0, _, _, a), (c1, _, _, b) = usable[0], usable[-1]
    blocks = (c1 - c0) * 720 // block_deg
    return [f"  cycles {c0}..{c1} ({blocks} blocks):"] + bench_graph_cpu.cpu_table(
        bench_graph_cpu.per_block_ms(a, b, blocks), block_deg)


def demo_rows(cycles: int, tmp: Path, floors: list[str]) -> list[tuple]:
    bag = tmp / "demo_bag"
    run = _bench_up(cycles, bag, "full", sample_cpu=True)
    if run["code"] != 0 or run["lockstep"] is None:
        return [("demo graph (bench up): failed", float("nan"), run["tail"], False)]
    blocks, wall = run["lockstep"]
    mb, sim_s = _mb_per_sim_s(bag)
    rtf = _running_rtf(run["lines"])
    import bench_bag_size
    import bench_replay

    floors.append(f"demo graph, K = {TARGET_K}: CPU ms per block per node and thread (bench_graph_cpu)")
    floors += _cpu_floor(run["lines"], TARGET_K)
    sizes = bench_bag_size.measure(bag)["topics"]
    lock_step = sum(t["zstd_mb_per_s"] for name, t in sizes.items() if LOCK_STEP_TOPICS.match(name))
    floors.append(f"demo bag, full profile: the float64 lock-step states alone {lock_step:.2f} MB per simulated "
                  f"second (zstd, each topic alone), the other topics "
                  f"{sum(t['zstd_mb_per_s'] for t in sizes.values()) - lock_step:.2f}")
    r = bench_replay.measure(bag, tmp)
    per_msg_us = {"player": r["wall_s"] / r["sent"] * 1e6, "allowed": r["sim_s"] / 10 / r["sent"] * 1e6,
                  "recorder": r["recorder_cpu_s"] / r["sent"] * 1e6}
    floors.append(f"replay --rate 0: {r['sent']} messages for {r['sim_s']:.3f} s simulated "
                  f"({r['sent'] / r['sim_s']:.0f} per simulated second); the player took {per_msg_us['player']:.0f} "
                  f"µs of wall time a message, where 10x real time allows {per_msg_us['allowed']:.0f}; the "
                  f"recorder's process CPU {per_msg_us['recorder']:.0f} µs a message")
    rows = [(f"demo graph, 12 nodes, K = {TARGET_K}: RTF after cycle 1 (whole run {sim_s / wall:.2f})", rtf, ">= 1",
             rtf >= 1.0),
            ("demo bag, full profile: MB per simulated second", mb, "<= 12", mb <= 12.0)]
    lag = re.search(r"lag max (\d+) blocks", (bag.with_name(bag.name + "_run") / "recorder.log").read_text())
    if lag:   # the recorder keeps up: it never falls an engine cycle (72 blocks) behind the newest block
        rows.append(("demo recorder: largest lag behind the newest block (blocks)", float(lag.group(1)), "< 72",
                     int(lag.group(1)) < 72))
    lab = tmp / "demo_lab_bag"
    lab_run = _bench_up(cycles, lab, "lab")
    if lab_run["code"] != 0:
        rows.append(("demo graph, lab profile (bench up): failed", float("nan"), lab_run["tail"], False))
    else:
        lab_mb, _ = _mb_per_sim_s(lab)
        rows.append(("demo bag, lab profile: MB per simulated second", lab_mb, "<= 3", lab_mb <= 3.0))
    return rows + [(f"replay --rate 0 into a recorder: x real time ({r['lost']} lost)", r["x_real_time"], ">= 10",
                    r["x_real_time"] >= 10.0 and r["lost"] == 0)]


SWEEP_K = (20, 40, 60, 90, 120, 180, 240, 360)


def block_sweep_rows(cycles: int, tmp: Path, floors: list[str]) -> list[tuple]:
    """Target 1's alternative: the demo graph at larger K until one reaches RTF 1, then that K's agreement
    with K = 1 over the in-process load ramp (speed, torque, pmax per transient cycle, within 0.1 %)."""
    import bench_block_size

    rows, found = [], None
    for k in SWEEP_K:
        bag = tmp / f"demo_bag_k{k}"
        run = _bench_up(cycles, bag, "full", block_deg=k)
        if run["code"] != 0 or run["lockstep"] is None:
            rows.append((f"demo graph, K = {k} (bench up): failed", float("nan"), run["tail"], False))
            break
        _, sim_s = _mb_per_sim_s(bag)
        rtf = _running_rtf(run["lines"])
        rows.append((f"demo graph, 12 nodes, K = {k}: RTF after cycle 1 (whole run {sim_s / run['lockstep'][1]:.2f})",
                     rtf, ">= 1", rtf >= 1.0))
        if rtf >= 1.0:
            found = k
            break
    if found is None:
        floors.append(f"no K up to {SWEEP_K[-1]} reached RTF 1 on the demo graph")
        return rows
    worst = bench_block_size.worst_difference(bench_block_size.transient_cycles(found),
                                              bench_block_size.transient_cycles(1))
    floors.append(bench_block_size.describe(found, worst))
    dev = max(v for v, _ in worst.values())
    rows.append((f"K = {found} vs K = 1, load ramp: max per-cycle % (speed, torque, pmax)", dev,
                 f"<= {bench_block_size.BOUND_PCT:g}", dev <= bench_block_size.BOUND_PCT))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=6, help="engine cycles per measurement")
    ap.add_argument("--no-block-sweep", action="store_true", help="leave out the demo graph at larger K")
    args = ap.parse_args()
    floors: list[str] = []
    rows = plant_rows(args.cycles, floors) + analyser_rows(args.cycles)
    with tempfile.TemporaryDirectory() as tmp:
        rows += graph_rows(args.cycles, Path(tmp))
        rows += demo_rows(args.cycles, Path(tmp), floors)
        if not args.no_block_sweep:
            rows += block_sweep_rows(args.cycles, Path(tmp), floors)
    width = max(len(r[0]) for r in rows)
    print(f"\n{'figure':{width}s}  {'measured':>9s}  {'target':>7s}  met")
    for name, value, target, met in rows:
        print(f"{name:{width}s}  {value:9.2f}  {target:>7s}  {'yes' if met else 'NO'}")
    print(f"\nwhat the floors are made of ({os.cpu_count()} cores):")
    print("\n".join(floors))


if __name__ == "__main__":
    main()
