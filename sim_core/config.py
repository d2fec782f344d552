"""Typed configuration: YAML -> frozen dataclasses, validated on load.

Every parameter has exactly one home: a field of a dataclass defined next to the component that uses it,
filled from a section of ``config/engine.yaml`` (or a scenario file).  Loading rejects unknown keys,
missing keys, wrong types and values outside declared bounds, always naming the dotted path of the
offending field and the value.  ``apply_overrides`` implements ``--set a.b.c=value``.

Bounds are declared in the dataclass field metadata: ``field(metadata={"min": 0.0, "max": 1.0})``
(inclusive), ``{"gt": 0.0}`` (exclusive lower bound), ``{"choices": (...)}``.
"""
from __future__ import annotations

import copy
import dataclasses
import math
import types
import typing
from pathlib import Path
from typing import Any, TypeVar

import yaml

T = TypeVar("T")

REPO_ROOT = Path(__file__).resolve().parent.parent
CONFIG_DIR = REPO_ROOT / "config"


class ConfigError(ValueError):
    """A configuration value is missing, unknown, of the wrong type or out of range."""


def read_yaml(path: str | Path) -> dict:
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise ConfigError(f"config file not found: {path}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: top level must be a mapping, got {type(data).__name__}")
    return data


def _check_bounds(value: Any, meta: typing.Mapping, where: str) -> None:
    if "choices" in meta and value not in meta["choices"]:
        raise ConfigError(f"{where} = {value!r}: must be one of {list(meta['choices'])}")
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        if isinstance(value, float) and not math.isfinite(value):
            raise ConfigError(f"{where} = {value!r}: must be a finite number")
        if "min" in meta and value < meta["min"]:
            raise ConfigError(f"{where} = {value!r}: must be >= {meta['min']}")
        if "max" in meta and value > meta["max"]:
            raise ConfigError(f"{where} = {value!r}: must be <= {meta['max']}")
        if "gt" in meta and not value > meta["gt"]:
            raise ConfigError(f"{where} = {value!r}: must be > {meta['gt']}")
    if isinstance(value, tuple) and value and isinstance(value[0], (int, float)):
        for i, item in enumerate(value):
            _check_bounds(item, meta, f"{where}[{i}]")


def _convert(tp: Any, value: Any, where: str) -> Any:
    origin = typing.get_origin(tp)
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, dict):
            raise ConfigError(f"{where}: expected a mapping, got {value!r}")
        return from_dict(tp, value, where)
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(tp)
        if value is None and type(None) in args:
            return None
        errors = []
        for arg in args:
            if arg is type(None):
                continue
            try:
                return _convert(arg, value, where)
            except ConfigError as exc:
                errors.append(str(exc))
        raise ConfigError(errors[0] if errors else f"{where} = {value!r}: invalid")
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where} = {value!r}: expected a list")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(args[0], v, f"{where}[{i}]") for i, v in enumerate(value))
        if len(args) != len(value):
            raise ConfigError(f"{where} = {value!r}: expected {len(args)} items, got {len(value)}")
        return tuple(_convert(a, v, f"{where}[{i}]") for i, (a, v) in enumerate(zip(args, value)))
    if origin is dict:
        if not isinstance(value, dict):
            raise ConfigError(f"{where} = {value!r}: expected a mapping")
        _, vt = typing.get_args(tp)
        return {k: _convert(vt, v, f"{where}.{k}") for k, v in value.items()}
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{where} = {value!r}: expected a number")
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and value.is_integer():
                return int(value)
            raise ConfigError(f"{where} = {value!r}: expected an integer")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where} = {value!r}: expected true or false")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where} = {value!r}: expected a string")
        return value
    if tp is Any:
        return value
    raise ConfigError(f"{where}: unsupported field type {tp!r}")


def from_dict(cls: type[T], data: dict, where: str = "") -> T:
    """Build dataclass ``cls`` from ``data``; every key must be a field, every field without a default present."""
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    prefix = f"{where}." if where else ""
    unknown = sorted(set(data) - set(fields))
    if unknown:
        raise ConfigError(f"unknown key {prefix}{unknown[0]} (known: {', '.join(sorted(fields))})")
    kwargs = {}
    for name, f in fields.items():
        path = f"{prefix}{name}"
        if name not in data:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ConfigError(f"missing key {path}")
            continue
        value = _convert(hints[name], data[name], path)
        _check_bounds(value, f.metadata, path)
        kwargs[name] = value
    obj = cls(**kwargs)
    check = getattr(obj, "validate", None)
    if callable(check):
        check(where or cls.__name__)
    return obj


def to_dict(obj: Any) -> Any:
    """Inverse of ``from_dict`` (tuples become lists), for writing resolved configs into run outputs."""
    if dataclasses.is_dataclass(obj):
        return {f.name: to_dict(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, (list, tuple)):
        return [to_dict(v) for v in obj]
    if isinstance(obj, dict):
        return {k: to_dict(v) for k, v in obj.items()}
    return obj


def apply_overrides(tree: dict, assignments: typing.Iterable[str]) -> dict:
    """Return a copy of ``tree`` with each ``dotted.path=value`` applied (value parsed as YAML).

    The path must already exist in the tree, so a typo is an error that names it.
    """
    tree = copy.deepcopy(tree)
    for item in assignments:
        if "=" not in item:
            raise ConfigError(f"--set {item!r}: expected key=value")
        key, raw = item.split("=", 1)
        key = key.strip()
        try:
            value = yaml.safe_load(raw)
        except yaml.YAMLError:
            raise ConfigError(f"--set {key}: cannot parse value {raw!r}") from None
        node = tree
        parts = key.split(".")
        for depth, part in enumerate(parts[:-1]):
            if not isinstance(node, dict) or part not in node:
                raise ConfigError(f"--set {key}: unknown key {'.'.join(parts[: depth + 1])}")
            node = node[part]
        if not isinstance(node, dict) or parts[-1] not in node:
            raise ConfigError(f"--set {key}: unknown key {key}")
        node[parts[-1]] = value
    return tree
