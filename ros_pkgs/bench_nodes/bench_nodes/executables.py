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
    """The function of executable ``name``, in a process given the bench's DDS environment first
    (bench_wire.qos.bench_environment: loopback UDP, no shared memory, unless the caller set a profile or
    another discovery range), so a node started by hand (``ros2 run bench_nodes dyno`` after setup.bash, or
    ``python -m bench_nodes``) is configured as the launcher configures its children: a node process ends
    without the DDS teardown, which must not leave a shared-memory port locked."""
    import os

    from bench_wire.qos import bench_environment

    try:
        target = EXECUTABLES[name]
    except KeyError:
        raise ValueError(f"executable = {name!r}: bench_nodes has {', '.join(sorted(EXECUTABLES))}") from None
    bench_environment(os.environ)
    module, _, function = target.partition(":")
    return getattr(importlib.import_module(module), function)
