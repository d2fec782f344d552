"""What the live view costs the node graph: RTF without and with ``bench_nodes.live_view`` (a Foxglove client
connected and subscribed to every channel, raw and per-degree).

    .venv/bin/python benchmarks/bench_live_view.py [--cycles 8] [--block-deg 10] [--repeat 2]

RTF = simulated time / the dyno's block-exchange wall time (bench_graph.py's measure). Runs alternate
without / with, to share the machine's noise. The client runs in this process at nice +10 (the Foxglove app
would run on another machine). Prints figures; asserts nothing.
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


def run_once(plant, cycles: int, live: str, tmp: Path) -> tuple[float, int]:
    """One graph run; ``live``: "" (no live view), "raw" or "flatten" (raw + per-degree channels)."""
    from foxglove_client import FoxgloveClient

    from bench_bringup import graph, launcher
    from sim_core.run import snapshot

    run_dir = Path(tempfile.mkdtemp(dir=tmp))
    snap = snapshot.save(snapshot.take(plant), run_dir / "snapshot.pkl")
    n_blocks = cycles * 720 // plant.K
    nodes, client = graph.physics_nodes(), None
    if live:
        port = _free_port()
        client = FoxgloveClient(port, None, run_timeout_s=600, nice=10)   # the app would run elsewhere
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
    ap.add_argument("--cycles", type=int, default=8)
    ap.add_argument("--block-deg", type=int, default=10)
    ap.add_argument("--repeat", type=int, default=2)
    args = ap.parse_args()
    plant = plant_at(1180.0, 75.0, args.block_deg)
    modes = {"": "graph", "raw": "graph + live view (raw channels) + client",
             "flatten": "graph + live view (raw + per-degree) + client"}
    rtf = {m: [] for m in modes}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeat):
            for mode, what in modes.items():
                r, n = run_once(plant, args.cycles, mode, Path(tmp))
                rtf[mode].append(r)
                print(f"  K = {args.block_deg}  {what:48s} RTF {r:6.3f}" + (f"   ({n} messages to the client)"
                                                                            if mode else ""), flush=True)
    base = statistics.median(rtf[""])
    for mode in ("raw", "flatten"):
        b = statistics.median(rtf[mode])
        print(f"median RTF without {base:.3f}, {modes[mode]} {b:.3f}: cost {100 * (base - b) / base:+.1f} % of RTF")


if __name__ == "__main__":
    main()
