"""``bench run``: bad input exits 2 naming the key; a short real run writes the run directory."""
import json
import subprocess
import sys

import pytest

from bench.cli import main
from sim_core.config import CONFIG_DIR, REPO_ROOT

STEADY = str(CONFIG_DIR / "scenarios" / "steady.yaml")
RAMP = str(CONFIG_DIR / "scenarios" / "load_ramp.yaml")


@pytest.mark.parametrize("argv, fragment", [
    (["run", STEADY, "--set", "speed_rpm=fast"], "speed_rpm = 'fast'"),
    (["run", STEADY, "--set", "engine.prechamber_diameter=0.045"], "engine.prechamber_diameter"),
    (["run", STEADY, "--set", "engine.prechamber_diameter_m=-0.045"], "engine.prechamber_diameter_m = -0.045"),
    (["run", STEADY, "--set", "load_pct=150"], "load_pct = 150"),
    (["run", "/nonexistent/scenario.yaml"], "not found"),
    (["up", RAMP, "--domain", "300"], "--domain = 300"),
    (["up", RAMP, "--cycles", "0"], "--cycles = 0"),
    (["up", RAMP, "--set", "engine.bore_m=0"], "engine.bore_m = 0"),
])
def test_bad_input_exits_2_with_the_key(argv, fragment, capsys, tmp_path):
    code = main(argv + ["--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2
    assert fragment in err
    assert not (tmp_path / "out").exists()


def test_python_dash_m_bench_help():
    out = subprocess.run([sys.executable, "-m", "bench", "--help"], capture_output=True, text=True, cwd=REPO_ROOT)
    assert out.returncode == 0 and "run" in out.stdout
    out = subprocess.run([sys.executable, "-m", "bench", "run", STEADY, "--set", "bogus=1"], capture_output=True,
                         text=True, cwd=REPO_ROOT)
    assert out.returncode == 2 and "bogus" in out.stderr


def test_run_writes_the_run_directory(tmp_path, capsys):
    out = tmp_path / "run"
    code = main(["run", STEADY, "--set", "speed_rpm=1300", "--set", "load_pct=50", "--set", "min_cycles=2",
                 "--set", "max_cycles=3", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 0, err
    assert "cycle" in err and "imep" in err and "residual" in err
    summary = json.loads((out / "summary.json").read_text())
    for key in ("speed_rpm", "load_pct", "torque_nm", "power_kw", "bmep_bar", "bsfc_g_per_kwh", "boost_bar",
                "tc_speed_rpm", "rack_mm", "converged", "config_hash", "git_revision"):
        assert key in summary, key
    assert summary["speed_rpm"] == pytest.approx(1300)
    assert len(summary["config_hash"]) == 64
    for name in ("cycles.csv", "cylinder_cycles.csv", "per_degree.csv", "results.npz", "config.yaml"):
        assert (out / name).exists(), name
    from bench_reports.run_io import read_cycles, read_cylinder_records, read_per_degree
    rows = read_cycles(out)
    assert len(rows) == 3 and rows[-1]["speed_rpm"] == pytest.approx(1300)
    pd = read_per_degree(out)
    assert pd["theta_deg"].shape == (1440,)
    recs = read_cylinder_records(out)
    assert sorted(recs) == [1, 2, 3, 4, 5, 6] and recs[3].main_p_pa.shape == (1440,)
    # the resolved config re-runs as a scenario file with the same hash
    from sim_core.run.scenario_config import load_scenario
    again = load_scenario(out / "config.yaml")
    assert again.engine_hash == summary["engine_config_hash"]
    assert again.hash == summary["config_hash"]


def test_run_with_analyse_writes_the_second_law_table(tmp_path, capsys):
    pytest.importorskip("sim_core.second_law.availability")
    out = tmp_path / "run"
    code = main(["run", STEADY, "--set", "min_cycles=2", "--set", "max_cycles=3", "--out", str(out), "--analyse",
                 "--quiet"])
    err = capsys.readouterr().err
    assert code == 0, err
    data = json.loads((out / "availability.json").read_text())
    assert "engine" in data or "work_pct" in json.dumps(data)
