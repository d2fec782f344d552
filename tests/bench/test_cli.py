"""``bench run``: bad input exits 2 naming the key; a short real run writes the run directory."""
import json
import subprocess
import sys
from pathlib import Path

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


@pytest.fixture(scope="module")
def analysed_run(tmp_path_factory):
    """One short nominal run with --analyse (3 cycles, not converged), shared read-only by the tests below."""
    out = tmp_path_factory.mktemp("analysed") / "run"
    code = main(["run", STEADY, "--set", "min_cycles=2", "--set", "max_cycles=3", "--out", str(out), "--analyse",
                 "--quiet"])
    assert code == 0
    return out


def test_run_with_analyse_writes_a_second_law_table_that_balances(analysed_run):
    """availability.json holds, per cylinder, a work equal to the cycle integral of p dV of the recorded
    per-degree states (an independent route), chamber terms that add up, and a closed availability balance."""
    import numpy as np
    from bench_reports.run_io import read_cylinder_records

    data = json.loads((analysed_run / "availability.json").read_text())
    records = read_cylinder_records(analysed_run)
    assert sorted(data["cylinders"], key=int) == [str(i) for i in range(1, 7)]
    for name, c in data["cylinders"].items():
        rec = records[int(name)]
        idx = np.flatnonzero(rec.cycle == int(c["cycle"]))
        assert idx.size == 720
        if idx[-1] + 1 < rec.main_p_pa.size:
            idx = np.append(idx, idx[-1] + 1)
        p, v = rec.main_p_pa[idx], rec.main_v_m3[idx]
        pdv = float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(v)))
        assert c["work_j"] == pytest.approx(pdv, rel=5e-4), name
        assert c["main_irreversibility_j"] + c["pre_irreversibility_j"] == pytest.approx(c["irreversibility_j"])
        assert c["main_heat_loss_j"] + c["pre_heat_loss_j"] == pytest.approx(c["heat_loss_j"])
        assert c["main_irreversibility_share_pct"] + c["prechamber_irreversibility_share_pct"] == pytest.approx(100)
        # availability in (fuel burned, intake) = out (work, heat, exhaust) + destroyed + stored change
        inflow = c["fuel_availability_burned_j"] + c["intake_flow_availability_j"]
        outflow = c["work_j"] + c["heat_loss_j"] + c["irreversibility_j"] + c["exhaust_j"]
        assert abs(inflow - outflow) < 2e-4 * c["fuel_availability_burned_j"], name
        assert abs(c["cycle_closure_pct"]) < 0.05 and c["irreversibility_j"] > 0 and c["heat_loss_j"] > 0
        assert c["work_pct"] == pytest.approx(100 * c["work_j"] / c["fuel_availability_injected_j"])
    eng = data["engine"]
    mean_work = sum(c["work_j"] for c in data["cylinders"].values()) / 6
    assert eng["work_j"] == pytest.approx(mean_work, rel=1e-12)


def test_summary_and_availability_json_carry_the_plant_wide_balance(analysed_run):
    """summary.json (``plant_second_law``) and availability.json (``plant``) hold the same plant balance of the
    last recorded engine cycle, with the new keys; it closes within 0.1 % of the fuel availability."""
    summary = json.loads((analysed_run / "summary.json").read_text())["plant_second_law"]
    plant = json.loads((analysed_run / "availability.json").read_text())["plant"]
    assert summary == plant
    for key in ("exhaust_to_ambient_pct", "exhaust_pct", "intake_manifold_irreversibility_pct",
                "exhaust_manifold_irreversibility_pct", "compressor_irreversibility_pct",
                "turbine_irreversibility_pct", "aftercooler_irreversibility_pct", "aftercooler_heat_pct",
                "plant_irreversibility_pct", "brake_work_pct", "friction_pct", "closure_pct"):
        assert key in plant, key
    assert abs(plant["closure_pct"]) < 0.1
    assert plant["exhaust_to_ambient_pct"] < plant["exhaust_pct"]
    cyl = json.loads((analysed_run / "availability.json").read_text())["engine"]
    assert "exhaust_pct" in cyl and "exhaust_to_ambient_pct" not in cyl


def test_bench_analyse_of_a_run_directory(analysed_run, tmp_path, capsys):
    """``bench analyse RUN_DIR`` (on a copy of the run) prints the table and writes the same availability.json
    as ``bench run --analyse``; --no-figures writes no figures; a directory without results exits 2."""
    import shutil
    run = tmp_path / "copy"
    shutil.copytree(analysed_run, run)
    shutil.rmtree(run / "availability")
    (run / "availability.json").unlink()
    assert main(["analyse", str(run), "--no-figures"]) == 0
    out = capsys.readouterr().out
    assert "work" in out and "main share of irreversibility" in out and "cyl 6" in out
    assert "Plant-wide availability balance" in out and "exhaust to ambient (after the turbine)" in out
    assert not (run / "availability").exists()
    assert json.loads((run / "availability.json").read_text()) == \
        json.loads((analysed_run / "availability.json").read_text())
    work_row = next(line for line in out.splitlines() if line.startswith("work"))
    engine_work = json.loads((run / "availability.json").read_text())["engine"]["work_pct"]
    assert float(work_row.split()[-1]) == pytest.approx(engine_work, abs=0.006)
    assert main(["analyse", str(run)]) == 0
    assert len(list((run / "availability").glob("*.png"))) > 0
    assert main(["analyse", str(tmp_path)]) == 2
    assert "no results.npz" in capsys.readouterr().err


def test_bench_demo_is_bench_up_of_the_load_ramp_scenario(monkeypatch):
    """``bench demo`` (what ``make demo`` runs) hands ``bench up`` the load-ramp scenario with recording, the
    ramp and a process per node, its --set overrides passed through, then compares that bag with the lab file
    (the graph run itself is tested in tests/bench_bringup, the comparison in tests/bench_labdata)."""
    from bench import cmd_demo, cmd_up
    seen, compared = [], []
    monkeypatch.setattr(cmd_up, "run", lambda ns: seen.append(ns) or 0)
    monkeypatch.setattr(cmd_demo, "compare_with_lab", lambda bag: compared.append(bag) or 0)
    assert main(["demo", "--set", "transient_cycles=3", "-q"]) == 0
    (ns,) = seen
    assert ns.scenario == RAMP and ns.overrides == ["transient_cycles=3"] and ns.quiet
    assert (ns.no_record, ns.no_ramp, ns.single_process, ns.cycles) == (False, False, False, None)
    assert compared == [Path(ns.out)] and Path(ns.out).parent == REPO_ROOT / "bags"
    from sim_core.run.scenario_config import load_scenario
    assert load_scenario(ns.scenario, ns.overrides).scenario.transient_cycles == 3
