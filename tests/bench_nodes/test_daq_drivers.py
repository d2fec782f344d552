"""DAQ drivers (bench_nodes.daq_drivers): the CSV replay driver releases lab data as the sim clock passes its
stamps; the entry-point loader finds a driver a separate package registers; bad input is named."""
import sys
import textwrap

import numpy as np
import re

import pytest

from bench_nodes.daq_drivers import BUILTIN, ReplayDriver, SimDriver, load_driver

CSV = "time_s,speed[rpm],torque[N m],note\n0.00,1180,800,1\n0.05,1179.5,805,2\n0.10,1178,820,3\n0.15,1175,860,4\n"


def _replay(tmp_path, text=CSV):
    f = tmp_path / "lab.csv"
    f.write_text(text)
    d = ReplayDriver()
    d.configure({"file": str(f)})
    d.start()
    return d


def test_replay_releases_each_row_once_as_the_clock_passes_its_stamp(tmp_path):
    d = _replay(tmp_path)
    assert d.names == ("speed", "torque", "note") and d.units == ("rpm", "N m", "")
    got = []
    for t in (-0.01, 0.0, 0.04, 0.049, 0.12, 0.12, 10.0, 11.0):
        for kind, ch in d.read(t, None):
            assert kind == "time" and ch.names == d.names and ch.units == d.units
            assert np.all(ch.axis <= t)
            got.append((t, list(ch.axis), ch.values[0].tolist()))
    assert got == [(0.0, [0.0], [1180.0]), (0.12, [0.05, 0.10], [1179.5, 1178.0]), (10.0, [0.15], [1175.0])]
    d.start()                                          # a restart replays from the first row
    assert d.read(0.2, None)[0][1].axis.tolist() == [0.0, 0.05, 0.10, 0.15]
    d.stop()


def test_replay_bad_input_is_named(tmp_path):
    with pytest.raises(ValueError, match=r"file = '.*nope.csv': no such file"):
        ReplayDriver().configure({"file": str(tmp_path / "nope.csv")})
    with pytest.raises(ValueError, match="first column must be time_s"):
        _replay(tmp_path, "t,speed[rpm]\n0,1\n")


def test_sim_driver_stamps_flows_from_the_previous_block_end():
    from types import SimpleNamespace as NS
    K = 4
    shaft = NS(crank_angle_deg=np.arange(K, dtype=float), time_s=np.array([1.0, 2.0, 3.0, 4.0]),
               speed_rad_s=np.full(K, 100.0), load_torque_nm=np.full(K, 10.0))
    air = NS(**{k: np.full(K, 1.0) for k in ("intake_p_pa", "exhaust_p_pa", "tc_speed_rad_s", "intake_t_k",
                                             "exhaust_t_k", "compressor_outlet_t_k", "compressor_mass_flow_kg_s")})
    cyl = [NS(main_p_pa=np.full(K, 1e5), pre_p_pa=np.full(K, 1e5), fuel_injected_kg=np.full(K, 1.0 / 3600))
           for _ in range(6)]
    d = SimDriver()
    d.configure({"start_time_s": 0.5})
    d.start()
    assert d.read(0.0, None) == []
    out = dict(d.read(4.0, {"shaft": shaft, "pump": NS(rack_mm=np.full(K, 5.0)), "air": air, "cylinders": cyl}))
    fuel = out["time"].values[-1]
    assert fuel.tolist() == pytest.approx([6 / 0.5, 6.0, 6.0, 6.0])   # kg/h: 6 x 1/3600 kg over 0.5 s, then 1 s
    shaft2 = NS(**{**vars(shaft), "time_s": shaft.time_s + 4.0})
    out = dict(d.read(8.0, {"shaft": shaft2, "pump": NS(rack_mm=np.full(K, 5.0)), "air": air, "cylinders": cyl}))
    assert out["time"].values[-1][0] == pytest.approx(6.0)            # the previous block ended at 4.0 s


def test_entry_point_loader_finds_a_registered_driver(tmp_path, monkeypatch):
    """A package that registers ``fake = fake_daq:FakeDriver`` in the group virtual_bench.daq_drivers (here a
    dist-info directory on sys.path) is found by name; an unknown name lists the known ones."""
    (tmp_path / "fake_daq.py").write_text(textwrap.dedent("""
        class FakeDriver:
            name = "fake"
            def configure(self, params): self.params = params
            def start(self): pass
            def read(self, sim_time_s, physical): return []
            def stop(self): pass
    """))
    dist = tmp_path / "fake_daq-1.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: fake-daq\nVersion: 1.0\n")
    (dist / "entry_points.txt").write_text("[virtual_bench.daq_drivers]\nfake = fake_daq:FakeDriver\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "fake_daq", raising=False)
    d = load_driver("fake")
    assert type(d).__name__ == "FakeDriver" and type(d).__module__ == "fake_daq"
    d.configure({"x": 1})
    assert d.params == {"x": 1}
    assert isinstance(load_driver("replay"), BUILTIN["replay"]) and isinstance(load_driver("sim"), SimDriver)
    with pytest.raises(ValueError, match=re.escape("daq driver = 'nidaq': unknown (known: ")) as refused:
        load_driver("nidaq")
    listed = str(refused.value).rpartition("(known: ")[2].rstrip(")").split(", ")
    assert {*BUILTIN, "fake"} <= set(listed) and listed == sorted(listed)
