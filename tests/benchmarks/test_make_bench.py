"""`make bench` (benchmarks/run_all.py) calls into the other benchmark scripts. Its in-process rows run here for
a few cycles, and the calls of its graph rows are bound to the functions' signatures, so that a benchmark changed
under it is seen: `bench_plant.measure` had become `measure_models` and `make bench` stopped at its first row.
Nothing about the figures is asserted (no test asserts a time)."""
import inspect
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))


def test_the_in_process_rows_of_make_bench_run():
    import run_all

    floors = []
    # 2 warm-up + 6 timed cycles: at K = 720 the block coupling's prediction had made the manifold pressures NaN
    # from the sixth block on, the dyno refused the torques in the eighth, and make bench stopped there
    # (sim_core.cycle_predictor.MAX_PREDICTED_BLOCK_DEG)
    rows = run_all.plant_rows(6, floors) + run_all.analyser_rows(1)
    assert [r[0].split(":")[0] for r in rows] == [
        "in-process plant, 1500 rpm, K = 720", "in-process plant, 1500 rpm, K = 10", "analyser work, 1180 rpm, K = 10"]
    for _name, value, target, met in rows:
        assert value > 0 and target.startswith(">=") and isinstance(met, bool)
    # the plant's floor: a heading, five components and the plant's own bookkeeping, and the total, per K
    assert [line.split(":")[0] for line in floors if not line.startswith("  ")] == [
        "in-process plant, K = 720", "in-process plant, K = 10"]
    assert sum(line.strip().startswith("cylinder kernel") for line in floors) == 2 and len(floors) == 2 * 8


def test_the_graph_rows_of_make_bench_call_what_the_benchmarks_define():
    import bench_bag_size
    import bench_block_size
    import bench_graph
    import bench_graph_cpu
    import bench_replay

    tmp = Path("/nonexistent")
    inspect.signature(bench_graph.graph_wall).bind(object(), 6, True, tmp)     # run_all.graph_rows
    inspect.signature(bench_graph.plant_at).bind(1180.0, 75.0, 10)
    inspect.signature(bench_replay.measure).bind(tmp, tmp)                     # run_all.demo_rows
    inspect.signature(bench_bag_size.sim_seconds).bind(tmp)
    inspect.signature(bench_bag_size.measure).bind(tmp)
    inspect.signature(bench_graph_cpu.node_threads).bind("tag", kinds=None)
    inspect.signature(bench_graph_cpu.per_block_ms).bind({}, {}, 1.0)
    inspect.signature(bench_graph_cpu.cpu_table).bind({}, 10)
    inspect.signature(bench_block_size.transient_cycles).bind(90)             # run_all.block_sweep_rows
    inspect.signature(bench_block_size.worst_difference).bind([], [])
    inspect.signature(bench_block_size.describe).bind(90, {})


def test_the_cpu_floor_is_taken_between_the_first_cycle_and_the_one_before_the_last():
    """run_all._cpu_floor: CPU per block between the sample of cycle 1 and the last but one (the nodes exit
    around the last), per node and thread, from bench_graph_cpu's samples."""
    import run_all

    def at(t):
        return {("dyno", "main"): t, ("dyno", "dds"): t / 2, ("recorder", "main"): 2 * t}

    samples = [(c, 10.0 + c, 1200.0, at(t)) for c, t in ((0, 0.0), (1, 1.0), (2, 1.5), (3, 2.0), (4, 9.0))]
    lines = run_all._cpu_floor(samples, 10)
    assert lines[0] == "  cycles 1..3 (144 blocks):"
    dyno = next(line for line in lines if line.split()[0] == "dyno")
    assert f"{1e3 / 144:5.2f}" in dyno and f"{0.5e3 / 144:5.2f}" in dyno
    assert "too few" in run_all._cpu_floor(samples[:2], 10)[0]


def test_the_running_rtf_leaves_the_start_out_and_counts_skipped_cycle_lines():
    """run_all._running_rtf: simulated time from cycle 1's line to the last over the wall time between them;
    a cycle whose line the console did not print still counts (at the mean speed of those printed)."""
    import run_all

    lines = [(0, 0.0, 1200.0, None), (1, 5.0, 1200.0, None), (2, 5.2, 1200.0, None), (4, 5.6, 1200.0, None)]
    assert run_all._running_rtf(lines) == pytest.approx(3 * 0.1 / 0.6, rel=1e-12)
    assert run_all._running_rtf(lines[:2]) != run_all._running_rtf(lines[:2])      # NaN: one line after cycle 0
