"""`bench compare` recovers known distortions of lab files made from a bench run by independent writers:
white noise, a gain error, a time shift, dropped samples, a TDC offset; wrong maps are refused (exit 2)."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from labdata_samples import cylinder_cycles, run_trace, uniform, write_crank_csv, write_mdf, write_time_csv

from bench_labdata.compare import compare_paths

ROOT = Path(__file__).resolve().parents[2]
SHIFT_S = 0.0123          # the lab clock is 12.3 ms late
RATE_HZ = 1000.0
NOISE_RPM = 3.0           # white noise on the speed
GAIN = 1.04               # torque transducer reads 4 % high
TDC_DEG = 0.8             # the indicating system's TDC is 0.8 degCA early: its angles read 0.8 high
P_NOISE_BAR = 0.4
DROP = 0.07               # 7 % of the time samples and 3 % of the crank samples lost


def bench(*args):
    return subprocess.run([sys.executable, "-m", "bench", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=600)


@pytest.fixture(scope="module")
def lab_files(run_dir, tmp_path_factory):
    d = tmp_path_factory.mktemp("lab")
    tr = run_trace(run_dir)
    rng = np.random.default_rng(14)
    t, n = uniform(tr["time_s"], tr["speed_rpm"], RATE_HZ)
    _, q = uniform(tr["time_s"], tr["measured_torque_nm"], RATE_HZ)
    _, b = uniform(tr["time_s"], tr["boost_bar"], RATE_HZ)
    keep = np.sort(rng.choice(len(t), int(round(len(t) * (1 - DROP))), replace=False))
    keep[0], keep[-1] = 0, len(t) - 1
    cols = {"n_eng": ("rpm", (n + rng.normal(0.0, NOISE_RPM, len(t)))[keep]),
            "M_brake": ("N m", (GAIN * q)[keep]), "p_boost": ("kPa", (100.0 * b)[keep])}
    time_csv = write_time_csv(d / "time.csv", t[keep] + SHIFT_S, cols)
    cycle, crank, p = cylinder_cycles(tr["theta_deg"], tr["p_main_bar_1"], 1)
    keep_c = np.sort(rng.choice(len(p), int(round(len(p) * 0.97)), replace=False))
    p_lab = (p + rng.normal(0.0, P_NOISE_BAR, len(p)))[keep_c]
    crank_csv = write_crank_csv(d / "p.csv", cycle[keep_c] - cycle[0], crank[keep_c] + TDC_DEG, {"p_cyl1": ("bar", p_lab)})
    both_mf4 = write_mdf(d / "lab.mf4", time_group=(t[keep] + SHIFT_S, cols),
                         angle_group=(cycle[keep_c] - cycle[0], crank[keep_c] + TDC_DEG, {"p_cyl1": ("bar", p_lab)}))
    return {"csv": [time_csv, crank_csv], "mf4": both_mf4, "time_csv": time_csv, "crank_mf4": both_mf4,
            "dropped": len(t) - len(keep), "torque_mean": float(np.mean(GAIN * q)), "dir": d}


MAP = ROOT / "config" / "labdata" / "test_bed.yaml"


@pytest.mark.parametrize("kind", ["csv", "mf4"])
def test_time_shift_noise_gain_and_dropped_samples_are_recovered(run_dir, lab_files, tmp_path, kind):
    r = compare_paths(run_dir, lab_files[kind], MAP, tmp_path / "out")
    assert abs(r.shift_s - SHIFT_S) < 1.0 / RATE_HZ, r.shift_s
    speed, torque, boost = r.channels["speed_rpm"], r.channels["brake_torque_nm"], r.channels["boost_bar"]
    assert abs(speed["rmse"] / NOISE_RPM - 1.0) < 0.05, speed
    assert abs((torque["gain"] - 1.0) / (GAIN - 1.0) - 1.0) < 0.05, torque
    injected_mean = (GAIN - 1.0) / GAIN * torque["lab_mean"]
    assert abs(torque["mean_error"] / injected_mean - 1.0) < 0.05, torque
    assert abs(boost["mean_error"]) < 1e-3 * boost["bench_mean"] and boost["rmse"] < 1e-3 * boost["bench_mean"]
    assert speed["dropped_samples"] == lab_files["dropped"]
    saved = json.loads((tmp_path / "out" / "comparison.json").read_text())
    assert saved["channels"]["speed_rpm"]["rmse"] == pytest.approx(speed["rmse"])
    assert "data:image/png;base64," in (tmp_path / "out" / "report.html").read_text()


@pytest.mark.parametrize("kind", ["csv", "mf4"])
def test_tdc_offset_noise_and_pressure_metrics(run_dir, lab_files, tmp_path, kind):
    r = compare_paths(run_dir, lab_files[kind], MAP, tmp_path / "out", figures=False)
    p = r.pressure["cyl1_main_p"]
    assert abs(p["tdc_offset_deg"] - TDC_DEG) < 0.2, p["tdc_offset_deg"]
    assert abs(p["rmse"] / P_NOISE_BAR - 1.0) < 0.05, p["rmse"]
    assert len(p["cycles"]) >= 4
    err = p["metric_mean_error"]
    assert abs(err["imep_bar"]) < 0.05 and 0.0 < err["pmax_bar"] < 3 * P_NOISE_BAR, err   # noise lifts the peak


def test_without_noise_the_tdc_corrected_metrics_agree(run_dir, lab_files, tmp_path):
    """Only a TDC offset (and dropped samples): after the fit, every per-cycle metric is the bench's."""
    tr = run_trace(run_dir)
    cycle, crank, p = cylinder_cycles(tr["theta_deg"], tr["p_main_bar_1"], 1)
    keep = np.sort(np.random.default_rng(3).choice(len(p), int(len(p) * 0.98), replace=False))
    f = write_crank_csv(tmp_path / "p.csv", cycle[keep] - cycle[0], crank[keep] - 1.3, {"p_cyl1": ("bar", p[keep])})
    m = yaml.safe_load(MAP.read_text())
    m["channels"] = {"p_cyl1": m["channels"]["p_cyl1"]}
    m.pop("time")
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(m))
    r = compare_paths(run_dir, f, tmp_path / "m.yaml", tmp_path / "out", figures=False)
    got = r.pressure["cyl1_main_p"]
    assert abs(got["tdc_offset_deg"] + 1.3) < 0.02, got["tdc_offset_deg"]
    for c in got["cycles"]:
        assert c["lab_cycle"] + cycle[0] == c["bench_cycle"]
        e = c["error"]
        assert abs(e["pmax_bar"]) < 0.05 and abs(e["imep_bar"]) < 0.01 and abs(e["mfb50_deg"]) < 0.2, c


