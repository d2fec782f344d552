"""Running a study: plan the points, reuse the finished ones, run the rest, gather, draw.

``run_study(spec, out_dir, workers=..., cluster=...)``:

1. **plan**: every point's scenario is loaded with its overrides (validated as ``bench run --set`` would);
   its content address is ``point_key(loaded.hash)`` (scenario keys + every engine section + the code).  A point whose
   overrides are refused is a failed point (its ConfigError is the error); if every point is refused the
   study is refused (the ConfigError is raised: exit 2 in the CLI).  Points with the same resolved input run
   once.
2. **reuse**: points with a finished ``points/<key>/point.json`` are not run again (failed ones only with
   ``retry_failed``).
3. **run** the rest: serially (``workers = 1``), on a local process pool (``workers > 1``) or on the Dask
   cluster at ``cluster``; each point is cached as soon as it finishes; progress with ETA on stderr.
4. **gather** from the cache: ``study.csv`` (one row per point: swept values ``sweep.<key>``, status, error, every run-summary
   key and every availability key, engine mean ``availability.*`` and cylinder 1 ``cylinder_1.*``) and
   ``study.json`` (the same per point, nested, with the overrides and wall times); then the figures.

``study.csv`` depends only on the points' resolved inputs, not on the executor, the order of completion or
what was cached (wall times and the git revision are left out of it; they are in ``study.json``).
"""
from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import TextIO

from bench_studies.cache import PointCache, clean
from bench_studies.point import PointResult, PointTask, point_key
from bench_studies.spec import StudyPoint, StudySpec
from sim_core.config import ConfigError

CSV_LEFT_OUT = ("wall_time_s", "git_revision", "scenario_file")   # run-dependent, not results


@dataclass
class PlannedPoint:
    point: StudyPoint
    key: str | None                 # None: the overrides were refused
    error: str = ""


@dataclass
class StudyOutcome:
    """What a study produced: the points in order with their results, and the files written."""

    spec: StudySpec
    out_dir: Path
    points: list = field(default_factory=list)     # [(StudyPoint, PointResult)]
    ran: int = 0                                   # points computed by this call
    reused: int = 0                                # finished points taken from the cache
    files: list = field(default_factory=list)

    @property
    def failed(self) -> list:
        return [(p, r) for p, r in self.points if not r.ok]


def plan(spec: StudySpec) -> list[PlannedPoint]:
    from sim_core.run.scenario_config import load_scenario

    planned, errors = [], []
    for pt in spec.points():
        try:
            loaded = load_scenario(spec.scenario, pt.overrides)
        except ConfigError as exc:
            planned.append(PlannedPoint(pt, None, f"ConfigError: {exc}"))
            errors.append(exc)
            continue
        planned.append(PlannedPoint(pt, point_key(loaded.hash)))
    if planned and len(errors) == len(planned):
        raise ConfigError(f"{spec.source or spec.name}: every point is refused; the first: {errors[0]}")
    return planned


def run_study(spec: StudySpec, out_dir: str | Path, workers: int = 1, cluster: str | None = None,
              retry_failed: bool = False, keep_runs: bool = True, figures: bool = True,
              stream: TextIO | None = None) -> StudyOutcome:
    from bench_studies.executors import Progress, run_dask, run_pool, run_serial

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cache = PointCache(out)
    planned = plan(spec)
    results: dict[str, PointResult] = {}
    todo: dict[str, PlannedPoint] = {}
    for pp in planned:
        if pp.key is None or pp.key in results or pp.key in todo:
            continue
        hit = cache.load(pp.key)
        if hit is not None and (hit.ok or not retry_failed):
            results[pp.key] = hit
        else:
            todo[pp.key] = pp
    outcome = StudyOutcome(spec, out, reused=len(results))
    progress = Progress(len(results) + len(todo), len(results), stream)
    tasks = [PointTask(pp.point.index, key, spec.scenario, pp.point.overrides,
                       str(cache.run_dir(key)) if keep_runs and cluster is None else None)
             for key, pp in todo.items()]

    def on_done(result: PointResult) -> None:
        pp = todo[result.key]
        if result.cache:
            cache.store(result, pp.point.values, pp.point.overrides)
            result = cache.load(result.key) or result      # gather what a restart would read
        results[result.key] = result
        outcome.ran += 1
        progress.update(pp.point.label, result)

    if cluster:
        run_dask(tasks, cluster, on_done)
    elif workers > 1 and len(tasks) > 1:
        run_pool(tasks, min(workers, len(tasks)), on_done)
    else:
        run_serial(tasks, on_done)

    for pp in planned:
        r = results.get(pp.key) if pp.key else None
        if r is None:
            r = PointResult(pp.point.index, "", False, error=pp.error or "not run")
        outcome.points.append((pp.point, r))
    outcome.files += gather(outcome)
    if figures:
        from bench_studies.figures import plot_study

        outcome.files += plot_study(outcome, out / "figures")
    return outcome


# ------------------------------------------------------------------------------------------- gathering
def flatten(tree: dict, prefix: str = "") -> dict:
    """Nested dicts to dotted keys; lists to ``key.1 .. key.n``; notes joined by ``; ``."""
    flat = {}
    for k, v in tree.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            flat.update(flatten(v, name + "."))
        elif isinstance(v, (list, tuple)):
            if name.endswith("notes"):
                flat[name] = "; ".join(str(x) for x in v)
            else:
                flat.update({f"{name}.{i}": x for i, x in enumerate(v, 1)})
        else:
            flat[name] = v
    return flat


def point_row(spec: StudySpec, pt: StudyPoint, r: PointResult) -> dict:
    row = {"point": pt.index, **{f"sweep.{k}": v for k, v in pt.values.items()}, "status": "ok" if r.ok else "failed", "error": r.error, "key": r.key}
    summary = {k: v for k, v in r.summary.items() if k not in CSV_LEFT_OUT}
    row.update(flatten(summary))
    row.update(flatten(r.availability, "availability."))
    row.update(flatten(r.cylinder_1, "cylinder_1."))
    return row


def _cell(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    return v


def gather(outcome: StudyOutcome) -> list[Path]:
    spec, out = outcome.spec, outcome.out_dir
    rows = [point_row(spec, p, r) for p, r in outcome.points]
    columns: dict[str, None] = {}
    for row in rows:
        columns.update(dict.fromkeys(row))
    with (out / "study.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(list(columns))
        for row in rows:
            w.writerow([_cell(row.get(c)) for c in columns])
    doc = {"name": spec.name, "title": spec.title, "spec": spec.source, "scenario": spec.scenario,
           "mode": spec.mode, "keys": list(spec.keys), "fixed": dict(spec.fixed),
           "points": [{"point": p.index, "values": p.values, "overrides": list(p.overrides), "key": r.key,
                       "status": "ok" if r.ok else "failed", "error": r.error, "wall_s": r.wall_s,
                       "summary": r.summary, "availability": r.availability, "cylinder_1": r.cylinder_1}
                      for p, r in outcome.points]}
    (out / "study.json").write_text(json.dumps(clean(doc), indent=1) + "\n")
    return [out / "study.csv", out / "study.json"]


__all__ = ["run_study", "plan", "gather", "flatten", "StudyOutcome", "PlannedPoint"]
