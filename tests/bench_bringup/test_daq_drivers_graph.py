"""DAQ drivers on a graph run: the ``mdf`` replay driver feeds the daq node from an MDF4 file (written by
asammdf) and the bag holds the lab channels; the example driver distribution (tests/daq_driver_example),
installed into the venv here, is loaded by name from its entry point."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bench_bag.typestore import typestore
from bench_wire import topics

pytestmark = pytest.mark.ros
ROOT = Path(__file__).resolve().parents[2]
SCENARIO = str(ROOT / "config" / "scenarios" / "load_ramp.yaml")
EXAMPLE = ROOT / "tests" / "daq_driver_example"


def bench_up(out: Path, *args):
    proc = subprocess.run([sys.executable, "-m", "bench", "up", SCENARIO, "--no-ramp", "--cycles", "2", "--out", str(out),
                           "-q", *args], cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return out


def daq_messages(bag: Path):
    from rosbags.highlevel import AnyReader

    out = {topics.DAQ_TIME: [], topics.DAQ_CRANK: []}
    with AnyReader([bag], default_typestore=typestore()) as r:
        conns = [c for c in r.connections if c.topic in out]
        for c, _, raw in r.messages(connections=conns):
            out[c.topic].append(r.deserialize(raw, c.msgtype))
    return out


def unpack(msgs, axis_field):
    axis, vals, names, units = [], {}, None, None
    for m in msgs:
        a = np.asarray(getattr(m, axis_field))
        axis.append(a)
        v = np.asarray(m.values).reshape(len(m.names), len(a))
        for k, n in enumerate(m.names):
            vals.setdefault(n, []).append(v[k])
        names, units = list(m.names), list(m.units)
    return np.concatenate(axis), {k: np.concatenate(v) for k, v in vals.items()}, names, units


def test_mdf_driver_feeds_the_daq_node_and_the_bag_holds_the_lab_channels(tmp_path):
    from asammdf import MDF, Signal

    t = np.arange(0, 20000) * 1e-3                       # 0..20 s at 1 kHz (the run's sim time is inside)
    ang = np.arange(0.0, 3000.0)                         # 3000 degCA at 1 deg
    mdf = MDF(version="4.10")
    mdf.append([Signal(1000.0 + np.sin(t), t, name="lab_speed", unit="rpm"),
                Signal(2.0 * np.cos(t), t, name="lab_boost", unit="bar")], acq_name="time raster")
    meta = ("crank_angle", 2)
    mdf.append([Signal(50.0 + np.sin(ang / 57.0), ang, name="lab_p_cyl1", unit="bar", master_metadata=meta)],
               acq_name="angle raster")
    mdf.save(str(tmp_path / "lab.mf4"), overwrite=True)
    mdf.close()
    bag = bench_up(tmp_path / "bag", "--daq-driver", "mdf", "--daq-file", str(tmp_path / "lab.mf4"))
    data = daq_messages(bag)
    assert data[topics.DAQ_TIME] and all(m.driver == "mdf" for m in data[topics.DAQ_TIME] + data[topics.DAQ_CRANK])
    ts, vals, names, units = unpack(data[topics.DAQ_TIME], "time_s")
    assert names == ["lab_speed", "lab_boost"] and units == ["rpm", "bar"]
    k0 = int(np.searchsorted(t, ts[0]))
    assert np.array_equal(ts, t[k0:k0 + len(ts)])                   # every sample once, in order, none skipped
    assert np.array_equal(vals["lab_speed"], np.float32(1000.0 + np.sin(t[k0:k0 + len(ts)])))   # values: float32
    assert ts[-1] > ts[0] + 0.15                                    # two engine cycles at ~1180 rpm: ~0.2 s
    theta, cvals, cnames, _ = unpack(data[topics.DAQ_CRANK], "crank_angle_deg")
    assert cnames == ["lab_p_cyl1"]
    n = len(theta)
    assert 2 * 720 - 10 <= n <= 2 * 720 + 10
    assert np.array_equal(cvals["lab_p_cyl1"], np.float32(50.0 + np.sin(ang[:n] / 57.0)))
    assert np.array_equal(np.diff(theta), np.ones(n - 1))


@pytest.fixture(scope="module")
def example_installed(tmp_path_factory):
    import shutil

    src = tmp_path_factory.mktemp("driver") / "example"          # build from a copy: the tree stays clean
    shutil.copytree(EXAMPLE, src, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check", "-q"]
    proc = subprocess.run(pip + ["install", "--no-deps", str(src)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    yield
    subprocess.run(pip + ["uninstall", "-y", "virtual-bench-example-daq-driver"], capture_output=True, timeout=300)


def test_example_driver_package_is_loaded_by_name_from_its_entry_point(tmp_path, example_installed):
    check = subprocess.run([sys.executable, "-c", "from bench_nodes.daq_drivers import load_driver; "
                            "d = load_driver('example_sine'); print(type(d).__module__, d.name)"],
                           capture_output=True, text=True, timeout=120)
    assert check.stdout.split() == ["example_daq_driver.driver", "example_sine"], check.stderr
    bag = bench_up(tmp_path / "bag", "--daq-driver", "example_sine")
    data = daq_messages(bag)
    ts, vals, names, units = unpack(data[topics.DAQ_TIME], "time_s")
    assert names == ["example_p_bar"] and units == ["bar"]
    assert np.allclose(np.diff(ts), 1e-3) and np.allclose(vals["example_p_bar"], 1.0 + 0.25 * np.sin(2 * np.pi * 7.0 * ts))
    theta, cvals, _, _ = unpack(data[topics.DAQ_CRANK], "crank_angle_deg")
    assert np.array_equal(cvals["example_tdc_marker"], (np.mod(theta, 720.0) == 0).astype(float))
    assert all(m.driver == "example_sine" for m in data[topics.DAQ_TIME])


def test_unknown_driver_is_refused_by_name(tmp_path):
    proc = subprocess.run([sys.executable, "-c", "from bench_nodes.daq_drivers import load_driver; load_driver('nope')"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0 and "'nope'" in proc.stderr and "mdf" in proc.stderr
