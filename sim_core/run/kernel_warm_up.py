"""Compile the numba kernels of a graph run in one process before the graph's processes start.

numba compiles a kernel at its first call and keeps the machine code in its disk cache (``cache=True``). A
fresh checkout, or a change to a kernel's module, leaves that cache empty, and then every node process
compiles what it calls, all at once on a small machine. The second-law kernels are the worst case: the
initial-state solve never calls them, so the analyser compiled them at its first cycle (~8 s of CPU,
over a minute of wall time among eleven other processes). Meanwhile the physics ran up to the DDS history
bound ahead of it, waited there, and the lock-step stall budget (60 s) ended the run: a fresh clone's first
``make demo`` failed that way (2026-12-24). Running one engine cycle of the snapshot's plant and its plant
balance here, after the initial state, fills the cache, and every node then loads its kernels from it.
"""
from __future__ import annotations

import pickle
import time

from sim_core.run.plant import Plant
from sim_core.second_law.plant_balance import balance_of_plant_trace


def compile_graph_kernels(snap) -> float:
    """Run a copy of ``snap`` (a sim_core.run.snapshot.PlantSnapshot with its engine) one engine cycle
    and one block on, with its plant balance (which runs the per-cylinder availability analysis); return
    the wall seconds it took. ``snap`` itself is left as it was."""
    t0 = time.monotonic()
    copy = pickle.loads(pickle.dumps(snap, protocol=pickle.HIGHEST_PROTOCOL))
    plant = Plant.resume(copy, copy.engine.engine.swept_volume_m3, record_cycles=1)
    plant.start_trace()
    plant.run_blocks(720 // copy.block_deg + 1)
    balance_of_plant_trace(plant, copy.engine)
    return time.monotonic() - t0
