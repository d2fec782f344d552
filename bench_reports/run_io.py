"""A run directory written by ``bench run`` (and read back by ``bench analyse`` and the tests).

Files:

``summary.json``        the last engine cycle's figures (speed_rpm, load_pct, torque_nm, power_kw, bmep_bar,
                        bsfc_g_per_kwh, boost_bar [absolute intake manifold pressure], tc_speed_rpm, rack_mm,
                        converged ...), the steady-state and equilibrium details, config hashes, git revision;
                        ``plant_second_law``: the plant-wide availability balance of the last recorded engine
                        cycle (``sim_core.second_law.plant_balance``; needs record_cycles >= 2), every term in J
                        and in % of the injected fuel availability
``cycles.csv``          one row per engine cycle (720 deg of engine angle), every cycle of the run
                        (``phase`` = steady | transient); columns are ``sim_core.run.plant.CYCLE_FIELDS`` plus
                        per-cylinder imep, fuel and peak pressures
``cylinder_cycles.csv`` one row per cylinder cycle (phi 0 -> 720 of that cylinder)
``per_degree.csv``      compact per-degree channels of the last ``record_cycles`` engine cycles
``results.npz``         every field of every block record of those cycles, per degree, named
                        ``shaft.<field>``, ``air.<field>``, ``pump.<field>``, ``cyl<i>.<field>``, plus ``theta_deg``
``trace.npz``           (transients) the compact per-degree channels of the whole transient
``config.yaml``         the resolved input: scenario keys and every engine section (re-runnable)
"""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import yaml

from sim_core.config import to_dict
from sim_core.run.plant import compact_channels
from sim_core.run.provenance import git_revision

if TYPE_CHECKING:
    from sim_core.records import CylinderOutput

SUMMARY_KEYS = ("speed_rpm", "torque_nm", "power_kw", "bmep_bar", "imep_bar", "fmep_bar", "bsfc_g_per_kwh",
                "boost_bar", "exhaust_bar", "tc_speed_rpm", "compressor_pressure_ratio", "air_kg_s", "rack_mm",
                "fuel_mg_per_cyl", "pmax_main_bar", "pmax_pre_bar", "load_torque_nm", "friction_torque_nm",
                "mass_closure_rel")



def _clean(v):
    if isinstance(v, (np.floating, float)):
        v = float(v)
        return v if math.isfinite(v) else None
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, dict):
        return {k: _clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_clean(x) for x in v]
    return v


def _write_csv(path: Path, rows: list[dict]) -> None:
    if not rows:
        path.write_text("")
        return
    keys = list(rows[0])
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(keys)
        for r in rows:
            w.writerow([_fmt(r.get(k)) for k in keys])


def _fmt(v):
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    return v


def _write_columns_csv(path: Path, cols: dict[str, np.ndarray]) -> None:
    names = [k for k, v in cols.items() if v.ndim == 1]
    data = np.column_stack([cols[k] for k in names]) if names else np.zeros((0, 0))
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.9g")


