"""A plant snapshot: every component's state and the last block's outputs, so that another transport
(the ROS node graph) continues a run from exactly where the in-process plant stands.

The snapshot is a pickle of sim_core objects only (plain dataclasses and numpy arrays), written by the run's
first step (sim_core.run.initial_state) and read by each node. ``load`` refuses any other class: a file
that names one (a pickle made elsewhere) is rejected before anything of it runs.
"""
from __future__ import annotations

import pickle
from dataclasses import dataclass
from pathlib import Path


@dataclass
class PlantSnapshot:
    components: object      # sim_core.run.plant.PlantComponents
    prev: object            # sim_core.run.plant.BlockOutputs of block k - 1 (the next block's inputs)
    next_block: int         # k, the index of the next block
    block_deg: int          # K
    meta: dict              # scenario name, config hash, what was done before the snapshot
    engine: object = None   # sim_core.run.engine_config.EngineConfig the plant was built from (DAQ geometry, brake)
    ramp: object = None     # sim_core.run.scenarios.RampCommand of a load-ramp scenario, else None
    run_blocks: int = 0     # blocks the scenario runs on from the snapshot (0 = until stopped)


def take(plant, meta: dict | None = None, engine=None, ramp=None, run_blocks: int = 0) -> PlantSnapshot:
    return PlantSnapshot(plant.c, plant.prev, plant.k, plant.K, dict(meta or {}), engine, ramp, int(run_blocks))


def save(snapshot: PlantSnapshot, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_bytes(pickle.dumps(snapshot, protocol=pickle.HIGHEST_PROTOCOL))
    tmp.replace(path)
    return path


# what a snapshot may contain: sim_core's own classes, numpy arrays (and the containers pickle writes inline)
_NUMPY = {("numpy", "dtype"), ("numpy", "ndarray"), ("numpy._core.numeric", "_frombuffer"),
          ("numpy.core.numeric", "_frombuffer"), ("numpy._core.multiarray", "_reconstruct"),
          ("numpy.core.multiarray", "_reconstruct"), ("numpy._core.multiarray", "scalar"),
          ("numpy.core.multiarray", "scalar"), ("collections", "OrderedDict")}


class _SnapshotUnpickler(pickle.Unpickler):
    def find_class(self, module: str, name: str):
        if (module, name) in _NUMPY:
            return super().find_class(module, name)
        if module.startswith("sim_core."):
            found = super().find_class(module, name)
            if isinstance(found, type):  # a class to rebuild, never a function to call
                return found
        raise pickle.UnpicklingError(f"{module}.{name} is not a class a plant snapshot contains")


def load(path: str | Path) -> PlantSnapshot:
    import io

    try:
        snap = _SnapshotUnpickler(io.BytesIO(Path(path).read_bytes())).load()
    except (pickle.UnpicklingError, EOFError, AttributeError, ImportError, IndexError) as exc:
        raise ValueError(f"snapshot = {str(path)!r}: not a plant snapshot ({exc})") from None
    if not isinstance(snap, PlantSnapshot):
        raise ValueError(f"snapshot = {str(path)!r}: not a plant snapshot")
    return snap
