"""Study files (``config/studies/*.yaml``): typed, validated on load, expanded into points.

A study file::

    name: prechamber_diameter            # default: the file's stem
    title: "Prechamber diameter (Fig. 8)"
    scenario: config/scenarios/steady.yaml   # the base scenario (absolute, relative to the current
                                             # directory, or to the repository root)
    set:                                 # fixed overrides for every point (as `bench run --set`)
      load_pct: 75
    grid:                                # swept keys; every combination (cartesian product) ...
      engine.prechamber_diameter_m: [0.043578, 0.060]
    # zip: {...}                         # ... or paired lists of equal length (point i = i-th of each)
    figures: [irreversibility, trends]   # irreversibility (Figs. 8-10), trends, map (Fig. 2-like)

Keys are ``--set`` names (``sim_core.run.scenario_config``): scenario keys bare (``speed_rpm``, ``load_pct``),
engine parameters as ``<engine.yaml section>.<key>``.  A list of values may be written as
``{start: 10, stop: 100, step: 10}`` (stop included when it falls on the step) or
``{start: 0.043, stop: 0.060, num: 4}`` (evenly spaced, both ends included).
"""
from __future__ import annotations

import itertools
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sim_core.config import REPO_ROOT, ConfigError, read_yaml

FIGURES = ("irreversibility", "trends", "map")
TOP_KEYS = ("name", "title", "scenario", "set", "grid", "zip", "figures")


@dataclass(frozen=True)
class SweepAxis:
    """One swept key and its values, in the order the points take them."""

    key: str
    values: tuple


@dataclass(frozen=True)
class StudyPoint:
    """One point of a study: its index, the swept values (key -> value) and the ``--set`` overrides that
    make it from the base scenario (the fixed ``set`` ones first, then the swept ones)."""

    index: int
    values: dict
    overrides: tuple

    @property
    def label(self) -> str:
        return ", ".join(f"{k}={_fmt(v)}" for k, v in self.values.items())


@dataclass(frozen=True)
class StudySpec:
    """A validated study file: base scenario, fixed overrides, swept axes (grid or zip), figures."""

    name: str
    title: str
    scenario: str                 # resolved absolute path of the base scenario file
    fixed: tuple                  # ((key, value), ...)
    mode: str                     # "grid" | "zip"
    axes: tuple                   # (SweepAxis, ...)
    figures: tuple = field(default=("irreversibility", "trends"))
    source: str = ""

    @property
    def keys(self) -> tuple:
        return tuple(a.key for a in self.axes)

    def points(self) -> list[StudyPoint]:
        """Every point, in a fixed order (grid: the last key varies fastest)."""
        if self.mode == "grid":
            combos = itertools.product(*(a.values for a in self.axes))
        else:
            combos = zip(*(a.values for a in self.axes))
        fixed = tuple(f"{k}={_yaml_value(v)}" for k, v in self.fixed)
        out = []
        for i, combo in enumerate(combos):
            values = dict(zip(self.keys, combo))
            swept = tuple(f"{k}={_yaml_value(v)}" for k, v in values.items())
            out.append(StudyPoint(i, values, fixed + swept))
        return out


def _fmt(v: Any) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


def _yaml_value(v: Any) -> str:
    """A scalar as ``--set`` parses it (YAML): JSON text of numbers, booleans and strings is valid YAML."""
    if isinstance(v, float) and not math.isfinite(v):
        raise ConfigError(f"value {v!r}: must be finite")
    return json.dumps(v)


def _resolve_path(raw: str, where: str) -> Path:
    p = Path(raw)
    for cand in ([p] if p.is_absolute() else [Path.cwd() / p, REPO_ROOT / p]):
        if cand.exists():
            return cand.resolve()
    raise ConfigError(f"{where} = {raw!r}: scenario file not found (relative paths: to the current directory "
                      f"or the repository root)")


