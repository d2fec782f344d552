"""Deterministic sample content for every interface type, in rclpy and rosbags form (tests only)."""
from __future__ import annotations

import numpy as np

from bench_wire import messages as msg_defs

NUMPY = {
    "double": np.float64, "float": np.float32, "int8": np.int8, "uint8": np.uint8, "int16": np.int16,
    "uint16": np.uint16, "int32": np.int32, "uint32": np.uint32, "int64": np.int64, "uint64": np.uint64,
    "boolean": np.bool_, "octet": np.uint8,
}


def _scalar(kind: str, seed: int):
    if kind in ("double", "float"):
        return seed * 1.25 + 0.5 if kind == "float" else seed * 1.0000001 + 0.1
    if kind == "boolean":
        return seed % 2 == 1
    if kind == "string":
        return f"value-{seed}"
    if kind.startswith("uint") or kind == "octet":
        return seed % 200
    if kind.startswith("int"):
        return (seed % 200) - 100
    raise ValueError(kind)


def _ros_name(kind: str) -> str:
    pkg, stem = kind.split("/")
    return f"{pkg}/msg/{stem}"


def fill(cls, seed: int = 1, n: int = 3):
    """An instance of rclpy message class ``cls`` with every field set, sequences of length ``n``."""
    msg = cls()
    for i, (name, kind) in enumerate(cls.get_fields_and_field_types().items()):
        s = seed * 31 + i
        if kind.startswith("sequence<"):
            inner = kind[len("sequence<"):-1]
            if "/" in inner:
                value = [fill(msg_defs.rclpy_class(_ros_name(inner)), s + j, n) for j in range(n)]
            else:
                value = [_scalar(inner, s + j) for j in range(n)]
        elif "/" in kind:
            value = fill(msg_defs.rclpy_class(_ros_name(kind)), s, n)
        else:
            value = _scalar(kind, s)
        setattr(msg, name, value)
    return msg


def to_rosbags(msg, store):
    """The same content as a rosbags message object (for serialize_cdr)."""
    cls = type(msg)
    name = f"{cls.__module__.split('.')[0]}/msg/{cls.__name__}"
    kwargs = {}
    for field, kind in cls.get_fields_and_field_types().items():
        value = getattr(msg, field)
        if kind.startswith("sequence<"):
            inner = kind[len("sequence<"):-1]
            if "/" in inner:
                value = [to_rosbags(v, store) for v in value]
            elif inner == "string":
                value = list(value)
            else:
                value = np.asarray(value, dtype=NUMPY[inner])
        elif "/" in kind:
            value = to_rosbags(value, store)
        kwargs[field] = value
    return store.types[name](**kwargs)