def test_cli_exit_1_over_tolerance_and_0_within(run_dir, lab_files, tmp_path):
    tight, loose = tmp_path / "tight.yaml", tmp_path / "loose.yaml"
    tight.write_text(yaml.safe_dump({"channels": {"brake_torque_nm": {"mean_error": 1.0}}}))
    loose.write_text(yaml.safe_dump({"channels": {"speed_rpm": {"rmse": 10.0}, "boost_bar": {"max_abs_error": 0.01}}}))
    bad = bench("compare", str(run_dir), *map(str, lab_files["csv"]), "--map", str(MAP), "--tolerances", str(tight),
                "--out", str(tmp_path / "a"), "--no-figures")
    assert bad.returncode == 1, bad.stderr
    assert "channels.brake_torque_nm.mean_error" in bad.stdout
    good = bench("compare", str(run_dir), *map(str, lab_files["csv"]), "--map", str(MAP), "--tolerances", str(loose),
                 "--out", str(tmp_path / "b"), "--no-figures")
    assert good.returncode == 0, good.stdout + good.stderr
    assert "speed_rpm" in good.stdout and "all met" in good.stdout


@pytest.mark.parametrize("change, words", [
    ({"channels": {"n_eng": {"bench": "speed_rpm", "unit": "rpm"}, "p_boostx": {"bench": "boost_bar", "unit": "kPa"}}},
     ["p_boostx"]),
    ({"channels": {"n_eng": {"bench": "speed_rpm", "unit": "rpm"}, "p_boost": {"bench": "boost_bar", "unit": "bar"}}},
     ["p_boost", "'bar'", "'kPa'"]),
    ({"channels": {"n_eng": {"bench": "speed_rpm"}, "M_brake": {"bench": "brake_torque_nm", "unit": "N m"}}}, None),
])
def test_wrong_maps_exit_2_naming_the_channel_and_write_nothing(run_dir, lab_files, tmp_path, change, words):
    f = lab_files["time_csv"]
    if words is None:        # a lab file without the torque unit, a map without one: missing unit
        text = f.read_text().replace("M_brake[N m]", "M_brake")
        f = tmp_path / "nounit.csv"
        f.write_text(text)
        change = {"channels": {"n_eng": {"bench": "speed_rpm"}, "M_brake": {"bench": "brake_torque_nm"}}}
        words = ["M_brake", "no unit"]
    m = tmp_path / "map.yaml"
    m.write_text(yaml.safe_dump(change))
    out = tmp_path / "out"
    proc = bench("compare", str(run_dir), str(f), "--map", str(m), "--out", str(out))
    assert proc.returncode == 2, proc.stderr
    for w in words:
        assert w in proc.stderr
    assert not out.exists()


