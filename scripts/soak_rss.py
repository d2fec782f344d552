#!/usr/bin/env python3
"""A long graph run that reports every node's memory and the recorder's lag (issue 13: "nothing lost").

    .venv/bin/python scripts/soak_rss.py [--cycles 2000] [--scenario config/scenarios/load_ramp.yaml]
                                          [--domain N] [--out DIR] [--keep-bag]

Runs ``bench up SCENARIO --cycles N`` (full recording profile), samples every node process's resident set size
(VmRSS of /proc/PID/status, the process found by its ``__node:=NAME`` argument) every ``--period`` s, and
listens to the recorder's lag topic (``/recorder/lag``, docs/reliability.md). Reports, per node, the RSS after
warm-up (the first sample once the graph reached ``--warmup`` of its final block, 20 % by default) and at the
end (the last sample at which every node was still running), the growth in %, and whether it is below
``--max-growth-pct`` (5 %); and the recorder's lag over the run (max and percentiles of blocks behind, of sim
seconds behind and of messages unwritten), and how long each node ran on after the physics stopped (an
observer draining a backlog, the recorder closing the bag). Writes the figures to ``DIR/soak_rss.json``; the bag is deleted
at the end unless ``--keep-bag`` (a full-profile bag is about 3 MB per engine cycle).
Exit code: 0 if every node's growth is below the limit and bench up succeeded, 1 otherwise.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def rss_kib(pid: int) -> int | None:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except (OSError, ValueError):
        return None
    return None


def descendants(root: int) -> list[int]:
    """PIDs below ``root`` (children, grandchildren, ...), from /proc/*/stat."""
    parent: dict[int, int] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
                parent[int(entry)] = int(stat.rsplit(")", 1)[1].split()[1])
            except (OSError, ValueError, IndexError):
                continue
    out, frontier = [], [root]
    while frontier:
        p = frontier.pop()
        kids = [c for c, pp in parent.items() if pp == p]
        out += kids
        frontier += kids
    return out


def node_name(pid: int) -> str | None:
    try:
        args = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
    except OSError:
        return None
    for a in args:
        if a.startswith(b"__node:="):
            return a.split(b"=", 1)[1].decode()
    if b"physics_all" in args:
        return "physics"
    return None


class LagListener:
    """Collects the recorder's lag reports (a thread spinning its own rclpy context)."""

    def __init__(self, topic: str) -> None:
        self.reports: list[tuple[float, dict]] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, args=(topic,), daemon=True)
        self.error = ""

    def start(self) -> None:
        self._thread.start()

    def _run(self, topic: str) -> None:
        try:
            import rclpy
            from diagnostic_msgs.msg import DiagnosticArray
            from rclpy.executors import SingleThreadedExecutor

            context = rclpy.Context()
            rclpy.init(context=context)
            node = rclpy.create_node("soak_rss_lag_listener", context=context)

            def on_lag(msg) -> None:
                for status in msg.status:
                    self.reports.append((time.monotonic(), {kv.key: kv.value for kv in status.values}))

            node.create_subscription(DiagnosticArray, topic, on_lag, 100)
            executor = SingleThreadedExecutor(context=context)
            executor.add_node(node)
            while not self._stop.is_set():
                executor.spin_once(timeout_sec=0.2)
            node.destroy_node()
            rclpy.try_shutdown(context=context)
        except Exception as exc:   # the report says the lag is missing and why
            self.error = f"{type(exc).__name__}: {exc}"

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=10)


def percentile(values: list[float], q: float) -> float:
    if not values:
        return float("nan")
    s = sorted(values)
    return s[min(len(s) - 1, int(round(q / 100 * (len(s) - 1))))]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--cycles", type=int, default=2000, help="engine cycles of the run (default 2000)")
    p.add_argument("--scenario", default="config/scenarios/load_ramp.yaml")
    p.add_argument("--domain", type=int, default=int(os.environ.get("ROS_DOMAIN_ID", "0") or 0))
    p.add_argument("--out", type=Path, default=None, help="work folder (default /tmp/soak_rss_<time>)")
    p.add_argument("--period", type=float, default=1.0, help="RSS sampling period [s] (default 1)")
    p.add_argument("--warmup", type=float, default=0.2, help="fraction of the final block after which the "
                   "warm-up sample is taken (default 0.2)")
    p.add_argument("--max-growth-pct", type=float, default=5.0)
    p.add_argument("--keep-bag", action="store_true")
    args = p.parse_args(argv)
    if args.cycles < 1:
        p.error(f"--cycles = {args.cycles}: must be >= 1")
    if not 0 < args.warmup < 1:
        p.error(f"--warmup = {args.warmup}: must be in (0, 1)")
    out = args.out or Path(f"/tmp/soak_rss_{time.strftime('%Y%m%d_%H%M%S')}")
    out.mkdir(parents=True, exist_ok=True)
    bag = out / "bag"
    env = dict(os.environ, ROS_DOMAIN_ID=str(args.domain))
    os.environ["ROS_DOMAIN_ID"] = str(args.domain)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    lag = LagListener("/recorder/lag")
    lag.start()
    cmd = [sys.executable, "-m", "bench", "up", args.scenario, "--cycles", str(args.cycles), "--out", str(bag),
           "--domain", str(args.domain), "--quiet"]
    t0 = time.monotonic()
    log = open(out / "bench_up.log", "w")
    proc = subprocess.Popen(cmd, cwd=REPO, env=env, stdout=log, stderr=subprocess.STDOUT)
    samples: list[tuple[float, dict[str, int]]] = []   # (t, {node: RSS KiB})
    try:
        while proc.poll() is None:
            pids = {}
            for pid in descendants(proc.pid):
                name = node_name(pid)
                if name is not None:
                    pids[name] = pid
            rss = {n: r for n, pid in pids.items() if (r := rss_kib(pid)) is not None}
            if rss:
                samples.append((time.monotonic(), rss))
            time.sleep(args.period)
    finally:
        if proc.poll() is None:
            proc.terminate()
        proc.wait()
        log.close()
        lag.stop()
    wall_s = time.monotonic() - t0
    names = sorted({n for _, s in samples for n in s})
    reports = lag.reports

    def newest(rep) -> int:
        return int(rep[1].get("newest_block", "-1"))

    final_block = max((newest(r) for r in reports), default=-1)
    if final_block > 0:
        t_warm = next(t for t, r in reports if int(r.get("newest_block", "-1")) >= args.warmup * final_block)
    else:   # no lag reports: the same fraction of the run's wall time
        t_warm = t0 + args.warmup * wall_s
    full = [(t, s) for t, s in samples if set(s) == set(names)]
    warm = next(((t, s) for t, s in full if t >= t_warm), None)
    end = full[-1] if full else None
    nodes = {}
    ok = proc.returncode == 0 and warm is not None and end is not None and warm[0] < end[0]
    for n in names:
        if warm is None or end is None:
            break
        a, b = warm[1][n], end[1][n]
        growth = 100.0 * (b - a) / a
        peak = max(s[n] for t, s in samples if n in s and t >= warm[0])
        nodes[n] = {"rss_warm_kib": a, "rss_end_kib": b, "rss_peak_after_warmup_kib": peak,
                    "growth_pct": round(growth, 2), "ok": growth < args.max_growth_pct}
        ok = ok and growth < args.max_growth_pct
    # RSS at fixed fractions of the run (by the newest block), to tell a plateau from a steady growth
    def at_fraction(f: float):
        if final_block <= 0:
            return None
        t_f = next((t for t, r in reports if int(r.get("newest_block", "-1")) >= f * final_block), None)
        return next(((t, s) for t, s in full if t_f is not None and t >= t_f), None)

    profile = {}
    for f in (0.1, 0.2, 0.4, 0.6, 0.8, 1.0):
        hit = end if f == 1.0 else at_fraction(f)
        if hit is not None:
            profile[f"{int(f * 100)}%"] = {n: hit[1][n] for n in names}
    for n in nodes:
        half = at_fraction(0.5)
        if half is not None and end is not None:
            nodes[n]["growth_second_half_pct"] = round(100.0 * (end[1][n] - half[1][n]) / half[1][n], 2)
    # how long each node ran on once the physics had stopped (the dyno's last sample): an observer's backlog,
    # the recorder's close (the canonical rewrite)
    last_seen = {n: max(t for t, s in samples if n in s) for n in names}
    after_physics = {n: round(last_seen[n] - last_seen["dyno"], 1) for n in names} if "dyno" in last_seen else {}
    during = [r for _, r in reports]
    lag_blocks = [float(r["lag_blocks"]) for r in during if "lag_blocks" in r]
    lag_s = [float(r["lag_sim_s"]) for r in during if "lag_sim_s" in r]
    unwritten = [float(r["unwritten_messages"]) for r in during if "unwritten_messages" in r]
    last = during[-1] if during else {}
    summary = {
        "command": " ".join(cmd), "cycles": args.cycles, "bench_up_exit": proc.returncode, "wall_s": round(wall_s, 1),
        "samples": len(samples), "final_block": final_block,
        "warmup_sample_s": round(warm[0] - t0, 1) if warm else None, "end_sample_s": round(end[0] - t0, 1) if end else None,
        "nodes": nodes, "max_growth_pct": args.max_growth_pct,
        "recorder_lag": {"reports": len(during), "listener_error": lag.error,
                         "lag_blocks": {"max": max(lag_blocks, default=None), "p50": percentile(lag_blocks, 50),
                                        "p95": percentile(lag_blocks, 95)},
                         "lag_sim_s": {"max": max(lag_s, default=None), "p50": percentile(lag_s, 50),
                                       "p95": percentile(lag_s, 95)},
                         "unwritten_messages": {"max": max(unwritten, default=None), "p50": percentile(unwritten, 50),
                                                "p95": percentile(unwritten, 95)},
                         "recorder_max": {k: last.get(k) for k in ("max_lag_blocks", "max_lag_sim_s",
                                                                    "max_unwritten_messages")}},
        "rss_kib_at_fraction_of_run": profile, "ran_after_physics_s": after_physics,
        "ok": ok,
    }
    (out / "soak_rss.json").write_text(json.dumps(summary, indent=2) + "\n")
    (out / "soak_rss_samples.json").write_text(json.dumps(
        {"t0": t0, "rss_kib": [[round(t - t0, 2), s] for t, s in samples],
         "lag": [[round(t - t0, 2), r] for t, r in reports]}) + "\n")
    print(f"soak_rss: bench up --cycles {args.cycles}: exit {proc.returncode}, {wall_s:.0f} s wall, "
          f"{len(samples)} RSS samples, final block {final_block}")
    print(f"{'node':16s} {'RSS warm MiB':>12s} {'RSS end MiB':>12s} {'growth %':>9s} {'2nd half %':>10s}")
    for n, v in nodes.items():
        print(f"{n:16s} {v['rss_warm_kib'] / 1024:12.1f} {v['rss_end_kib'] / 1024:12.1f} {v['growth_pct']:9.2f}"
              f" {v.get('growth_second_half_pct', float('nan')):10.2f}"
              f"{'' if v['ok'] else '  FAIL (limit ' + str(args.max_growth_pct) + ' %)'}")
    print("RSS MiB at a fraction of the run: " + "; ".join(
        f"{k}: " + ", ".join(f"{n} {v / 1024:.0f}" for n, v in row.items()) for k, row in profile.items()))
    print("ran on after the physics stopped (s): " + ", ".join(
        f"{n} {v:g}" for n, v in after_physics.items() if v > 0))
    rl = summary["recorder_lag"]
    print(f"recorder lag over {rl['reports']} reports: blocks max {rl['lag_blocks']['max']} "
          f"(p50 {rl['lag_blocks']['p50']}, p95 {rl['lag_blocks']['p95']}); sim s max {rl['lag_sim_s']['max']}; "
          f"unwritten messages max {rl['unwritten_messages']['max']}"
          + (f"; listener error: {lag.error}" if lag.error else ""))
    print(f"soak_rss: {'OK' if ok else 'FAILED'}; figures in {out / 'soak_rss.json'}")
    if not args.keep_bag and bag.exists():
        shutil.rmtree(bag)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