def _expand_values(raw: Any, where: str) -> tuple:
    if isinstance(raw, list):
        values = tuple(raw)
    elif isinstance(raw, dict):
        unknown = sorted(set(raw) - {"start", "stop", "step", "num"})
        if unknown:
            raise ConfigError(f"{where}.{unknown[0]}: unknown key (a range is start, stop and step or num)")
        if "start" not in raw or "stop" not in raw or ("step" in raw) == ("num" in raw):
            raise ConfigError(f"{where} = {raw!r}: a range needs start, stop and exactly one of step, num")
        start, stop = raw["start"], raw["stop"]
        for k in ("start", "stop"):
            if not isinstance(raw[k], (int, float)) or isinstance(raw[k], bool):
                raise ConfigError(f"{where}.{k} = {raw[k]!r}: must be a number")
        if "num" in raw:
            n = raw["num"]
            if not isinstance(n, int) or isinstance(n, bool) or n < 1:
                raise ConfigError(f"{where}.num = {n!r}: must be an integer >= 1")
            values = tuple(float(start) if n == 1 else start + (stop - start) * i / (n - 1) for i in range(n))
        else:
            step = raw["step"]
            if not isinstance(step, (int, float)) or isinstance(step, bool) or step == 0 \
                    or (stop - start) * step < 0:
                raise ConfigError(f"{where}.step = {step!r}: must be a non-zero number going from start to stop")
            n = int(math.floor((stop - start) / step + 1e-9)) + 1
            values = tuple(start + i * step for i in range(n))
            if all(isinstance(x, int) for x in (start, step)):
                values = tuple(int(v) for v in values)
    else:
        raise ConfigError(f"{where} = {raw!r}: must be a list of values or a range {{start, stop, step|num}}")
    if not values:
        raise ConfigError(f"{where}: no values")
    for i, v in enumerate(values):
        if isinstance(v, (dict, list)) or v is None:
            raise ConfigError(f"{where}[{i}] = {v!r}: must be a scalar")
    return values


def parse_spec(data: dict, source: str = "", default_name: str = "study") -> StudySpec:
    """Validate a study tree (a study file's content); errors name the key and value."""
    unknown = sorted(set(data) - set(TOP_KEYS))
    if unknown:
        raise ConfigError(f"{source}: unknown key {unknown[0]} (a study has {', '.join(TOP_KEYS)})")
    name = data.get("name", default_name)
    if not isinstance(name, str) or not name or any(c in name for c in "/\\ "):
        raise ConfigError(f"name = {name!r}: must be a non-empty word (no blanks or slashes)")
    title = data.get("title", name)
    if not isinstance(title, str):
        raise ConfigError(f"title = {title!r}: must be a string")
    if "scenario" not in data or not isinstance(data["scenario"], str):
        raise ConfigError(f"scenario = {data.get('scenario')!r}: the base scenario file is required")
    scenario = _resolve_path(data["scenario"], "scenario")
    fixed = data.get("set") or {}
    if not isinstance(fixed, dict):
        raise ConfigError(f"set = {fixed!r}: must be a mapping key -> value")
    for k, v in fixed.items():
        if isinstance(v, (dict, list)) or v is None:
            raise ConfigError(f"set.{k} = {v!r}: must be a scalar")
    if ("grid" in data) == ("zip" in data):
        raise ConfigError(f"{source}: a study sweeps its keys with exactly one of grid or zip")
    mode = "grid" if "grid" in data else "zip"
    sweep = data[mode]
    if not isinstance(sweep, dict) or not sweep:
        raise ConfigError(f"{mode} = {sweep!r}: must be a non-empty mapping key -> values")
    axes = tuple(SweepAxis(str(k), _expand_values(v, f"{mode}.{k}")) for k, v in sweep.items())
    clash = sorted(set(fixed) & {a.key for a in axes})
    if clash:
        raise ConfigError(f"set.{clash[0]}: also swept in {mode}; give it in one place")
    if mode == "zip" and len({len(a.values) for a in axes}) > 1:
        lens = ", ".join(f"{a.key}: {len(a.values)}" for a in axes)
        raise ConfigError(f"zip: the value lists must have the same length ({lens})")
    figures = data.get("figures", ["irreversibility", "trends"])
    if not isinstance(figures, list):
        raise ConfigError(f"figures = {figures!r}: must be a list (of {', '.join(FIGURES)})")
    for f in figures:
        if f not in FIGURES:
            raise ConfigError(f"figures: {f!r} is not a figure (one of {', '.join(FIGURES)})")
    return StudySpec(name, title, str(scenario), tuple(fixed.items()), mode, axes, tuple(figures), source)


def load_spec(path: str | Path) -> StudySpec:
    path = Path(path)
    if not path.exists():
        raise ConfigError(f"study file not found: {path}")
    return parse_spec(read_yaml(path), str(path), path.stem)


__all__ = ["StudySpec", "SweepAxis", "StudyPoint", "load_spec", "parse_spec", "FIGURES"]
