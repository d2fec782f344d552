"""One study point: what ``bench run SCENARIO --set ... --analyse`` computes, as a function (no subprocess).

``run_point(task)`` loads the scenario with the point's overrides (``sim_core.run.scenario_config.load_scenario``),
runs it (``sim_core.run.scenarios.run_scenario``), writes the run directory (``bench_reports.run_io.write_run``),
reads its per-degree cylinder records back and runs the second-law analysis on them
(``sim_core.second_law.availability.analyse_run``), exactly as ``bench run --analyse`` does.  It returns a
``PointResult``: the run summary, the availability summary (engine mean and cylinder 1, last complete cycle)
and the per-degree curves the study figures need (cylinder 1, last complete cycle).  It never raises: a failed
point comes back with ``ok = False`` and its error, so the other points are not lost.

The function is what the executors ship to worker processes (local pool or Dask workers); it imports the
physics inside, so a worker pays the import once.
"""
from __future__ import annotations

import functools
import hashlib
import json
import tempfile
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

POINT_FORMAT = "bench-study-point-1"   # bump when what a point stores changes (invalidates cached points)

CURVE_NAMES = ("phi_deg", "main_irreversibility_cum_j", "pre_irreversibility_cum_j", "main_fuel_cum_j",
               "pre_fuel_cum_j", "main_p_bar", "pre_p_bar", "main_t_k", "pre_t_k")


CODE_PACKAGES = ("sim_core", "bench_studies", "bench_reports")   # the code that computes and stores a point


@functools.lru_cache(maxsize=1)
def code_hash() -> str:
    """Hash of the code that computes a point: the path and bytes of every ``.py`` file of ``CODE_PACKAGES``
    (this checkout's, as imported). A point cached by other code is another point, never reused."""
    import importlib

    h = hashlib.sha256()
    for name in CODE_PACKAGES:
        root = Path(importlib.import_module(name).__file__).parent
        for path in sorted(root.rglob("*.py")):
            h.update(f"{name}/{path.relative_to(root).as_posix()}\0".encode())
            h.update(path.read_bytes())
    return h.hexdigest()


def point_key(config_hash: str, code: str | None = None) -> str:
    """Content address of a point: the resolved input's hash (scenario keys + every engine section), the point
    format and the code (``code_hash()``), so a point with the same resolved input computed by the same code is
    the same point whatever its spec or order, and a physics change computes it anew."""
    return hashlib.sha256(f"{POINT_FORMAT}:{config_hash}:{code or code_hash()}".encode()).hexdigest()[:20]


@dataclass(frozen=True)
class PointTask:
    """What a worker needs to compute one point."""

    index: int
    key: str
    scenario: str            # absolute path of the base scenario file
    overrides: tuple         # ``--set`` assignments
    run_dir: str | None = None   # where the full run directory goes (None: a temporary one, dropped)


@dataclass
class PointResult:
    """A computed point (``ok``) or a failed one (``error`` says why)."""

    index: int
    key: str
    ok: bool
    error: str = ""
    summary: dict = field(default_factory=dict)        # summary.json of the run
    availability: dict = field(default_factory=dict)   # engine mean of the last complete cycles (% and J)
    cylinder_1: dict = field(default_factory=dict)     # cylinder 1, last complete cycle
    curves: dict = field(default_factory=dict)         # name -> np.ndarray (CURVE_NAMES), cylinder 1
    wall_s: float = 0.0
    cache: bool = True     # False: the failure was the executor's (worker died), not the point's: retry it


