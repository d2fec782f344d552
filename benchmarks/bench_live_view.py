"""What the live view costs the node graph: RTF of the physics + the recorder (full profile, as ``bench up``
records) without and with the live view, a Foxglove client connected and subscribed to every channel.

    .venv/bin/python benchmarks/bench_live_view.py [--cycles 40] [--block-deg 10] [--repeat 3]
                                                   [--modes recorder,node,node-raw]

Modes: ``recorder`` = the recorder serves what it records (``--live``: what ``bench up --live`` runs);
``node`` = the ``live_view`` node beside it (best-effort subscriptions of its own, raw + per-degree channels);
``node-raw`` = that node with the raw channels only. RTF = simulated time / the dyno's block-exchange wall time
(bench_graph.py's measure). Runs alternate without / with, to share the machine's noise. The client stands for
the Foxglove app, which would run on another machine; here it shares the bench's cores, so by default it is
``FrameCounter`` (subscribes to every channel and counts the frames, ~3 µs of CPU a frame, its thread under
SCHED_IDLE); ``--client tornado`` takes the tests' tornado client at nice +10 instead (~75 µs a frame).
Prints figures; asserts nothing.
"""
from __future__ import annotations

import argparse
import copy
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
    """One graph run of the physics and the recorder; ``live``: "" (no live view), "recorder", "node" or
    "node-raw" (see the module doc)."""
    from bench_graph import dyno_lockstep
    from foxglove_client import FoxgloveClient, FrameCounter

    from bench_bringup import graph, launcher
    from sim_core.run import snapshot

    run_dir = Path(tempfile.mkdtemp(dir=tmp))
    snap = snapshot.save(snapshot.take(plant), run_dir / "snapshot.pkl")
    n_blocks = cycles * 720 // plant.K
    client, port = None, None
    if live:
        port = _free_port()
        client = (FrameCounter(port, run_timeout_s=600, sched_idle=True) if client_kind == "counter" else
                  FoxgloveClient(port, None, run_timeout_s=600, nice=10))
        client.start()
    nodes = graph.physics_nodes() + [graph.recorder_node([], "full", port if live == "recorder" else None)]
    if live.startswith("node"):
        nodes.append(graph.live_view_node(port, flatten=live == "node"))
    recording = launcher.Recording(run_dir / "bag", {})
    run = launcher.launch_graph(nodes, snap, n_blocks, recording=recording, log_dir=run_dir)
    if not run.ok:
        raise RuntimeError({n: run.stderr[n][-500:] for n, rc in run.returncodes.items() if rc})
    _, wall = dyno_lockstep(run.stderr["dyno"])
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
    ap.add_argument("--modes", default="recorder,node", help="runs with the live view, alternated with runs "
                    "without it: recorder, node, node-raw (module doc)")
    args = ap.parse_args()
    plant = plant_at(1180.0, 75.0, args.block_deg)
    what = {"none": "physics + recorder", "recorder": "+ the recorder's live view + client",
            "node": "+ live view node (raw + per-degree) + client", "node-raw": "+ live view node (raw) + client"}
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
        costs = [1 - w / wo for w, wo in zip(rtf[mode], rtf["none"])]
        print(f"median RTF without {base:.3f}, {what[mode]} {b:.3f}: cost {100 * (base - b) / base:+.1f} % of RTF "
              f"(run by run: median {100 * statistics.median(costs):+.1f} %, {mean_interval(costs)})")


def mean_interval(costs: list[float]) -> str:
    """'mean +x.x % (95 %: a .. b)' of the run-by-run costs, Student's t (single runs spread by +-10 % here)."""
    from scipy import stats

    mean = statistics.fmean(costs)
    if len(costs) < 2:
        return f"mean {100 * mean:+.1f} %"
    half = stats.t.ppf(0.975, len(costs) - 1) * statistics.stdev(costs) / len(costs) ** 0.5
    return f"mean {100 * mean:+.1f} % (95 %: {100 * (mean - half):+.1f} .. {100 * (mean + half):+.1f} %)"


if __name__ == "__main__":
    main()
