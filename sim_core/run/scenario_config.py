"""Scenario files (``config/scenarios/*.yaml``): typed, validated, and the ``--set`` naming scheme.

Naming scheme of ``--set key=value`` (and of a scenario file's top level):

* **scenario keys** are bare top-level names, the fields of :class:`Scenario` (``speed_rpm``, ``load_pct``,
  ``block_deg``, ``ramp_time_s`` ...);
* **engine parameters** are ``<section>.<key>``, where ``<section>`` is a top-level section of
  ``config/engine.yaml`` (``engine.prechamber_diameter_m``, ``fuel_pump.static_injection_deg`` ...).

The two sets of top-level names are kept disjoint by construction: no field of :class:`Scenario` may be
the name of an engine section, and loading fails (naming the clash) if one ever is.  A scenario file may also
carry partial engine sections at its top level (``fuel_pump: {static_injection_deg: 150}``) to make a
parametric study a file; those are merged over ``engine.yaml`` before the ``--set`` overrides are applied.
"""
from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

from sim_core.config import REPO_ROOT, ConfigError, apply_overrides, from_dict, read_yaml, to_dict
from sim_core.run.engine_config import EngineConfig, canonical_json, config_hash, merge_sections, section_classes

KINDS = ("steady", "load_ramp")


@dataclass(frozen=True)
class Scenario:
    """One run: a steady state, optionally followed by a brake-lever load ramp with the governor free."""

    kind: str = field(metadata={"choices": KINDS})
    speed_rpm: float = field(metadata={"min": 500.0, "max": 2500.0})
    # % of the full-load torque at speed_rpm (dyno.full_load_torque_curve); 100 = rack at the full-load stop
    load_pct: float = field(metadata={"min": 0.0, "max": 100.0})
    block_deg: int = field(default=10, metadata={"min": 1, "max": 720})
    # steady state: engine cycles (720 deg of engine angle) and cyclic-convergence test
    min_cycles: int = field(default=6, metadata={"min": 2})
    max_cycles: int = field(default=200, metadata={"min": 2, "max": 100000})
    tolerance: float = field(default=1.0e-3, metadata={"gt": 0.0, "max": 0.1})   # relative, per cycle
    converged_cycles: int = field(default=2, metadata={"min": 1})               # consecutive cycles
    # outer rack controller on cycle-mean brake torque (fraction of the secant step applied per cycle)
    torque_gain: float = field(default=0.7, metadata={"gt": 0.0, "max": 1.0})
    torque_control_every: int = field(default=1, metadata={"min": 1})            # cycles between updates
    # transient (kind = load_ramp): the steady state above is the start point
    target_load_pct: float = field(default=75.0, metadata={"min": 0.0, "max": 110.0})
    target_load_speed_rpm: Optional[float] = field(default=None, metadata={"min": 500.0, "max": 2500.0})
    ramp_time_s: float = field(default=0.2, metadata={"gt": 0.0, "max": 60.0})
    ramp_start_cycle: int = field(default=1, metadata={"min": 0})    # engine cycles after release
    transient_cycles: int = field(default=70, metadata={"min": 1, "max": 100000})
    # output: full per-degree records of the last record_cycles engine cycles (results.npz, per_degree.csv)
    record_cycles: int = field(default=2, metadata={"min": 0, "max": 1000})
    engine_file: str = "config/engine.yaml"     # relative to the repository root, or absolute

    def validate(self, where: str) -> None:
        if 720 % self.block_deg:
            raise ConfigError(f"block_deg = {self.block_deg!r}: must divide 720 (a cycle is a whole number "
                              f"of blocks)")
        if self.max_cycles < self.min_cycles:
            raise ConfigError(f"max_cycles = {self.max_cycles!r}: must be >= min_cycles ({self.min_cycles})")

    @property
    def load_speed_rpm(self) -> float:
        return self.speed_rpm if self.target_load_speed_rpm is None else self.target_load_speed_rpm

    def engine_path(self) -> Path:
        p = Path(self.engine_file)
        return p if p.is_absolute() else REPO_ROOT / p


