"""``bench analyse RUN_DIR | BAG [--out DIR]``: second-law analysis of a run written by ``bench run`` or of a
graph bag recorded by ``bench up``.

RUN_DIR: reads the per-degree cylinder records (results.npz), runs sim_core.second_law.availability on every
cylinder, prints the availability table per chamber and cylinder (last complete cycle of each cylinder, engine
mean), and writes ``RUN_DIR/availability.json`` and the figures (like the paper's Figs. 4-7) to
``RUN_DIR/availability/``; with the shaft and air-path records and ``config.yaml`` also the plant-wide
balance of the last recorded engine cycle (``availability.json`` key ``plant``, table printed;
sim_core.second_law.plant_balance).

BAG (a rosbag2 folder or its .mcap file): decodes every ``/cylinder_<i>/state`` block with rosbags (no rclpy),
analyses the whole run per cycle (``sim_core.second_law.transient``) and writes, to ``--out`` (default
``<bag>_analysis`` beside the bag), the same table, ``availability.json`` and figures of the last complete
cycles, plus ``transient.csv`` and the Figs. 11-13-like figures (``transient/``, ``bench_reports.transient``);
the plant-wide balance per engine cycle is the analyser node's ``/analyser/plant_cycle`` (``plant_transient.csv``,
``availability.json`` key ``plant``: the last one).
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

HELP = "second-law (availability) analysis of a bench run directory: table, availability.json, figures"
READS_FILES = True   # a truncated or garbage input: one line of error, exit 2 (bench.cli)

ROWS = (("work_pct", "work"), ("heat_loss_pct", "heat loss"), ("irreversibility_pct", "irreversibility"),
        ("main_irreversibility_pct", "  main chamber"), ("pre_irreversibility_pct", "  prechamber"),
        ("main_irreversibility_share_pct", "main share of irreversibility"),
        ("prechamber_irreversibility_share_pct", "prechamber share of irrev."),
        ("main_heat_loss_pct", "heat loss, main chamber"), ("pre_heat_loss_pct", "heat loss, prechamber"),
        ("prechamber_heat_loss_share_pct", "prechamber share of heat loss"),
        ("combustion_irreversibility_estimate_pct", "  combustion (estimate, sec. 8)"),
        ("throat_flow_availability_pct", "throat flow availability"),
        ("throat_flow_availability_gross_pct", "  gross (sum of |per degree|)"),
        ("exhaust_pct", "exhaust (leaving the cylinders)"), ("cycle_closure_pct", "cycle closure (sum dA)"),
        ("entropy_route_mismatch_pct", "entropy-route mismatch (% of I)"))


def add_arguments(p) -> None:
    p.add_argument("run_dir", metavar="RUN_DIR|BAG", help="a directory written by bench run, or a bag of bench up")
    p.add_argument("--out", metavar="DIR", help="output directory for a bag (default <bag>_analysis)")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")


def is_bag(path: Path) -> bool:
    return path.suffix == ".mcap" or (path.is_dir() and (path / "metadata.yaml").exists()
                                      and not (path / "results.npz").exists())


def run(args) -> int:
    from sim_core.config import ConfigError

    run_dir = Path(args.run_dir)
    if is_bag(run_dir):
        return _analyse_bag(run_dir, args)
    from bench_reports.run_io import read_cylinder_records
    from sim_core.second_law.availability import analyse_run

    if not (run_dir / "results.npz").exists():
        raise ConfigError(f"run_dir = {str(run_dir)!r}: no results.npz (not a bench run directory, or "
                          f"record_cycles = 0) and no bag (metadata.yaml or .mcap)")
    records = read_cylinder_records(run_dir)
    analysis = analyse_run(records.values())
    return _report(analysis, run_dir, run_dir, args.no_figures, _run_dir_plant(run_dir))


def _run_dir_plant(run_dir: Path) -> dict | None:
    """The plant balance of the last recorded engine cycle of a run directory (None without the records)."""
    from bench_reports.run_io import read_per_degree
    from sim_core.run.scenario_config import load_scenario
    from sim_core.second_law.plant_balance import (PlantBalanceParams, balance_blocks, blocks_from_per_degree,
                                                   lead_block_from_per_degree)

    pd = read_per_degree(run_dir)
    if not (run_dir / "config.yaml").exists() or "shaft.time_s" not in pd or "air.intake_p_pa" not in pd:
        return None
    loaded = load_scenario(run_dir / "config.yaml")
    blocks = blocks_from_per_degree(pd, loaded.scenario.block_deg)
    balances = balance_blocks(blocks, PlantBalanceParams.from_engine(loaded.engine),
                              prev=lead_block_from_per_degree(pd, loaded.scenario.block_deg))
    return balances[-1] if balances else None


def _analyse_bag(bag: Path, args) -> int:
    from bench_reports.transient import analyse_bag, write_transient

    folder = bag.parent if bag.suffix == ".mcap" else bag
    out = Path(args.out) if args.out else folder.parent / f"{folder.name}_analysis"
    transient, speed, plant_rows = analyse_bag(folder)
    rows = transient.rows()
    paths = write_transient(out, rows, speed, f"{folder.name}:", figures=not args.no_figures, plant_rows=plant_rows)
    print(f"bench analyse: {bag}: {len(rows)} cylinder cycles, {len(plant_rows)} plant-wide engine cycles -> "
          f"{paths[0]}", file=sys.stderr)
    return _report(transient.run_analysis(), bag, out, args.no_figures, plant_rows[-1] if plant_rows else None)


PLANT_ROWS = (("fuel_availability_injected_pct", "fuel (injected)"), ("brake_work_pct", "brake work"),
              ("friction_pct", "friction"), ("heat_loss_pct", "heat loss, cylinder walls"),
              ("exhaust_manifold_heat_loss_pct", "heat loss, exhaust manifold"),
              ("aftercooler_heat_pct", "heat to the aftercooler coolant"),
              ("exhaust_to_ambient_pct", "exhaust to ambient (after the turbine)"),
              ("exhaust_fuel_chemical_pct", "unburned fuel in the exhaust"),
              ("plant_irreversibility_pct", "irreversibility, plant total"),
              ("cylinder_irreversibility_pct", "  cylinders"), ("intake_manifold_irreversibility_pct", "  intake manifold"),
              ("exhaust_manifold_irreversibility_pct", "  exhaust manifold"),
              ("compressor_irreversibility_pct", "  compressor"), ("aftercooler_irreversibility_pct", "  aftercooler"),
              ("turbine_irreversibility_pct", "  turbine"), ("turbocharger_friction_pct", "  T/C bearings"),
              ("stored_change_pct", "stored change"), ("closure_pct", "closure"))


def print_plant(plant: dict, file=None) -> None:
    """The plant-wide balance table (% of the injected fuel availability of the engine cycle)."""
    file = file or sys.stdout
    fuel = plant["fuel_availability_injected_j"]
    print(f"Plant-wide availability balance, engine cycle {plant['start_deg']:.0f}-{plant['end_deg']:.0f} deg "
          f"(% of the injected fuel availability, {fuel / 1e3:.2f} kJ)", file=file)
    for key, label in PLANT_ROWS:
        v = 100.0 if key == "fuel_availability_injected_pct" else plant.get(key, float("nan"))
        print(f"{label:40s}{v:9.3f}", file=file)


def _report(analysis, source: Path, out: Path, no_figures: bool, plant: dict | None = None) -> int:
    summary = analysis.summary()
    summary["plant"] = plant
    if not summary["cylinders"]:
        print(f"bench analyse: {source}: no complete cylinder cycle in the recorded degrees", file=sys.stderr)
        return 1
    out.mkdir(parents=True, exist_ok=True)
    (out / "availability.json").write_text(json.dumps(summary, indent=2, default=float) + "\n")
    cyls = summary["cylinders"]
    print(f"Second-law analysis of {source} (% of injected fuel chemical availability, last complete cycle)")
    print(f"{'':34s}" + "".join(f"  cyl {c}" for c in cyls) + "    mean")
    for key, label in ROWS:
        vals = [cyls[c].get(key, float("nan")) for c in cyls]
        print(f"{label:34s}" + "".join(f"{v:7.2f}" for v in vals) + f"{summary['engine'].get(key, float('nan')):8.2f}")
    if plant:
        print_plant(plant)
    if not no_figures:
        from bench_reports.availability_plots import plot_availability

        paths = plot_availability(analysis, out / "availability")
        print(f"figures: {len(paths)} PNG files in {out / 'availability'}")
    return 0
