"""bench_studies: spec validation, serial = process pool, content-addressed reuse, failed points, the CLI."""
import csv
import io
import json

import pytest
from study_samples import ROOT, write_tiny_spec

from bench_studies import executors
from bench_studies.spec import load_spec, parse_spec
from bench_studies.study import run_study
from sim_core.config import ConfigError

STEADY = str(ROOT / "config/scenarios/steady.yaml")


# ------------------------------------------------------------------------------------------------- spec
def test_spec_expands_a_grid_with_the_last_key_fastest_and_ranges():
    spec = parse_spec({"scenario": STEADY, "set": {"speed_rpm": 1180},
                       "grid": {"load_pct": {"start": 10, "stop": 30, "step": 10},
                                "engine.prechamber_diameter_m": {"start": 0.043, "stop": 0.060, "num": 2}}})
    pts = spec.points()
    assert [p.values["load_pct"] for p in pts] == [10, 10, 20, 20, 30, 30]
    assert [p.values["engine.prechamber_diameter_m"] for p in pts[:2]] == [0.043, 0.060]
    assert pts[1].overrides == ("speed_rpm=1180", "load_pct=10", "engine.prechamber_diameter_m=0.06")


def test_spec_zip_pairs_the_lists():
    spec = parse_spec({"scenario": STEADY, "zip": {"speed_rpm": [1000, 1500], "load_pct": [20, 90]}})
    assert [p.values for p in spec.points()] == [{"speed_rpm": 1000, "load_pct": 20},
                                                 {"speed_rpm": 1500, "load_pct": 90}]


@pytest.mark.parametrize("tree, words", [
    ({"scenario": STEADY, "grid": {"load_pct": [1]}, "sweep": 1}, "unknown key sweep"),
    ({"scenario": STEADY}, "exactly one of grid or zip"),
    ({"scenario": "nowhere.yaml", "grid": {"load_pct": [1]}}, "scenario = 'nowhere.yaml'"),
    ({"scenario": STEADY, "zip": {"load_pct": [1, 2], "speed_rpm": [1000]}}, "same length"),
    ({"scenario": STEADY, "grid": {"load_pct": {"start": 1, "stop": 2}}}, "exactly one of step, num"),
    ({"scenario": STEADY, "grid": {"load_pct": [1]}, "figures": ["fig8"]}, "'fig8' is not a figure"),
    ({"scenario": STEADY, "grid": {"load_pct": [1]}, "set": {"load_pct": 2}}, "set.load_pct: also swept"),
])
def test_spec_errors_name_the_key_and_value(tree, words):
    with pytest.raises(ConfigError, match=words):
        parse_spec(tree)


def test_the_shipped_studies_load_and_every_point_is_valid():
    from bench_studies.study import plan

    files = sorted((ROOT / "config/studies").glob("*.yaml"))
    assert {f.stem for f in files} >= {"prechamber_diameter", "injection_timing", "load", "speed_load_map"}
    for f in files:
        planned = plan(load_spec(f))
        assert planned and all(pp.key for pp in planned), [(pp.point.label, pp.error) for pp in planned]
        assert len({pp.key for pp in planned}) == len(planned), f"{f.name}: two points have the same input"


# ------------------------------------------------------------------------------------------- running
def _csv(path):
    return path.read_text()


def test_serial_and_two_workers_give_identical_study_csv_and_a_restart_reruns_nothing(tmp_path):
    spec = load_spec(write_tiny_spec(tmp_path / "tiny.yaml"))
    serial = run_study(spec, tmp_path / "serial", workers=1, stream=io.StringIO())
    pooled = run_study(spec, tmp_path / "pool", workers=2, stream=io.StringIO())
    assert serial.ran == pooled.ran == 4 and not serial.failed and not pooled.failed
    assert _csv(tmp_path / "serial/study.csv") == _csv(tmp_path / "pool/study.csv")
    rows = list(csv.DictReader((tmp_path / "serial/study.csv").open()))
    assert len(rows) == 4 and {r["status"] for r in rows} == {"ok"}
    # the swept value reached the physics: a larger prechamber burns a larger share of the fuel
    share = {(r["sweep.load_pct"], r["sweep.engine.prechamber_diameter_m"]): float(r["availability.pre_fuel_availability_pct"])
             for r in rows}
    assert share[("50", "0.05")] > share[("50", "0.043578")]
    assert (tmp_path / "serial/figures/irreversibility.png").stat().st_size > 10_000
    again = run_study(spec, tmp_path / "pool", workers=2, stream=io.StringIO())
    assert again.ran == 0 and again.reused == 4
    assert _csv(tmp_path / "pool/study.csv") == _csv(tmp_path / "serial/study.csv")