def summary_dict(result) -> dict:
    sc = result.scenario
    last = result.last
    out = {k: last.get(k) for k in SUMMARY_KEYS}
    # load_pct: % of the full-load torque at the speed of the last cycle (the dyno's curve)
    dyno = result.plant.c.dyno
    w = last["speed_rpm"] * math.pi / 30.0
    out["load_pct"] = 100.0 * last["torque_nm"] / dyno.full_load_torque(w)
    out["load_pct_requested"] = sc.target_load_pct if sc.kind == "load_ramp" else sc.load_pct
    out["converged"] = bool(result.last_converged)
    out["cycle"] = last["cycle"]
    out["kind"] = sc.kind
    out["block_deg"] = sc.block_deg
    out["steady"] = {
        "converged": bool(result.converged), "cycles": result.steady_cycles,
        "residual": result.steady_residual, "speed_rpm": result.steady["speed_rpm"],
        "load_pct": sc.load_pct, **{k: result.steady.get(k) for k in SUMMARY_KEYS},
    }
    out["equilibrium"] = result.equilibrium
    if result.transient_from_cycle is not None:
        out["transient"] = {"from_cycle": result.transient_from_cycle, "cycles": sc.transient_cycles,
                            "final_residual": result.final_residual}
    out["pmax_main_bar_per_cylinder"] = [last[f"pmax_main_bar_{i}"] for i in range(1, 7)]
    out["pmax_pre_bar_per_cylinder"] = [last[f"pmax_pre_bar_{i}"] for i in range(1, 7)]
    out["fuel_mg_per_cylinder"] = [last[f"fuel_mg_{i}"] for i in range(1, 7)]
    out["max_abs_mass_closure_rel"] = max(abs(c["mass_closure_rel"]) for c in result.plant.cycles)
    out["config_hash"] = result.loaded.hash
    out["engine_config_hash"] = result.loaded.engine_hash
    out["git_revision"] = git_revision()
    out["scenario_file"] = result.loaded.path
    out["wall_time_s"] = result.wall_s
    out["notes"] = list(result.notes)
    from sim_core.second_law.plant_balance import balance_of_plant_records

    balances = balance_of_plant_records(result.plant, result.loaded.engine)
    out["plant_second_law"] = balances[-1] if balances else None
    return _clean(out)


def write_run(out_dir: str | Path, result) -> Path:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    plant = result.plant
    start_tr = result.transient_from_cycle
    rows = []
    for c in plant.cycles:
        phase = "transient" if start_tr is not None and c["cycle"] >= start_tr else "steady"
        rows.append({"phase": phase, **c})
    _write_csv(out / "cycles.csv", rows)
    _write_csv(out / "cylinder_cycles.csv", plant.cylinder_cycles)
    blocks = plant.recorded_blocks()
    if blocks:
        _write_columns_csv(out / "per_degree.csv", compact_channels(blocks))
        full = {**plant.per_degree(), **plant.record_lead_per_degree()}
        cmds = plant.injection_commands()
        if cmds:
            full["injection.commands"] = np.array(
                [[c.cylinder, c.cycle, c.start_deg, c.duration_deg, c.mass_kg, c.mean_dp_pa, c.rack_mm,
                  c.speed_rpm] for c in cmds])
        np.savez_compressed(out / "results.npz", **full)
    if start_tr is not None:
        np.savez_compressed(out / "trace.npz", **plant.trace())
    (out / "config.yaml").write_text(yaml.safe_dump(
        {**to_dict(result.scenario), **result.loaded.engine.to_dict()}, sort_keys=False))
    summary = summary_dict(result)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return out


def read_per_degree(run_dir: str | Path) -> dict[str, np.ndarray]:
    with np.load(Path(run_dir) / "results.npz") as z:
        return {k: z[k] for k in z.files}


def read_cycles(run_dir: str | Path, name: str = "cycles.csv") -> list[dict]:
    with (Path(run_dir) / name).open() as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        for k, v in r.items():
            try:
                r[k] = float(v)
            except (TypeError, ValueError):
                pass
    return rows


def read_cylinder_records(run_dir: str | Path) -> dict[int, CylinderOutput]:
    """The recorded per-degree cylinder records of a run (``results.npz``), one CylinderOutput per cylinder
    spanning the recorded cycles (what ``sim_core.second_law.availability.analyse_run`` takes)."""
    from dataclasses import fields

    from sim_core.records import CylinderOutput

    pd = read_per_degree(run_dir)
    out = {}
    for i in range(1, 7):
        kw = {}
        for f in fields(CylinderOutput):
            key = f"cyl{i}.{f.name}"
            if f.name == "cylinder":
                kw[f.name] = i
            elif key in pd:
                kw[f.name] = pd[key]
        if "crank_angle_deg" in kw:
            out[i] = CylinderOutput(**kw)
    return out
