"""`bench analyse-pressure` on the plant's own 1 degCA main-chamber pressure (written as a lab would export
it, with the intake and exhaust port pressures an indicating system records beside it) reproduces the plant's
MFB50 within 1 degCA, imep within 1 % and burned-fuel energy within 3 %."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from labdata_samples import cylinder_cycles, plant_cycles, uniform, write_crank_csv, write_time_csv

ROOT = Path(__file__).resolve().parents[2]
CYLINDERS = (1, 4)


@pytest.fixture(scope="module")
def lab(steady_dir, tmp_path_factory):
    d = tmp_path_factory.mktemp("indicating")
    with np.load(steady_dir / "results.npz") as z:
        theta, t = z["shaft.crank_angle_deg"], z["shaft.time_s"]
        cols = {"n_eng": ("rpm", z["shaft.speed_rad_s"] * 30 / np.pi),
                "m_air": ("kg/h", z["air.compressor_mass_flow_kg_s"] * 3600.0),
                "T_exh": ("degC", z["air.exhaust_t_k"] - 273.15), "T_in": ("degC", z["air.intake_t_k"] - 273.15)}
        p = {i: z[f"cyl{i}.main_p_pa"] / 1e5 for i in CYLINDERS}
        ports = {k: z[f"air.{k}_p_pa"] / 1e5 for k in ("intake", "exhaust")}
    grid = {k: uniform(t, v, 2000.0) for k, (u, v) in cols.items()}
    tg = grid["n_eng"][0]
    time_csv = write_time_csv(d / "bed.csv", tg, {k: (cols[k][0], grid[k][1]) for k in cols})
    crank = {}
    for i in CYLINDERS:
        cycle, deg, pv = cylinder_cycles(theta, p[i], i)
        pin, pex = (cylinder_cycles(theta, ports[k], i)[2] for k in ("intake", "exhaust"))
        crank[i] = write_crank_csv(d / f"p{i}.csv", cycle, deg, {f"p_cyl{i}": ("bar", pv), f"p_in{i}": ("bar", pin),
                                                               f"p_ex{i}": ("bar", pex)})
    m = {"channels": {"n_eng": {"bench": "speed_rpm"}, "m_air": {"bench": "air_flow_kg_s"},
                      "T_exh": {"bench": "exhaust_manifold_t_k"}, "T_in": {"bench": "intake_manifold_t_k"},
                      **{f"p_cyl{i}": {"cylinder": i, "chamber": "main"} for i in CYLINDERS},
                      **{f"p_in{i}": {"bench": f"cyl{i}_intake_p"} for i in CYLINDERS},
                      **{f"p_ex{i}": {"bench": f"cyl{i}_exhaust_p"} for i in CYLINDERS}}}
    (d / "map.yaml").write_text(yaml.safe_dump(m))
    return d, time_csv, crank


def test_plant_pressure_reproduces_mfb50_imep_and_burned_fuel(steady_dir, lab, capsys):
    d, time_csv, crank = lab
    proc = subprocess.run([sys.executable, "-m", "bench", "analyse-pressure", str(time_csv), *map(str, crank.values()),
                           "--map", str(d / "map.yaml"), "--out", str(d / "out")], cwd=ROOT, capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    got = json.loads((d / "out" / "pressure_analysis.json").read_text())["channels"]
    checked = 0
    with capsys.disabled():
        print("\ncylinder cycle  MFB50 got/plant [deg]   imep got/plant [bar]   burned fuel got/plant [mg]")
    for i in CYLINDERS:
        truth = plant_cycles(steady_dir, i)
        for row in got[f"cyl{i}_main_p"]:
            want = truth[row["cycle"]]
            with capsys.disabled():
                print(f"{i:8d} {row['cycle']:5d}  {row['mfb50_deg']:7.2f} / {want['mfb50_deg']:6.2f}"
                      f"        {row['imep_bar']:7.3f} / {want['imep_bar']:6.3f}"
                      f"        {row['burned_fuel_mg']:7.2f} / {want['burned_fuel_mg']:7.2f}")
            assert abs(row["mfb50_deg"] - want["mfb50_deg"]) < 1.0
            assert abs(row["imep_bar"] / want["imep_bar"] - 1.0) < 0.01
            assert abs(row["burned_fuel_mg"] / want["burned_fuel_mg"] - 1.0) < 0.03
            assert row["trapped_mass_method"] == "gas_exchange"
            checked += 1
    assert checked >= 4
    assert (d / "out" / "pressure_analysis.png").stat().st_size > 1000


def test_missing_speed_is_refused(lab, tmp_path):
    d, _, crank = lab
    m = yaml.safe_load((d / "map.yaml").read_text())
    m["channels"] = {"p_cyl1": m["channels"]["p_cyl1"]}
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(m))
    proc = subprocess.run([sys.executable, "-m", "bench", "analyse-pressure", str(crank[1]), "--map",
                           str(tmp_path / "m.yaml"), "--out", str(tmp_path / "o")], cwd=ROOT, capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 2 and "speed" in proc.stderr
