"""Compute time of the in-process plant per engine cycle (6 cylinders, 1 deg CA output) at 1500 rpm.

Prints milliseconds of compute per engine cycle and the ratio to real time (one cycle at 1500 rpm lasts
80 ms) for K = 1, 10, 60 and 720 (--blocks), with the delivery map or the injection line
(--fuel-models map moc: both in the same run, and their ratio); with --substeps instead the cylinders'
integration sub-steps per cylinder-cycle and the kernel's time per sub-step (--set key=value: a config change,
e.g. cylinder.min_substeps_combustion=2).  No assertions.
Usage: python benchmarks/bench_plant.py [--cycles N] [--blocks K ...] [--substeps [--set KEY=VALUE ...]]
"""
from __future__ import annotations

import argparse
import sys
import time
from collections import defaultdict
from contextlib import contextmanager
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from sim_core.run.scenario_config import load_scenario  # noqa: E402
from sim_core.run.scenarios import build_plant  # noqa: E402

SPEED_RPM = 1500.0
CYCLE_MS = 60.0 / SPEED_RPM * 2 * 1e3   # real time of one engine cycle


def _plant(block_deg: int, fuel_model: str, sets: tuple[str, ...] = ()):
    loaded = load_scenario(Path(__file__).resolve().parent.parent / "config/scenarios/steady.yaml",
                           [f"speed_rpm={SPEED_RPM}", "load_pct=75", f"block_deg={block_deg}", "record_cycles=1",
                            f"fuel_pump.model={fuel_model}", *sets])
    plant = build_plant(loaded.engine, loaded.scenario)
    plant.c.dyno.hold_speed(SPEED_RPM * 3.141592653589793 / 30.0)
    return plant


def measure_models(block_deg: int, cycles: int, warm: int, repeats: int, models) -> tuple[dict, dict]:
    """Best-of-``repeats`` ms per engine cycle of each fuel model, wall and process CPU time ({model: ms} each);
    the models' timings are interleaved round by round, so a load change on a shared machine hits them alike."""
    plants = {m: _plant(block_deg, m) for m in models}
    for plant in plants.values():
        plant.run_cycles(warm)                 # numba compilation, start-up transient
    best = {m: float("inf") for m in models}
    best_cpu = {m: float("inf") for m in models}
    for _ in range(repeats):
        for m, plant in plants.items():
            t0, c0 = time.perf_counter(), time.process_time()
            plant.run_cycles(cycles)
            best[m] = min(best[m], (time.perf_counter() - t0) / cycles)
            best_cpu[m] = min(best_cpu[m], (time.process_time() - c0) / cycles)
    return {m: dt * 1e3 for m, dt in best.items()}, {m: dt * 1e3 for m, dt in best_cpu.items()}


def measure(block_deg: int, cycles: int, warm: int = 2, repeats: int = 1, model: str = "map") -> tuple[float, float]:
    """(wall ms per engine cycle, x real time) of one fuel model: the row of ``make bench`` (run_all.py)."""
    wall, _cpu = measure_models(block_deg, cycles, warm, repeats, (model,))
    return wall[model], CYCLE_MS / wall[model]


@contextmanager
def _timers(*targets):
    """Wall time [s] per label of the calls to ``module.name`` for each (module, name, label) while inside: the
    functions are wrapped with a timer and put back on exit."""
    spent: dict[str, float] = defaultdict(float)
    saved = [(module, name, getattr(module, name)) for module, name, _ in targets]
    for (module, name, f), (_, _, label) in zip(saved, targets):
        def wrapper(*a, _f=f, _label=label, **kw):
            t0 = time.perf_counter()
            try:
                return _f(*a, **kw)
            finally:
                spent[_label] += time.perf_counter() - t0
        setattr(module, name, wrapper)
    try:
        yield spent
    finally:
        for module, name, f in reversed(saved):
            setattr(module, name, f)


