"""``bench run SCENARIO.yaml [--set key=value ...] [--out DIR] [--analyse]``: run a scenario in-process.

``--set`` names (see ``sim_core.run.scenario_config``): scenario keys bare (``speed_rpm=1250``, ``load_pct=100``,
``block_deg=1``, ``ramp_time_s=0.5``); engine parameters as ``<engine.yaml section>.<key>``
(``engine.prechamber_diameter_m=0.045``, ``fuel_pump.static_timing_deg=150``).  Values are parsed as YAML.
Progress (one line per engine cycle) goes to stderr; the run directory is described in ``bench_reports.run_io``.
"""
from __future__ import annotations

import math
import sys
import time
from pathlib import Path

HELP = "run a scenario (steady state or load ramp) in-process and write its results"


def add_arguments(p) -> None:
    p.add_argument("scenario", help="scenario YAML file (config/scenarios/*.yaml)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key (speed_rpm=1250) or an engine parameter "
                        "(engine.prechamber_diameter_m=0.045); repeatable")
    p.add_argument("--out", metavar="DIR", help="output directory (default ./runs/<scenario file stem>)")
    p.add_argument("--analyse", action="store_true", help="also run the second-law analysis on the result")
    p.add_argument("--quiet", "-q", action="store_true", help="no per-cycle progress lines")


def _progress(quiet: bool):
    t0 = time.perf_counter()

    def report(phase: str, n: int, s: dict, residual: float) -> None:
        if quiet:
            return
        res = "-" if not math.isfinite(residual) else f"{residual:.2e}"
        print(f"[{time.perf_counter() - t0:7.1f} s] {phase:9s} cycle {n:4d}  speed {s['speed_rpm']:7.1f} rpm  "
              f"imep {s['imep_bar']:6.2f} bar  torque {s['torque_nm']:7.1f} N m  boost {s['boost_bar']:5.3f} bar  "
              f"rack {s['rack_mm']:6.3f} mm  residual {res}", file=sys.stderr, flush=True)

    return report


def run(args) -> int:
    from bench_reports.run_io import write_run
    from sim_core.config import ConfigError
    from sim_core.run.scenario_config import load_scenario
    from sim_core.run.scenarios import run_scenario

    path = Path(args.scenario)
    if not path.exists():
        raise ConfigError(f"scenario file not found: {path}")
    loaded = load_scenario(path, args.overrides)
    out = Path(args.out) if args.out else Path("runs") / path.stem
    print(f"bench run: {path} ({loaded.scenario.kind}, K = {loaded.scenario.block_deg} deg) -> {out}",
          file=sys.stderr)
    try:
        result = run_scenario(loaded, _progress(args.quiet))
    except ConfigError:
        raise
    except (ArithmeticError, RuntimeError, ValueError) as exc:   # the physics failed (e.g. the shaft stalled)
        print(f"bench run: the run failed: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    write_run(out, result)
    from bench_reports.cycle_plots import plot_cycles
    from bench_reports.run_io import read_cycles

    figure = plot_cycles(read_cycles(out), out / "cycles.png", f"bench run {path.name} ({loaded.scenario.kind})")
    last = result.last
    print(f"bench run: {'converged' if result.last_converged else 'NOT converged'}; last cycle: "
          f"{last['speed_rpm']:.1f} rpm, {last['torque_nm']:.1f} N m, {last['power_kw']:.1f} kW, "
          f"bmep {last['bmep_bar']:.2f} bar, bsfc {last['bsfc_g_per_kwh']:.1f} g/kWh, boost "
          f"{last['boost_bar']:.3f} bar, T/C {last['tc_speed_rpm']:.0f} rpm, rack {last['rack_mm']:.3f} mm "
          f"({result.wall_s:.1f} s)", file=sys.stderr)
    for note in result.notes:
        print(f"bench run: note: {note}", file=sys.stderr)
    print(f"bench run: cycle-by-cycle figure {figure}", file=sys.stderr)
    print(out)
    if args.analyse:
        if result.transient_from_cycle is not None:
            _transient(out, result, path.name)
        return _analyse(out)
    return 0


def _transient(out: Path, result, name: str) -> None:
    """Per-cycle second law of the transient (``transient.csv``, Figs. 11-13) from the plant's trace."""
    from bench_reports.transient import write_transient
    from sim_core.second_law.plant_balance import balance_of_plant_trace, engine_cycle_rows
    from sim_core.second_law.transient import analyse_plant_trace

    rows = analyse_plant_trace(result.plant).rows()
    plant_rows = engine_cycle_rows(balance_of_plant_trace(result.plant, result.loaded.engine))
    speed = [(int(c["cycle"]), float(c["speed_rpm"])) for c in result.plant.cycles
             if c["cycle"] >= result.transient_from_cycle]
    paths = write_transient(out, rows, speed, f"{name}:", plant_rows=plant_rows)
    print(f"bench run: transient second law: {len(rows)} cylinder cycles, {len(plant_rows)} plant-wide engine "
          f"cycles -> {paths[0]}", file=sys.stderr)


def _analyse(out: Path) -> int:
    """Second-law analysis of the run directory (``bench analyse``)."""
    import argparse

    from bench import cmd_analyse

    parser = argparse.ArgumentParser(prog="bench analyse")
    cmd_analyse.add_arguments(parser)
    return int(cmd_analyse.run(parser.parse_args([str(out)])) or 0)