def cylinder_curves(analysis, records, cylinder: int = 1) -> dict:
    """Per-degree curves of ``cylinder``'s last complete cycle: cumulative main- and prechamber
    irreversibility and burned-fuel availability [J] and the chambers' pressure [bar] and temperature [K].

    The analysis' per-degree terms of a run start at the second recorded sample (the first one is only the
    start state), so term j belongs to the degree that ends at record sample j + 1.
    """
    from sim_core.second_law.terms import paper_axis_deg

    last = analysis.last_cycles().get(cylinder)
    if last is None:
        return {}
    rates = analysis.rates[cylinder]
    idx = np.flatnonzero(rates.cycle == last.cycle)
    rec = records[cylinder]
    phi = rates.crank_angle_deg[idx]
    if len(idx) != 720 or not np.array_equal(paper_axis_deg(rec.crank_angle_deg[idx + 1]), phi):
        raise RuntimeError(f"cylinder {cylinder}: per-degree terms and records do not line up")
    t = last.terms
    return {
        "phi_deg": phi.astype(np.float64),
        "main_irreversibility_cum_j": np.cumsum(t.main.irreversibility),
        "pre_irreversibility_cum_j": np.cumsum(t.pre.irreversibility),
        "main_fuel_cum_j": np.cumsum(t.main.fuel),
        "pre_fuel_cum_j": np.cumsum(t.pre.fuel),
        "main_p_bar": rec.main_p_pa[idx + 1] / 1e5,
        "pre_p_bar": rec.pre_p_pa[idx + 1] / 1e5,
        "main_t_k": rec.main_t_k[idx + 1].astype(np.float64),
        "pre_t_k": rec.pre_t_k[idx + 1].astype(np.float64),
    }


def _compute(task: PointTask, run_dir: Path) -> PointResult:
    from bench_reports.run_io import read_cylinder_records, write_run
    from sim_core.run.scenario_config import load_scenario
    from sim_core.run.scenarios import run_scenario
    from sim_core.second_law.availability import analyse_run

    loaded = load_scenario(task.scenario, task.overrides)
    result = run_scenario(loaded)
    write_run(run_dir, result)
    summary = json.loads((run_dir / "summary.json").read_text())
    records = read_cylinder_records(run_dir)
    if not records:
        raise RuntimeError("no per-degree records (record_cycles = 0): nothing to analyse")
    analysis = analyse_run(records.values())
    avail = analysis.summary()
    if not avail["cylinders"]:
        raise RuntimeError("no complete cylinder cycle in the recorded degrees (record_cycles too small)")
    (run_dir / "availability.json").write_text(json.dumps(avail, indent=2, default=float) + "\n")
    return PointResult(task.index, task.key, True, summary=summary, availability=dict(avail["engine"]),
                       cylinder_1=dict(avail["cylinders"].get(1, {})),
                       curves=cylinder_curves(analysis, records, 1))


def run_point(task: PointTask) -> PointResult:
    """Compute one point; never raises (a failure is a PointResult with ok = False and the error)."""
    t0 = time.perf_counter()
    try:
        if task.run_dir is not None:
            out = _compute(task, Path(task.run_dir))
        else:
            with tempfile.TemporaryDirectory(prefix="bench-study-") as tmp:
                out = _compute(task, Path(tmp) / "run")
    except Exception as exc:     # noqa: BLE001 -- any failure of a point is reported, not raised
        tb = traceback.extract_tb(exc.__traceback__)
        where = f" (at {Path(tb[-1].filename).name}:{tb[-1].lineno})" if tb else ""
        out = PointResult(task.index, task.key, False, error=f"{type(exc).__name__}: {exc}{where}")
    out.wall_s = time.perf_counter() - t0
    return out


def headline(r: PointResult) -> dict:
    """The three figures a study reports per variant (engine mean, last complete cycle): prechamber share of
    the irreversibilities [% of the cylinder total], total irreversibility [% of the injected fuel
    availability] and the share of the burned fuel that burned in the prechamber [%]."""
    a = r.availability
    return {"prechamber_irreversibility_share_pct": a.get("prechamber_irreversibility_share_pct"),
            "irreversibility_pct": a.get("irreversibility_pct"),
            "prechamber_fuel_share_pct": a.get("pre_fuel_availability_pct_burned")}


__all__ = ["headline", "PointTask", "PointResult", "run_point", "point_key", "code_hash", "cylinder_curves",
           "CURVE_NAMES", "POINT_FORMAT"]