SCENARIO_KEYS = tuple(f.name for f in dataclasses.fields(Scenario))


@dataclass
class LoadedScenario:
    scenario: Scenario
    engine: EngineConfig
    path: str

    def resolved(self) -> dict:
        """The whole resolved input: scenario keys and engine sections in one tree (the --set view)."""
        tree = {"scenario": to_dict(self.scenario), "engine_config": self.engine.to_dict()}
        return tree

    @property
    def hash(self) -> str:
        return config_hash(self.resolved())

    @property
    def engine_hash(self) -> str:
        return self.engine.hash


def load_scenario(path: str | Path, overrides=(), extra: dict | None = None) -> LoadedScenario:
    """Read a scenario file, merge its engine sections over engine.yaml, apply ``--set`` overrides, validate."""
    path = Path(path)
    overrides = normalize_assignments(overrides)
    data = read_yaml(path)
    if extra:
        data = {**data, **extra}
    engine_file = data.get("engine_file", Scenario.__dataclass_fields__["engine_file"].default)
    # --set engine_file=... must take effect before the engine tree is read
    for item in overrides:
        if item.split("=", 1)[0].strip() == "engine_file":
            engine_file = apply_overrides({"engine_file": engine_file}, [item])["engine_file"]
    epath = Path(str(engine_file))
    epath = epath if epath.is_absolute() else REPO_ROOT / epath
    classes = section_classes(epath)
    engine_tree = read_yaml(epath)
    clash = sorted(set(SCENARIO_KEYS) & set(engine_tree))
    if clash:
        raise ConfigError(f"engine section {clash[0]} in {epath} has the name of a scenario key; rename it")

    scen_part = {k: v for k, v in data.items() if k in SCENARIO_KEYS}
    eng_part = {k: v for k, v in data.items() if k not in SCENARIO_KEYS}
    for k in eng_part:
        if k not in engine_tree:
            raise ConfigError(f"{path}: unknown key {k} (neither a scenario key: {', '.join(SCENARIO_KEYS)}; "
                              f"nor an engine section: {', '.join(engine_tree)})")
    engine_tree = merge_sections(engine_tree, eng_part)
    # resolve once so that --set reaches every field, also those left at their dataclass default
    engine_tree = EngineConfig.from_tree(engine_tree, classes, str(epath)).to_dict()

    # one tree for --set: scenario keys at the top, engine sections beside them (disjoint names)
    tree = {**engine_tree}
    for k in SCENARIO_KEYS:
        fdef = Scenario.__dataclass_fields__[k]
        if k in scen_part:
            tree[k] = scen_part[k]
        elif fdef.default is not dataclasses.MISSING:
            tree[k] = fdef.default
        else:
            tree[k] = _MISSING
    tree = apply_overrides(tree, list(overrides))
    scen_data = {k: tree[k] for k in SCENARIO_KEYS if tree[k] is not _MISSING}
    scenario = from_dict(Scenario, scen_data, "")
    engine = EngineConfig.from_tree({k: tree[k] for k in engine_tree}, classes, str(epath))
    return LoadedScenario(scenario, engine, str(path))


_FLOAT_RE = re.compile(r"^\s*[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+\s*$")


def normalize_assignments(assignments) -> list[str]:
    """``key=1e7`` style floats (which YAML 1.1 reads as strings) are given as floats."""
    out = []
    for item in assignments:
        key, sep, raw = str(item).partition("=")
        if sep and _FLOAT_RE.match(raw):
            raw = repr(float(raw))
            if "e" in raw and "." not in raw:      # YAML 1.1 floats need a dot and a signed exponent
                raw = raw.replace("e", ".0e")
        out.append(f"{key}{sep}{raw}")
    return out


class _Missing:
    def __repr__(self):
        return "<missing>"

    def __deepcopy__(self, memo):
        return self


_MISSING = _Missing()

__all__ = ["Scenario", "LoadedScenario", "load_scenario", "SCENARIO_KEYS", "canonical_json"]
