"""The executables of the bench_bringup package (``ros2 run bench_bringup NAME``), like bench_nodes.executables."""
from __future__ import annotations

import importlib

EXECUTABLES = {"console": "bench_bringup.console:main"}


def entry(name: str):
    """The function of executable ``name``."""
    try:
        module, _, function = EXECUTABLES[name].partition(":")
    except KeyError:
        raise ValueError(f"executable = {name!r}: bench_bringup has {', '.join(sorted(EXECUTABLES))}") from None
    return getattr(importlib.import_module(module), function)
