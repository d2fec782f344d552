"""`make bench` (benchmarks/run_all.py) calls into the other benchmark scripts. Its in-process rows run here for
one cycle, and the calls of its graph rows are bound to the functions' signatures, so that a benchmark changed
under it is seen: `bench_plant.measure` had become `measure_models` and `make bench` stopped at its first row.
Nothing about the figures is asserted (no test asserts a time)."""
import inspect
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))


def test_the_in_process_rows_of_make_bench_run():
    import run_all

    rows = run_all.plant_rows(1) + run_all.analyser_rows(1)
    assert [r[0].split(":")[0] for r in rows] == [
        "in-process plant, 1500 rpm, K = 720", "in-process plant, 1500 rpm, K = 10", "analyser work, 1180 rpm, K = 10"]
    for _name, value, target, met in rows:
        assert value > 0 and target.startswith(">=") and isinstance(met, bool)


def test_the_graph_rows_of_make_bench_call_what_the_benchmarks_define():
    import bench_bag_size
    import bench_graph
    import bench_replay

    tmp = Path("/nonexistent")
    inspect.signature(bench_graph.graph_wall).bind(object(), 6, True, tmp)     # run_all.graph_rows
    inspect.signature(bench_graph.plant_at).bind(1180.0, 75.0, 10)
    inspect.signature(bench_replay.measure).bind(tmp, tmp)                     # run_all.demo_rows
    inspect.signature(bench_bag_size.sim_seconds).bind(tmp)
