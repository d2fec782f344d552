"""Readers and channel map on lab files written by independent writers (csv, asammdf, rosbags)."""
import numpy as np
import pytest
import yaml
from labdata_samples import cylinder_cycles, run_trace, uniform, write_bag, write_crank_csv, write_mdf, write_time_csv

from bench_labdata.channel_map import apply_map, load_map
from bench_labdata.errors import LabDataError
from bench_labdata.readers import read_bench, read_lab


@pytest.fixture(scope="module")
def trace(run_dir):
    return run_trace(run_dir)


def _map(tmp_path, channels, **extra):
    p = tmp_path / "map.yaml"
    p.write_text(yaml.safe_dump({"channels": channels, **extra}))
    return load_map(p)


def test_time_csv_with_units_is_read_and_converted_by_the_map(tmp_path, trace):
    t, n = uniform(trace["time_s"], trace["speed_rpm"], 1000.0)
    _, p = uniform(trace["time_s"], trace["boost_bar"], 1000.0)
    f = write_time_csv(tmp_path / "lab.csv", t, {"n_eng": ("rpm", n), "p_boost": ("kPa", p * 100.0)})
    lab = read_lab(f)
    assert lab.time["p_boost"].unit == "kPa" and np.allclose(lab.time["n_eng"].time_s, t, atol=1e-9)
    cmap = _map(tmp_path, {"n_eng": {"bench": "speed_rpm"}, "p_boost": {"bench": "boost_bar", "unit": "kPa"}})
    mapped = apply_map(cmap, lab)
    assert mapped.time["boost_bar"].unit == "bar"
    assert np.allclose(mapped.time["boost_bar"].values, p, rtol=1e-8)
    assert np.allclose(mapped.time["speed_rpm"].values, n, rtol=1e-8)


def test_gain_offset_and_delay_of_the_map_are_applied(tmp_path, trace):
    t, n = uniform(trace["time_s"], trace["speed_rpm"], 1000.0)
    lab = read_lab(write_time_csv(tmp_path / "lab.csv", t, {"n": ("rpm", (n - 5.0) / 2.0)}))
    m = apply_map(_map(tmp_path, {"n": {"bench": "speed_rpm", "gain": 2.0, "offset": 5.0, "delay_s": 0.01}}), lab)
    assert np.allclose(m.time["speed_rpm"].values, n, rtol=1e-8)
    assert np.allclose(m.time["speed_rpm"].time_s, t - 0.01)


def test_crank_csv_and_mdf4_angle_raster_give_the_cylinder_angle(tmp_path, trace):
    cycle, crank, p = cylinder_cycles(trace["theta_deg"], trace["p_main_bar_1"], 1)
    csvf = write_crank_csv(tmp_path / "p.csv", cycle, crank, {"pcyl1": ("bar", p)})
    mdff = write_mdf(tmp_path / "p.mf4", angle_group=(cycle, crank, {"pcyl1": ("bar", p)}))
    cmap = _map(tmp_path, {"pcyl1": {"cylinder": 1, "chamber": "main"}}, crank={"tdc_deg": 0.0})
    for f in (csvf, mdff):
        m = apply_map(cmap, read_lab(f))
        ch = m.crank["cyl1_main_p"]
        assert ch.unit == "bar"
        # lab angle 0 = firing TDC -> bench phi 180; peak pressure near there
        c0 = ch.cycles()[1]
        phi, v = ch.of_cycle(c0)
        assert phi.min() >= 0.0 and phi.max() < 720.0 and len(phi) == 720
        assert 170.0 < phi[np.argmax(v)] < 200.0


def test_mdf4_time_group_with_units_and_comments(tmp_path, trace):
    t, n = uniform(trace["time_s"], trace["speed_rpm"], 500.0)
    _, q = uniform(trace["time_s"], trace["load_torque_nm"], 500.0)
    f = write_mdf(tmp_path / "lab.mf4", time_group=(t, {"n_eng": ("rpm", n), "M": ("kN m", q / 1000.0)}))
    lab = read_lab(f)
    assert lab.time["M"].unit == "kN m" and lab.time["n_eng"].comment == "lab n_eng"
    m = apply_map(_map(tmp_path, {"n_eng": {"bench": "speed_rpm"}, "M": {"bench": "brake_torque_nm"}}), lab)
    assert np.allclose(m.time["brake_torque_nm"].values, q, rtol=1e-12)
    assert np.array_equal(m.time["speed_rpm"].values, n)


