"""The executables of the bench_nodes package: one table for ``ros2 run bench_nodes NAME``, for
``python -m bench_nodes NAME`` (what the launcher starts) and for the entry points of setup.py."""
from __future__ import annotations

import importlib

# executable name -> "module:function"; the function takes the arguments after the name (sys.argv[1:])
EXECUTABLES = {
    "dyno": "bench_nodes.run:dyno",
    "fuel_pump": "bench_nodes.run:fuel_pump",
    "turbocharger": "bench_nodes.run:turbocharger",
    "cylinder": "bench_nodes.run:cylinder",
    "physics_all": "bench_nodes.run_all:main",
    "analyser": "bench_nodes.analyser:main",
    "pressure_analyser": "bench_nodes.pressure_analyser:main",
    "daq": "bench_nodes.daq:main",
    "recorder": "bench_nodes.recorder:main",
    "player": "bench_nodes.player:main",
    "live_view": "bench_nodes.live_view:main",
}


def entry(name: str):
    """The function of executable ``name``."""
    try:
        target = EXECUTABLES[name]
    except KeyError:
        raise ValueError(f"executable = {name!r}: bench_nodes has {', '.join(sorted(EXECUTABLES))}") from None
    module, _, function = target.partition(":")
    return getattr(importlib.import_module(module), function)
