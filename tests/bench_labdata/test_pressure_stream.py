"""The pressure analysis of a DAQ stream (bench_labdata.pressure_stream), in-process and through the
pressure_analyser node on a replayed lab bag, against `bench analyse-pressure` on the same bag and against
the plant's own truth (MFB50 within 1 degCA, imep within 1 %, burned fuel within 3 %)."""
import json
import subprocess
import sys

import pytest
from labdata_samples import ROOT, daq_bag_map, feed_daq_bag, plant_cycles, write_daq_bag

CYLINDERS = (1, 4)
SPEED, TRAPPED = 1180.0, 2600.0   # given conditions: the stream and the file analysis then see the same


@pytest.fixture(scope="module")
def lab_bag(steady_dir, tmp_path_factory):
    d = tmp_path_factory.mktemp("daq_bag")
    return write_daq_bag(d / "lab", steady_dir, CYLINDERS), daq_bag_map(d / "map.yaml", CYLINDERS)


@pytest.fixture(scope="module")
def lab_bag_with_ports(steady_dir, tmp_path_factory):
    d = tmp_path_factory.mktemp("daq_bag_ports")
    return write_daq_bag(d / "lab", steady_dir, CYLINDERS, ports=True)


def _by_cycle(rows, drop=("channel", "cylinder")):
    return {(r["channel"], r["cycle"]): {k: v for k, v in r.items() if k not in drop} for r in rows}


def test_stream_equals_the_file_analysis_with_the_same_conditions(lab_bag):
    from bench_labdata.heat_release import analyse_paths
    from bench_labdata.pressure_stream import PressureStream

    bag, cmap = lab_bag
    got = _by_cycle(feed_daq_bag(PressureStream(SPEED, TRAPPED), bag), ("channel", "cylinder", "speed_rpm", "stamp_s"))
    want = {(ch, r["cycle"]): r for ch, rows in analyse_paths([bag], cmap, speed_rpm=SPEED,
                                                               trapped_mass_mg=TRAPPED)["channels"].items() for r in rows}
    assert len(want) >= 4 and got == want


def test_replayed_lab_bag_through_the_node(lab_bag, tmp_path):
    """`bench replay BAG --analyse-pressure DIR`: the node's cycles are those of the in-process stream fed the
    bag in log-time order (conditions: the /daq/time means over each cycle), bit for bit. (The stream equals the
    file analysis, above; the file analysis's accuracy against the plant is test_analyse_pressure's.)"""
    pytest.importorskip("rclpy")
    from bench_labdata.pressure_stream import PressureStream

    bag, _ = lab_bag
    out = tmp_path / "analysis"
    proc = subprocess.run([sys.executable, "-m", "bench", "replay", str(bag), "--rate", "0", "--analyse-pressure",
                           str(out)], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    channels = json.loads((out / "pressure_analysis.json").read_text())["channels"]
    node_rows = [{"channel": ch, **r} for ch, rows in channels.items() for r in rows]
    want = _by_cycle(feed_daq_bag(PressureStream(), bag))
    assert _by_cycle(node_rows) == want   # the same numbers, bit for bit, whatever the arrival order


def test_with_the_port_pressures_the_trapped_mass_comes_from_the_gas_exchange(lab_bag, lab_bag_with_ports, steady_dir):
    """The DAQ's port channels in the stream: each cycle's trapped mass from the gas exchange (the cycle before's
    EVO to IVC), and the plant's MFB50, imep and burned fuel within the file analysis's bounds; without them the
    air-flow estimate."""
    from bench_labdata.pressure_stream import PressureStream

    truth = {i: plant_cycles(steady_dir, i) for i in CYLINDERS}
    rows = feed_daq_bag(PressureStream(), lab_bag_with_ports)
    assert {r["trapped_mass_method"] for r in rows} == {"gas_exchange"}
    checked = [r for r in rows if r["cycle"] in truth[r["cylinder"]]]   # the plant's record has whole cycles only
    assert len(checked) >= 4
    for row in checked:
        want = truth[row["cylinder"]][row["cycle"]]
        assert abs(row["mfb50_deg"] - want["mfb50_deg"]) < 1.0
        assert abs(row["imep_bar"] / want["imep_bar"] - 1.0) < 0.01
        assert abs(row["burned_fuel_mg"] / want["burned_fuel_mg"] - 1.0) < 0.03, (row["burned_fuel_mg"], want)
    assert {r["trapped_mass_method"] for r in feed_daq_bag(PressureStream(), lab_bag[0])} == {"air_flow"}
