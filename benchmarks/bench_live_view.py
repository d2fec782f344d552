"""What the live view costs the node graph: RTF without and with ``bench_nodes.live_view`` (a Foxglove client
connected and subscribed to every channel, raw and per-degree).

    .venv/bin/python benchmarks/bench_live_view.py [--cycles 40] [--block-deg 10] [--repeat 3] [--modes raw,flatten]

RTF = simulated time / the dyno's block-exchange wall time (bench_graph.py's measure). Runs alternate
without / with, to share the machine's noise. The client stands for the Foxglove app, which would run on
another machine; here it shares the bench's cores, so by default it is ``FrameCounter`` (subscribes to every
channel and counts the frames, ~3 µs of CPU a frame, its thread under SCHED_IDLE); ``--client tornado`` takes
the tests' tornado client at nice +10 instead (~75 µs a frame: most of what the first figures of
docs/performance.md charged to the live view). Prints figures; asserts nothing.
"""
from __future__ import annotations

import argparse
import copy
import re
import socket
import statistics
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "helpers"))
sys.path.insert(0, str(ROOT / "benchmarks"))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run_once(plant, cycles: int, live: str, tmp: Path, client_kind: str = "counter") -> tuple[float, int]:
    """One graph run; ``live``: "" (no live view), "raw" or "flatten" (raw + per-degree channels)."""
    from foxglove_client import FoxgloveClient, FrameCounter

    from bench_bringup import graph, launcher
    from sim_core.run import snapshot

    run_dir = Path(tempfile.mkdtemp(dir=tmp))
    snap = snapshot.save(snapshot.take(plant), run_dir / "snapshot.pkl")
    n_blocks = cycles * 720 // plant.K
    nodes, client = graph.physics_nodes(), None
    if live:
        port = _free_port()
        client = (FrameCounter(port, run_timeout_s=600, sched_idle=True) if client_kind == "counter" else
                  FoxgloveClient(port, None, run_timeout_s=600, nice=10))
        client.start()
        nodes.append(graph.live_view_node(port, flatten=live == "flatten"))
    run = launcher.launch_graph(nodes, snap, n_blocks, log_dir=run_dir)
    if not run.ok:
        raise RuntimeError({n: run.stderr[n][-500:] for n, rc in run.returncodes.items() if rc})
    wall = float(re.search(r"lockstep: dyno \d+ blocks in ([0-9.]+) s", run.stderr["dyno"]).group(1))
    ref = copy.deepcopy(plant)
    t0 = float(ref.prev.shaft.time_s[-1])
    ref.run_blocks(n_blocks)
    received = 0
    if client is not None:
        client.join(timeout=30)
        received = client.received
    return (float(ref.prev.shaft.time_s[-1]) - t0) / wall, received


def main() -> None:
    from bench_graph import plant_at

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=40, help="engine cycles a run (a short run is mostly start-up: "
                    "the live view discovers the topics while the first blocks go)")
    ap.add_argument("--block-deg", type=int, default=10)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--client", choices=("counter", "tornado"), default="counter",
                    help="the frame counter under SCHED_IDLE, or the tests' tornado client at nice +10")
    ap.add_argument("--modes", default="raw,flatten", help="runs with the live view, alternated with runs "
                    "without it: raw (raw channels), flatten (raw + per-degree)")
    args = ap.parse_args()
    plant = plant_at(1180.0, 75.0, args.block_deg)
    what = {"none": "graph", "raw": "graph + live view (raw channels) + client",
            "flatten": "graph + live view (raw + per-degree) + client"}
    modes = ["none"] + [m for m in args.modes.split(",") if m != "none"]
    rtf = {m: [] for m in modes}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeat):
            for mode in modes:
                r, n = run_once(plant, args.cycles, "" if mode == "none" else mode, Path(tmp), args.client)
                rtf[mode].append(r)
                print(f"  K = {args.block_deg}  {what[mode]:48s} RTF {r:6.3f}"
                      + (f"   ({n} messages to the client)" if mode != "none" else ""), flush=True)
    base = statistics.median(rtf["none"])
    for mode in modes[1:]:
        b = statistics.median(rtf[mode])
        paired = statistics.median(1 - w / wo for w, wo in zip(rtf[mode], rtf["none"]))
        print(f"median RTF without {base:.3f}, {what[mode]} {b:.3f}: cost {100 * (base - b) / base:+.1f} % of RTF "
              f"(median of the {len(rtf[mode])} run-by-run costs {100 * paired:+.1f} %)")


if __name__ == "__main__":
    main()
