"""`bench export`: a bag (written by rosbags) -> MDF4 / CSV; asammdf and the csv module read back every
channel with its unit and bit-equal values."""
import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from labdata_samples import run_trace, write_block_bag

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def bag(run_dir, tmp_path_factory):
    return write_block_bag(tmp_path_factory.mktemp("exp") / "bag", run_trace(run_dir))


def expected(bag):
    """What the bag holds, decoded with rosbags directly: name -> (unit, values)."""
    from rosbags.highlevel import AnyReader

    from bench_bag.typestore import typestore

    out = {}
    with AnyReader([bag], default_typestore=typestore()) as r:
        for conn, _, raw in r.messages():
            m = r.deserialize(raw, conn.msgtype)
            if conn.topic == "/shaft/state":
                for f, unit in (("crank_angle_deg", "deg"), ("time_s", "s"), ("speed_rad_s", "rad/s"),
                                ("engine_torque_nm", "N m"), ("friction_torque_nm", "N m")):   # .msg [units]; degCA -> deg
                    out.setdefault(f"/shaft/state/{f}", (unit, []))[1].append(getattr(m, f))
            elif conn.topic == "/daq/crank":
                v = m.values.reshape(2, -1)
                for k, name in enumerate(m.names):
                    out.setdefault(name, ("bar", []))[1].append(v[k])
            else:
                out.setdefault("/lab/value/data", ("", []))[1].append(np.array([m.data]))
    return {k: (u, np.concatenate(v)) for k, (u, v) in out.items()}


def bench(*args):
    return subprocess.run([sys.executable, "-m", "bench", *args], cwd=ROOT, capture_output=True, text=True, timeout=600)


def test_mdf4_export_reads_back_bit_equal_with_units(bag, tmp_path):
    from asammdf import MDF

    out = tmp_path / "bag.mf4"
    proc = bench("export", str(bag), "--format", "mdf4", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    want = expected(bag)
    mdf = MDF(str(out))
    try:
        for name, (unit, values) in want.items():
            s = mdf.get(name)
            assert s.unit == unit, name
            assert s.samples.dtype == np.float64 and np.array_equal(s.samples, values), name
        exported = {c.name for g in mdf.groups for c in g.channels if c.channel_type == 0} - {"cycle", "crank_deg"}
        assert exported == set(want)
        masters = {g.channel_group.acq_name: g.channels[0] for g in mdf.groups}
        assert masters["/shaft/state"].sync_type == 2 and masters["/shaft/state"].unit == "deg"   # angle master
        assert masters["/lab/value"].sync_type == 1                                              # time master
        theta = mdf.get("/shaft/state/speed_rad_s").timestamps
        assert np.array_equal(theta, run_trace_theta(bag))
    finally:
        mdf.close()


def run_trace_theta(bag):
    from rosbags.highlevel import AnyReader

    from bench_bag.typestore import typestore

    with AnyReader([bag], default_typestore=typestore()) as r:
        conns = [c for c in r.connections if c.topic == "/shaft/state"]
        return np.concatenate([r.deserialize(raw, c.msgtype).crank_angle_deg for c, _, raw in r.messages(connections=conns)])


def test_csv_export_reads_back_bit_equal_with_units(bag, tmp_path):
    out = tmp_path / "csv"
    proc = bench("export", str(bag), "--format", "csv", "--out", str(out), "--topics", "/shaft/state", "/daq/crank")
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in out.iterdir()) == ["daq_crank.csv", "shaft_state.csv"]
    want = expected(bag)
    for f in out.iterdir():
        with f.open() as fh:
            rows = list(csv.reader(fh))
        header = rows[0]
        assert header[:2] == ["cycle", "crank_deg"]
        for j, h in enumerate(header[2:], start=2):
            name, unit = h[:-1].split("[") if h.endswith("]") else (h, "")
            assert want[name][0] == unit
            assert np.array_equal(np.array([float(r[j]) for r in rows[1:]]), want[name][1]), name


def test_unknown_topic_is_refused(bag, tmp_path):
    proc = bench("export", str(bag), "--format", "mdf4", "--topics", "/nope", "--out", str(tmp_path / "x.mf4"))
    assert proc.returncode == 2 and "/nope" in proc.stderr
    assert not (tmp_path / "x.mf4").exists()