def breakdown(block_deg: int, cycles: int, warm: int = 2) -> dict[str, float]:
    """Where the in-process plant's time goes: wall ms per engine cycle of the cylinder kernel, the cylinders'
    Python around it, the pump, the dyno and the air path (timers around sim_core.run.schedule's calls and the
    kernel), and the plant's own bookkeeping (the rest: block records, cycle summaries). The timers add a few
    microseconds per call, so the total is slightly above ``measure``'s."""
    from sim_core.cylinder import kernel
    from sim_core.run import schedule

    plant = _plant(block_deg, "map")
    plant.run_cycles(warm)
    with _timers((kernel, "run_block", "kernel"), (schedule, "step_cylinder", "cylinders"),
                 (schedule, "step_pump", "fuel pump + governor"), (schedule, "step_dyno", "dyno"),
                 (schedule, "step_airpath", "air path")) as spent:
        t0 = time.perf_counter()
        plant.run_cycles(cycles)
        total = time.perf_counter() - t0
    ms = {k: v / cycles * 1e3 for k, v in spent.items()}
    out = {"cylinder kernel (6 calls a block)": ms["kernel"], "cylinders, Python around the kernel":
           ms["cylinders"] - ms["kernel"]}
    out.update({k: ms[k] for k in ("fuel pump + governor", "dyno", "air path")})
    out["plant bookkeeping (records, cycle summaries)"] = total / cycles * 1e3 - sum(
        ms[k] for k in ("cylinders", "fuel pump + governor", "dyno", "air path"))
    return out


def substeps(block_deg: int, cycles: int, sets: tuple[str, ...] = (), warm: int = 2) -> tuple[float, float]:
    """Integration sub-steps per cylinder-cycle (``Cylinder.substeps_last_block`` summed) and the kernel's wall
    time per sub-step [us], map model, ``sets`` applied to the config."""
    from sim_core.cylinder import kernel

    plant = _plant(block_deg, "map", sets)
    plant.run_cycles(warm)
    n_sub = 0
    with _timers((kernel, "run_block", "kernel")) as spent:
        for _ in range(cycles * 720 // block_deg):
            plant.step()
            n_sub += sum(c.substeps_last_block for c in plant.c.cylinders)
    return n_sub / (6 * cycles), spent["kernel"] * 1e6 / max(n_sub, 1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--cycles", type=int, default=10)
    ap.add_argument("--warm", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3, help="report the best of this many timings")
    ap.add_argument("--blocks", type=int, nargs="+", default=(1, 10, 60, 720), metavar="K",
                    help="block sizes to time (deg)")
    ap.add_argument("--fuel-models", nargs="+", default=("map",), choices=("map", "moc"),
                    help="fuel_pump.model(s) to time (both: also their ratio, same run)")
    ap.add_argument("--substeps", action="store_true", help="sub-steps per cylinder-cycle and time per sub-step")
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                    help="--substeps: a config change (repeatable)")
    args = ap.parse_args()
    if args.substeps:
        for k in args.blocks:
            n, us = substeps(k, args.cycles, tuple(args.sets), args.warm)
            print(f"K = {k:3d} deg{' ' + ' '.join(args.sets) if args.sets else ''}: {n:7.0f} sub-steps per "
                  f"cylinder-cycle, kernel {us:6.3f} us per sub-step, {n * us * 1e-3:6.3f} ms per cylinder-cycle")
        return
    print(f"in-process plant at {SPEED_RPM:.0f} rpm (real time: {CYCLE_MS:.0f} ms per engine cycle; "
          f"best of {args.repeats} x {args.cycles} cycles after {args.warm} warm-up, one process)")
    for k in args.blocks:
        times, cpu = measure_models(k, args.cycles, args.warm, args.repeats, args.fuel_models)
        for model, ms in times.items():
            label = f", fuel {model}" if len(times) > 1 else ""
            print(f"K = {k:2d} deg{label}: {ms:8.2f} ms compute per engine cycle, {CYCLE_MS / ms:6.1f} x faster "
                  f"than real time (process CPU time {cpu[model]:.2f} ms)")
        if len(times) == 2:
            print(f"K = {k:2d} deg: moc / map = {times['moc'] / times['map']:.3f} (wall), "
                  f"{cpu['moc'] / cpu['map']:.3f} (process CPU time: the figure to trust on a shared machine)")


if __name__ == "__main__":
    main()