def test_a_port_pressure_is_refused_naming_it(run_dir, lab_files, tmp_path):
    """The bench record has port channels (the manifolds' pressure), but compare scores chamber pressures (pmax,
    imep, MFB): a lab port pressure mapped for a comparison exits 2 naming it and where it belongs."""
    m = tmp_path / "map.yaml"
    m.write_text(yaml.safe_dump({"channels": {"n_eng": {"bench": "speed_rpm", "unit": "rpm"},
                                              "p_cyl1": {"bench": "cyl1_intake_p", "unit": "bar"}}}))
    out = tmp_path / "out"
    proc = bench("compare", str(run_dir), *map(str, lab_files["csv"]), "--map", str(m), "--out", str(out))
    assert proc.returncode == 2, proc.stderr
    assert "cyl1_intake_p" in proc.stderr and "analyse-pressure" in proc.stderr
    assert not out.exists()


def test_truncated_lab_files_exit_2_naming_file_and_position(run_dir, lab_files, tmp_path):
    for key in ("time_csv", "crank_mf4"):
        data = lab_files[key].read_bytes()
        cut = tmp_path / f"cut_{lab_files[key].name}"
        cut.write_bytes(data[:int(len(data) * 0.7)])
        out = tmp_path / f"out_{key}"
        proc = bench("compare", str(run_dir), str(cut), "--map", str(MAP), "--out", str(out))
        # (the map's other channels are missing from a single file, but the truncation is found first)
        assert proc.returncode == 2, proc.stderr
        assert str(cut) in proc.stderr and ("line" in proc.stderr or "byte" in proc.stderr)
        assert not out.exists()


def test_trigger_alignment_on_a_level_crossing(run_dir, tmp_path):
    """The trigger on the brake torque (the load cell's filtered channel, rising once through the level)
    halfway through the load build-up, in a lab file whose torque has no gain error (a trigger channel: a
    gain would move the crossing). Not on the boost: it pulsates with the exhaust blowdowns by more than it
    rises over one pulse, so its first crossing is one pulse (17 ms) early or late depending on which lab
    samples were dropped."""
    tr = run_trace(run_dir)
    rng = np.random.default_rng(15)
    t, n = uniform(tr["time_s"], tr["speed_rpm"], RATE_HZ)
    _, q = uniform(tr["time_s"], tr["measured_torque_nm"], RATE_HZ)
    keep = np.sort(rng.choice(len(t), int(round(len(t) * (1 - DROP))), replace=False))
    keep[0], keep[-1] = 0, len(t) - 1
    lab = write_time_csv(tmp_path / "time.csv", t[keep] + SHIFT_S,
                         {"n_eng": ("rpm", (n + rng.normal(0.0, NOISE_RPM, len(t)))[keep]), "M_brake": ("N m", q[keep])})
    level = 0.5 * (q[0] + q[-1])
    m = yaml.safe_load(MAP.read_text())
    m["channels"] = {k: v for k, v in m["channels"].items() if k in ("n_eng", "M_brake")}
    m["time"] = {"align": "trigger", "channel": "M_brake", "trigger_level": float(level)}     # N m
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(m))
    r = compare_paths(run_dir, lab, tmp_path / "m.yaml", tmp_path / "out", figures=False)
    assert abs(r.shift_s - SHIFT_S) < 1.0 / RATE_HZ, r.shift_s
    assert abs(r.channels["speed_rpm"]["rmse"] / NOISE_RPM - 1.0) < 0.05


def test_steady_window_means(run_dir, lab_files, tmp_path):
    m = yaml.safe_load(MAP.read_text())
    m["channels"].pop("p_cyl1")
    t = run_trace(run_dir)["time_s"]
    m["windows"] = [{"name": "end", "start_s": float(t[-1] - 0.2), "end_s": float(t[-1])}]
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(m))
    r = compare_paths(run_dir, lab_files["time_csv"], tmp_path / "m.yaml", tmp_path / "out", figures=False)
    w = r.windows["end"]["channels"]
    torque = w["brake_torque_nm"]
    assert abs(torque["difference"] / ((GAIN - 1.0) * torque["bench_mean"]) - 1.0) < 0.05
    assert abs(w["speed_rpm"]["difference"]) < 5 * NOISE_RPM / np.sqrt(150)      # noise averages out
