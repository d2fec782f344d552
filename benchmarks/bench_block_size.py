"""How far a block size K moves the load ramp from K = 1 (issue 12, target 1: a K that reaches real time must
stay within 0.1 % of K = 1 in speed, torque and pmax per cycle over the transient).

    .venv/bin/python benchmarks/bench_block_size.py [K ...]

Runs config/scenarios/load_ramp.yaml in process at each K and at K = 1, each from its own initial state, and
prints the largest per-cycle relative difference over the transient cycles (and the cycle where it occurs).
Prints figures; asserts nothing.
"""
from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

FIGURES = ("speed_rpm", "torque_nm", "pmax_main_bar")
BOUND_PCT = 0.1          # issue 12's criterion for a larger default K


def transient_cycles(block_deg: int) -> list[dict]:
    """The transient cycles' summaries of the in-process load ramp at ``block_deg``."""
    from sim_core.run.scenario_config import load_scenario
    from sim_core.run.scenarios import run_scenario

    result = run_scenario(load_scenario(ROOT / "config/scenarios/load_ramp.yaml", [f"block_deg={block_deg}"]))
    return result.plant.cycles[result.transient_from_cycle:]


def worst_difference(cycles: list[dict], reference: list[dict]) -> dict[str, tuple[float, int]]:
    """{figure: (max over cycles of |x / x_ref - 1| in %, transient cycle index where it occurs)}."""
    out = {}
    for key in FIGURES:
        diffs = [abs(c[key] / r[key] - 1.0) * 100.0 for c, r in zip(cycles, reference)]
        worst = max(range(len(diffs)), key=diffs.__getitem__)
        out[key] = (diffs[worst], worst)
    return out


def describe(block_deg: int, worst: dict[str, tuple[float, int]]) -> str:
    parts = ", ".join(f"{k} {v:.3f} % (cycle {c})" for k, (v, c) in worst.items())
    within = all(v <= BOUND_PCT for v, _ in worst.values())
    return f"K = {block_deg} vs K = 1, load ramp, max per transient cycle: {parts}: " + (
        f"within {BOUND_PCT} %" if within else f"NOT within {BOUND_PCT} %")


def main(argv: list[str] | None = None) -> None:
    ks = [int(k) for k in (argv if argv is not None else sys.argv[1:])] or [10, 60]
    reference = transient_cycles(1)
    for k in ks:
        print(describe(k, worst_difference(transient_cycles(k), reference)), flush=True)


if __name__ == "__main__":
    main()
