"""Finished points of a study, content-addressed: ``<study dir>/points/<key>/``.

A point's directory holds ``point.json`` (status, error, run summary, availability summaries) and
``curves.npz`` (the per-degree curves of cylinder 1), plus the point's full run directory ``run/`` when the
run was kept.  ``point.json`` is written last and atomically (temporary file + rename), so a point is either
finished or absent: an interrupted study restarted on the same directory reruns only the points without one.
Everything is read back from these files when the study is gathered, so a fresh point and a cached one give
the same ``study.csv``.
"""
from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from bench_studies.point import PointResult


def clean(v):
    """JSON-safe copy: numpy scalars to Python, non-finite floats to None."""
    if isinstance(v, dict):
        return {str(k): clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [clean(x) for x in v]
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        v = float(v)
        return v if math.isfinite(v) else None
    return v


class PointCache:
    """The ``points/`` directory of a study."""

    def __init__(self, study_dir: str | Path):
        self.root = Path(study_dir) / "points"

    def dir(self, key: str) -> Path:
        return self.root / key

    def run_dir(self, key: str) -> Path:
        return self.dir(key) / "run"

    def load(self, key: str) -> PointResult | None:
        """The finished point of this key, or None."""
        d = self.dir(key)
        try:
            data = json.loads((d / "point.json").read_text())
        except (FileNotFoundError, json.JSONDecodeError):
            return None
        curves = {}
        if data.get("ok") and (d / "curves.npz").exists():
            with np.load(d / "curves.npz") as z:
                curves = {k: z[k] for k in z.files}
        return PointResult(int(data.get("index", -1)), key, bool(data.get("ok")), data.get("error", ""),
                           data.get("summary", {}), data.get("availability", {}), data.get("cylinder_1", {}),
                           curves, float(data.get("wall_s") or 0.0))

    def store(self, result: PointResult, values: dict, overrides) -> None:
        d = self.dir(result.key)
        d.mkdir(parents=True, exist_ok=True)
        if result.curves:
            tmp = d / f"curves.{os.getpid()}.tmp.npz"
            np.savez_compressed(tmp, **result.curves)
            os.replace(tmp, d / "curves.npz")
        record = {"key": result.key, "index": result.index, "ok": result.ok, "error": result.error,
                  "values": values, "overrides": list(overrides), "wall_s": result.wall_s,
                  "summary": result.summary, "availability": result.availability, "cylinder_1": result.cylinder_1}
        tmp = d / f"point.{os.getpid()}.tmp"
        tmp.write_text(json.dumps(clean(record), indent=1) + "\n")
        os.replace(tmp, d / "point.json")


__all__ = ["PointCache", "clean"]