def test_bag_with_bench_and_standard_messages(tmp_path, trace):
    t, n = uniform(trace["time_s"], trace["speed_rpm"], 1000.0)
    bag = write_bag(tmp_path / "labbag", t, {"n_eng": ("rpm", n)}, float_topic=("/lab/torque", t[::10], n[::10] * 2))
    lab = read_lab(bag)
    assert np.array_equal(lab.time["n_eng"].values, np.float32(n)) and lab.time["n_eng"].unit == "rpm"   # DAQ values: float32
    assert np.allclose(lab.time["/lab/torque/data"].time_s, t[::10], atol=1e-9)
    assert np.array_equal(lab.time["/lab/torque/data"].values, n[::10] * 2)


def test_run_directory_is_read_under_daq_names(run_dir, trace):
    m = read_bench(run_dir)
    assert np.array_equal(m.time["brake_torque_nm"].values, trace["measured_torque_nm"])   # the load cell
    assert set(m.crank) >= {f"cyl{i}_main_p" for i in range(1, 7)}


@pytest.mark.parametrize("channels, words", [
    ({"nope": {"bench": "speed_rpm"}}, ["'nope'", "not in the lab file"]),
    ({"n_eng": {"bench": "speed_rmp"}}, ["speed_rmp", "unknown bench channel"]),
    ({"p_boost": {"bench": "boost_bar", "unit": "bar"}}, ["'p_boost'", "'bar'", "'kPa'"]),
    ({"rack": {"bench": "rack_mm"}}, ["'rack'", "no unit"]),
    ({"n_eng": {"bench": "boost_bar"}}, ["'n_eng'", "cannot be converted"]),
    ({"n_eng": {"bench": "speed_rpm", "unit": "furlongs_per_fortnight"}}, ["n_eng", "not a known unit"]),
])
def test_wrong_maps_are_refused_naming_the_channel(tmp_path, trace, channels, words):
    t, n = uniform(trace["time_s"], trace["speed_rpm"], 200.0)
    lab = read_lab(write_time_csv(tmp_path / "lab.csv", t, {"n_eng": ("rpm", n), "p_boost": ("kPa", n * 0 + 200.0),
                                                             "rack": (None, n * 0 + 5.0)}))
    with pytest.raises(LabDataError) as err:
        apply_map(_map(tmp_path, channels), lab)
    for w in words:
        assert w in str(err.value)


def test_truncated_csv_is_refused_naming_file_and_line(tmp_path, trace):
    t, n = uniform(trace["time_s"], trace["speed_rpm"], 200.0)
    f = write_time_csv(tmp_path / "lab.csv", t, {"n_eng": ("rpm", n), "p": ("bar", n / 1000)})
    text = f.read_text()
    lines = text.count("\n")
    mid = text.index("\n", len(text) // 2) + 7                   # 7 characters into a line: cut inside it
    assert "\n" not in text[mid - 6:mid + 1]                     # the line goes on past the cut
    for cut in (len(text) - 3, mid):
        g = tmp_path / f"cut{cut}.csv"
        g.write_text(text[:cut])
        with pytest.raises(LabDataError) as err:
            read_lab(g)
        assert str(g) in str(err.value) and "line" in str(err.value)
    assert lines > 10


def test_truncated_mdf4_is_refused_naming_file_and_byte(tmp_path, trace):
    t, n = uniform(trace["time_s"], trace["speed_rpm"], 1000.0)
    f = write_mdf(tmp_path / "lab.mf4", time_group=(t, {"n_eng": ("rpm", n)}))
    data = f.read_bytes()
    for frac in (0.3, 0.6, 0.9, 0.99):
        g = tmp_path / f"cut{frac}.mf4"
        g.write_bytes(data[:int(len(data) * frac)])
        with pytest.raises(LabDataError) as err:
            read_lab(g)
        assert str(g) in str(err.value) and f"ends at byte {int(len(data) * frac)}" in str(err.value)