def test_an_interrupted_study_restarted_runs_only_the_missing_points(tmp_path, monkeypatch):
    spec = load_spec(write_tiny_spec(tmp_path / "tiny.yaml"))
    real_update = executors.Progress.update
    seen = []

    def interrupt_after_two(self, label, result):
        real_update(self, label, result)
        seen.append(label)
        if len(seen) == 2:
            raise KeyboardInterrupt

    monkeypatch.setattr(executors.Progress, "update", interrupt_after_two)
    with pytest.raises(KeyboardInterrupt):
        run_study(spec, tmp_path / "s", workers=1, stream=io.StringIO())
    monkeypatch.setattr(executors.Progress, "update", real_update)
    ran = []
    monkeypatch.setattr(executors, "run_point", lambda task, _real=executors.run_point: ran.append(task.index)
                        or _real(task))
    again = run_study(spec, tmp_path / "s", workers=1, stream=io.StringIO())
    assert again.reused == 2 and again.ran == 2 and sorted(ran) == [2, 3]
    assert not again.failed


def test_a_point_cached_by_other_code_is_computed_again(tmp_path, monkeypatch):
    """The point key holds the code's hash: after a physics change a study directory does not serve the old
    results (here the change is simulated by another code hash; the real one covers sim_core's files)."""
    from bench_studies import point

    spec = load_spec(write_tiny_spec(tmp_path / "tiny.yaml", grid={"load_pct": [50]}))
    first = run_study(spec, tmp_path / "s", workers=1, stream=io.StringIO())
    assert first.ran == 1
    assert len(point.code_hash()) == 64   # sha256 of this checkout's sim_core, bench_studies, bench_reports
    monkeypatch.setattr(point, "code_hash", lambda: "other code")
    again = run_study(spec, tmp_path / "s", workers=1, stream=io.StringIO())
    assert again.ran == 1 and again.reused == 0


def test_a_failed_point_is_reported_and_the_others_complete(tmp_path, monkeypatch):
    # point 1 is refused at load (load_pct > 100); point 2 fails inside the run
    spec = load_spec(write_tiny_spec(tmp_path / "tiny.yaml", grid={"load_pct": [50, 150, 60, 75]}))
    import sim_core.run.scenarios as scenarios

    real = scenarios.run_scenario

    def fails_at_60(loaded, *a, **k):
        if loaded.scenario.load_pct == 60:
            raise ArithmeticError("the shaft stalled (test)")
        return real(loaded, *a, **k)

    monkeypatch.setattr(scenarios, "run_scenario", fails_at_60)
    stream = io.StringIO()
    out = run_study(spec, tmp_path / "s", workers=1, stream=stream)
    status = {p.values["load_pct"]: (r.ok, r.error) for p, r in out.points}
    assert status[50][0] and status[75][0]
    assert not status[150][0] and "load_pct = 150" in status[150][1]
    assert not status[60][0] and "ArithmeticError: the shaft stalled (test)" in status[60][1]
    rows = {r["sweep.load_pct"]: r for r in csv.DictReader((tmp_path / "s/study.csv").open())}
    assert rows["60"]["status"] == "failed" and "shaft stalled" in rows["60"]["error"]
    assert rows["75"]["status"] == "ok" and float(rows["75"]["availability.irreversibility_pct"]) > 0
    assert "FAILED: ArithmeticError" in stream.getvalue() and "ETA" in stream.getvalue()
    # the failure is cached: a restart does not rerun it unless asked to
    monkeypatch.setattr(scenarios, "run_scenario", real)
    again = run_study(spec, tmp_path / "s", workers=1, stream=io.StringIO())
    assert again.ran == 0 and len(again.failed) == 2
    retried = run_study(spec, tmp_path / "s", workers=1, retry_failed=True, stream=io.StringIO())
    assert retried.ran == 1 and len(retried.failed) == 1


def test_a_study_of_only_refused_points_is_a_config_error(tmp_path):
    spec = load_spec(write_tiny_spec(tmp_path / "tiny.yaml", grid={"engine.no_such_key": [1, 2]}))
    with pytest.raises(ConfigError, match="every point is refused.*no_such_key"):
        run_study(spec, tmp_path / "s", stream=io.StringIO())


def test_bench_study_cli_writes_the_files_and_exits_1_on_a_failed_point(tmp_path, capsys):
    from bench.cli import main

    spec = write_tiny_spec(tmp_path / "tiny.yaml", grid={"load_pct": [75, 150]}, figures=["trends"])
    assert main(["study", str(spec), "--out", str(tmp_path / "s"), "--workers", "1", "--no-run-dirs"]) == 1
    out, err = capsys.readouterr()
    assert "FAILED" in out and "1 of 2 points failed" in err
    doc = json.loads((tmp_path / "s/study.json").read_text())
    assert [p["status"] for p in doc["points"]] == ["ok", "failed"]
    assert not any((tmp_path / "s/points").glob("*/run"))
    assert main(["study", str(tmp_path / "missing.yaml")]) == 2
