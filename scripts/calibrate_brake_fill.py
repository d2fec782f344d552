"""Calibrate the brake's fill time constant (config/engine.yaml ``dyno.fill_time_constant_s``).

Criterion (MODEL.md 6, issue 11): after the 0.2 s lever ramp of config/scenarios/load_ramp.yaml (10 -> 75 %
of full-load torque at 1180 rpm) the absorbed torque builds over tens of engine cycles; the target is that it
reaches 90 % of its change ``--cycles`` (default 20) engine cycles after the ramp starts. The brake alone is
simulated at the held speed (sim_core.drivetrain.brake_response), with the dead time, drain time constant and
load cell of config/engine.yaml; the fill time constant is found by bisection and printed (nothing is
written: copy the value into engine.yaml with its provenance comment).

Usage: python scripts/calibrate_brake_fill.py [--cycles 20] [--set dyno.fill_dead_time_s=0.1 ...]
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from sim_core.drivetrain.brake_response import load_build_cycles  # noqa: E402
from sim_core.run.scenario_config import load_scenario  # noqa: E402

RAMP = Path(__file__).resolve().parent.parent / "config" / "scenarios" / "load_ramp.yaml"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=float, default=20.0, help="target engine cycles to 90 %% of the change")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="scenario/engine override")
    a = ap.parse_args(argv)
    loaded = load_scenario(RAMP, a.set)
    sc, p = loaded.scenario, loaded.engine.dyno

    def cycles(tau):
        q = dataclasses.replace(p, fill_time_constant_s=tau)
        return load_build_cycles(q, sc.speed_rpm, sc.load_pct, sc.target_load_pct, sc.ramp_time_s)

    lo, hi = 0.01, 10.0
    if not cycles(lo) < a.cycles < cycles(hi):
        print(f"target {a.cycles} cycles is outside [{cycles(lo):.2f}, {cycles(hi):.2f}] for tau in [{lo}, {hi}] s")
        return 1
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if cycles(mid) < a.cycles else (lo, mid)
    tau = 0.5 * (lo + hi)
    print(f"fill_time_constant_s = {tau:.4f} s gives {cycles(tau):.2f} cycles "
          f"(dead time {p.fill_dead_time_s} s, ramp {sc.ramp_time_s} s, {sc.load_pct} -> {sc.target_load_pct} % "
          f"at {sc.speed_rpm} rpm); the configured {p.fill_time_constant_s} s gives "
          f"{cycles(p.fill_time_constant_s):.2f} cycles")
    for t in (0.5, 1.0, 2.0):
        print(f"  tau {t:4.1f} s -> {cycles(t):6.2f} cycles")
    return 0


if __name__ == "__main__":
    sys.exit(main())
