"""A wall-clock limit on a graph run is never a silent truncation: the run is stopped and reported as not done
(before 2026-12-23, launch_graph's default 3600 s stopped a 2000-cycle `bench up` on a loaded machine at block
63 256 of 144 000 with exit code 0)."""
from pathlib import Path

import pytest

pytestmark = pytest.mark.ros
ROOT = Path(__file__).resolve().parents[2]


def test_a_run_stopped_by_its_wall_clock_limit_is_reported_and_not_ok(tmp_path):
    from bench_bringup import graph
    from bench_bringup.launcher import launch_graph
    from sim_core.run import snapshot
    from sim_core.run.scenario_config import load_scenario
    from sim_core.run.scenarios import build_plant

    loaded = load_scenario(ROOT / "config/scenarios/steady.yaml", ["block_deg=10"])
    plant = build_plant(loaded.engine, loaded.scenario)
    snap_path = snapshot.save(snapshot.take(plant), tmp_path / "snapshot.pkl")
    limit_s = 20.0   # far less than 1000 engine cycles take (>= 0.3 s each on this machine, docs/performance.md)
    run = launch_graph(graph.physics_nodes(), snap_path, 1000 * 72, log_dir=tmp_path, timeout_s=limit_s)
    assert run.timed_out_s == limit_s
    assert not run.ok
    assert not run.interrupted and run.first_failure is None   # stopped by the launcher, not a fault


def test_bench_up_has_no_wall_clock_limit_by_default():
    from bench_bringup.bench_up import UpOptions

    assert UpOptions().timeout_s is None
