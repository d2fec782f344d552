"""Where the node graph's CPU goes: CPU milliseconds per lock-step block, per node and thread.

    .venv/bin/python benchmarks/bench_graph_cpu.py [--block-deg 10] [--cycles 40] [--window 4]

Brings up the 9 physics nodes (each its own process, no recorder) at 1180 rpm / 75 % load, samples
/proc/<pid>/task/<tid>/stat of every node process over ``--window`` wall seconds in the middle of the run
and prints, per node, the CPU time per block of its Python main thread and of its Fast DDS threads
(dds.shm.* receive, dds.ev.* event), plus the totals. The block rate over the window comes from the
main thread count of the dyno's blocks (its log line at the end gives the mean). Linux only. Prints
figures; asserts nothing.
"""
from __future__ import annotations

import argparse
import glob
import os
import sys
import tempfile
import threading
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

TICK_S = 1.0 / os.sysconf("SC_CLK_TCK")


PHYSICS_KINDS = ("dyno", "fuel_pump", "turbocharger", "cylinder")


def node_threads(tag: str, kinds=PHYSICS_KINDS) -> dict[tuple[str, str], float]:
    """(node name, thread kind) -> CPU seconds so far, for every ``python -m bench_nodes KIND`` process of
    ``kinds`` (None: every kind) whose command line mentions ``tag`` (the path of its run's snapshot or bag, so
    that another bench on the host is not counted). Thread kinds: main (the Python main thread), dds (Fast DDS
    threads dds.*), other."""
    out: dict[tuple[str, str], float] = defaultdict(float)
    for stat in glob.glob("/proc/[0-9]*/task/*/stat"):
        pid_dir = stat.split("/task/")[0]
        try:
            cmd = open(pid_dir + "/cmdline").read().split("\0")
            text = open(stat).read()
        except OSError:
            continue
        if "bench_nodes" not in cmd or cmd.index("bench_nodes") + 1 >= len(cmd) or not any(tag in a for a in cmd):
            continue
        kind = cmd[cmd.index("bench_nodes") + 1]
        if kinds is not None and kind not in kinds:
            continue
        node = next((a.split(":=", 1)[1] for a in cmd if a.startswith("__node:=")), kind)
        name = text[text.index("(") + 1:text.rindex(")")]
        fields = text[text.rindex(")") + 2:].split()
        thread = "dds" if name.startswith("dds.") else ("main" if stat.split("/")[2] == stat.split("/")[4] else "other")
        out[(node, thread)] += (int(fields[11]) + int(fields[12])) * TICK_S
    return out


def per_block_ms(before: dict, after: dict, blocks: float) -> dict[tuple[str, str], float]:
    """CPU milliseconds per block of each (node, thread kind) between two ``node_threads`` samples."""
    return {k: (after[k] - before.get(k, 0.0)) / blocks * 1e3 for k in after}


def cpu_table(per_block: dict, block_deg: int, speed_rpm: float = 1180.0) -> list[str]:
    """Lines of the per-node table (main thread, DDS threads, other) with totals and the RTF the CPU alone
    allows on this machine's cores."""
    block_s = block_deg / (speed_rpm * 6.0)
    lines, total = [], defaultdict(float)
    for node in sorted({n for n, _ in per_block}):
        parts = {kind: per_block.get((node, kind), 0.0) for kind in ("main", "dds", "other")}
        for kind, v in parts.items():
            total[kind] += v
        lines.append(f"  {node:14s} main thread {parts['main']:5.2f}   DDS threads {parts['dds']:5.2f}   "
                     f"other {parts['other']:5.2f}")
    cpu = sum(total.values())
    lines.append(f"  {'total':14s} main thread {total['main']:5.2f}   DDS threads {total['dds']:5.2f}   "
                 f"other {total['other']:5.2f}   = {cpu:.2f} ms per block")
    lines.append(f"  on {os.cpu_count()} cores the CPU alone caps the graph at RTF "
                 f"{os.cpu_count() * block_s * 1e3 / cpu:.2f} (block = {block_s * 1e3:.2f} ms of sim time)")
    return lines


def main() -> None:
    import bench_graph

    from bench_bringup import graph, launcher
    from sim_core.run import snapshot

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--block-deg", type=int, default=10)
    ap.add_argument("--cycles", type=int, default=40)
    ap.add_argument("--window", type=float, default=4.0, help="wall seconds sampled")
    args = ap.parse_args()
    plant = bench_graph.plant_at(1180.0, 75.0, args.block_deg)
    n_blocks = args.cycles * 720 // args.block_deg
    samples = {}

    def sample() -> None:
        time.sleep(5.0)                      # start-up, JIT warm-up and the start barrier
        samples["t0"], samples["a"] = time.monotonic(), node_threads(tmp)
        time.sleep(args.window)
        samples["t1"], samples["b"] = time.monotonic(), node_threads(tmp)

    with tempfile.TemporaryDirectory() as tmp:
        snap = snapshot.save(snapshot.take(plant), Path(tmp) / "snapshot.pkl")
        sampler = threading.Thread(target=sample)
        sampler.start()
        run = launcher.launch_graph(graph.physics_nodes(), snap, n_blocks, log_dir=Path(tmp))
        sampler.join()
    if not run.ok or "b" not in samples:
        raise SystemExit("the graph run failed or ended before the sampling window")
    blocks, wall_s = bench_graph.dyno_lockstep(run.stderr["dyno"])
    rate = blocks / wall_s   # blocks per wall second (mean over the run)
    wall = samples["t1"] - samples["t0"]
    per_block = per_block_ms(samples["a"], samples["b"], wall * rate)
    print(f"K = {args.block_deg}: {rate:.0f} blocks per wall second (real time needs "
          f"{1180.0 * 6.0 / args.block_deg:.0f}); CPU ms per block:")
    print("\n".join(cpu_table(per_block, args.block_deg)))


if __name__ == "__main__":
    main()
