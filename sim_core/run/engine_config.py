"""EngineConfig: every component's parameter dataclass, loaded from ``config/engine.yaml`` and validated.

``config/engine.yaml`` has one top-level section per component.  The comment on a section's key line names
the dataclass it loads into, e.g. ``engine:   # sim_core.cylinder.geometry.EngineGeometry``; that comment is the
registry (so a component author adds a section without touching this module).  Loading

* rejects a section with no dataclass, a dataclass that cannot be imported, unknown keys, missing keys,
  wrong types and out-of-bounds values, each time naming the dotted key (``fuel_pump.rated_rack_mm``) and
  the offending value (the per-field rules live in the component's dataclass, see ``sim_core.config``);
* gives the resolved configuration (defaults filled in) as a plain tree, and a stable hash of it:
  sha256 of its canonical JSON (sorted keys, floats by ``repr``), recorded in every run's metadata.
"""
from __future__ import annotations

import dataclasses
import hashlib
import importlib
import json
import re
from pathlib import Path
from typing import Any, Iterable, Mapping

from sim_core.config import CONFIG_DIR, ConfigError, apply_overrides, from_dict, read_yaml, to_dict

DEFAULT_ENGINE_FILE = CONFIG_DIR / "engine.yaml"

# ``name:   # sim_core.module.ClassName  ...``  (top level only: no leading blank)
_SECTION_RE = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)\s*:\s*(?:#\s*(sim_core(?:\.[A-Za-z_][A-Za-z0-9_]*)+))?")


def section_classes(path: str | Path = DEFAULT_ENGINE_FILE) -> dict[str, str | None]:
    """Map each top-level section of the YAML file to the dotted dataclass path in its comment (or None)."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ConfigError(f"config file not found: {path}") from None
    out: dict[str, str | None] = {}
    for line in text.splitlines():
        m = _SECTION_RE.match(line)
        if m:
            out[m.group(1)] = m.group(2)
    return out


def _import_class(dotted: str, section: str) -> type:
    module_name, _, cls_name = dotted.rpartition(".")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise ConfigError(f"section {section}: cannot import {module_name} for {dotted} ({exc})") from None
    cls = getattr(module, cls_name, None)
    if cls is None or not dataclasses.is_dataclass(cls):
        raise ConfigError(f"section {section}: {dotted} is not a dataclass")
    return cls


def canonical_json(tree: Any) -> str:
    """Canonical text of a plain tree: sorted keys, no blanks, floats by repr (so the hash is stable)."""

    def norm(v):
        if isinstance(v, dict):
            return {str(k): norm(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [norm(x) for x in v]
        if isinstance(v, float):
            return {"__float__": repr(v)}
        return v

    return json.dumps(norm(tree), sort_keys=True, separators=(",", ":"), allow_nan=False)


def config_hash(tree: Any) -> str:
    return hashlib.sha256(canonical_json(tree).encode()).hexdigest()


class EngineConfig:
    """Validated parameter dataclasses of every component, by section name (``cfg.engine``, ``cfg["dyno"]``)."""

    def __init__(self, sections: Mapping[str, Any], source: str = ""):
        self._sections = dict(sections)
        self.source = source

    # --- construction -------------------------------------------------------------------------
    @classmethod
    def from_tree(cls, tree: Mapping[str, Any], classes: Mapping[str, str | None], source: str = "",
                  prefix: str = "") -> "EngineConfig":
        """Validate ``tree`` (section -> mapping) against the dataclasses named in ``classes``.

        ``prefix`` is prepended to the dotted key in error messages (e.g. the CLI's view of the tree).
        """
        if not isinstance(tree, Mapping):
            raise ConfigError(f"{source or 'engine config'}: top level must be a mapping")
        sections = {}
        for name, data in tree.items():
            where = f"{prefix}{name}"
            dotted = classes.get(name)
            if dotted is None:
                known = ", ".join(sorted(k for k, v in classes.items() if v))
                raise ConfigError(f"unknown section {where} (no dataclass named on its line in "
                                  f"{source or 'engine.yaml'}; known sections: {known})")
            if not isinstance(data, Mapping):
                raise ConfigError(f"{where}: expected a mapping, got {data!r}")
            sections[name] = from_dict(_import_class(dotted, where), dict(data), where)
        return cls(sections, source)

    @classmethod
    def load(cls, path: str | Path = DEFAULT_ENGINE_FILE, overrides: Iterable[str] = (),
             extra: Mapping[str, Mapping] | None = None) -> "EngineConfig":
        """Load ``path``; deep-merge ``extra`` (partial sections), then apply ``--set`` style overrides."""
        path = Path(path)
        tree = read_yaml(path)
        if extra:
            tree = merge_sections(tree, extra)
        tree = apply_overrides(tree, list(overrides))
        return cls.from_tree(tree, section_classes(path), str(path))

    # --- access -------------------------------------------------------------------------------
    def __getattr__(self, name: str) -> Any:
        sections = self.__dict__.get("_sections", {})
        if name in sections:
            return sections[name]
        raise AttributeError(f"engine config has no section {name!r} (has: {', '.join(sorted(sections))})")

    def __getitem__(self, name: str) -> Any:
        try:
            return self._sections[name]
        except KeyError:
            raise ConfigError(f"engine config has no section {name} "
                              f"(has: {', '.join(sorted(self._sections))})") from None

    def __contains__(self, name: str) -> bool:
        return name in self._sections

    def get(self, name: str, default: Any = None) -> Any:
        return self._sections.get(name, default)

    @property
    def sections(self) -> tuple[str, ...]:
        return tuple(self._sections)

    def require(self, *names: str) -> None:
        missing = [n for n in names if n not in self._sections]
        if missing:
            raise ConfigError(f"missing section {missing[0]} in {self.source or 'engine config'}")

    def replace(self, section: str, **changes) -> "EngineConfig":
        """A copy with some fields of one section changed (validated by the section's dataclass)."""
        obj = self[section]
        data = to_dict(obj)
        data.update(changes)
        new = dict(self._sections)
        new[section] = from_dict(type(obj), data, section)
        return EngineConfig(new, self.source)

    def to_dict(self) -> dict:
        return {name: to_dict(obj) for name, obj in self._sections.items()}

    @property
    def hash(self) -> str:
        return config_hash(self.to_dict())

    def __repr__(self) -> str:
        return f"EngineConfig({', '.join(self._sections)}; sha256 {self.hash[:12]})"


def merge_sections(base: Mapping, extra: Mapping) -> dict:
    """Deep-merge ``extra`` into a copy of ``base``.  Keys absent from ``base`` are kept (a field left at its
    dataclass default in engine.yaml may be set); a misspelt one is rejected by the dataclass on validation."""
    out = {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in base.items()}

    def merge(dst: dict, src: Mapping, where: str):
        for k, v in src.items():
            path = f"{where}.{k}" if where else k
            if k not in dst:
                dst[k] = v
                continue
            if isinstance(v, Mapping) and isinstance(dst[k], Mapping):
                dst[k] = dict(dst[k])
                merge(dst[k], v, path)
            else:
                dst[k] = v

    merge(out, extra, "")
    return out
