"""The documented step that starts a node graph from a scenario: solve the initial state in-process and
snapshot it (sim_core.run.snapshot), with what the graph needs besides the component states.

1. ``solve_initial_state``: the steady state at the scenario's speed and load, made an equilibrium of the free
   shaft + governor (the same first half as ``bench run``);
2. the speed hold is released (the graph's shaft is free from its first block);
3. the snapshot carries the resolved engine configuration, the scenario's ramp command (load-ramp scenarios)
   and the number of blocks the run goes on for;
4. a copy of it runs one engine cycle with its plant balance (sim_core.run.kernel_warm_up), so that every
   numba kernel of the graph is in the disk cache before the node processes start.

``bench up`` and the launch file (``ros2 launch bench_bringup bench.launch.py``) both call ``prepare``.
"""
from __future__ import annotations

import sys

from sim_core.run import snapshot
from sim_core.run.kernel_warm_up import compile_graph_kernels
from sim_core.run.scenarios import ProgressFn, ramp_command, run_cycles_after_start, solve_initial_state

COMPILE_NOTE_S = 2.0   # a warm-up longer than this compiled kernels (a fresh checkout or a changed kernel): say so


def prepare(loaded, scenario_name: str, progress: ProgressFn | None = None,
            cycles: int | None = None) -> snapshot.PlantSnapshot:
    """The plant snapshot a graph run of ``loaded`` starts from; ``cycles`` overrides the scenario's run length."""
    sc = loaded.scenario
    start = solve_initial_state(loaded, progress)
    for note in start.notes:
        print(f"initial state: warning: {note}", file=sys.stderr)
    plant = start.plant
    plant.c.dyno.hold_speed(None)
    ramp = ramp_command(plant, sc) if sc.kind == "load_ramp" else None
    n_cycles = cycles or run_cycles_after_start(sc)
    meta = {"scenario": scenario_name, "config_hash": loaded.hash}
    snap = snapshot.take(plant, meta, engine=loaded.engine, ramp=ramp, run_blocks=n_cycles * (720 // sc.block_deg))
    took_s = compile_graph_kernels(snap)
    if took_s > COMPILE_NOTE_S:
        print(f"initial state: the graph's numba kernels compiled in {took_s:.1f} s (kept in numba's disk cache)",
              file=sys.stderr)
    return snap
