"""The transient second law from `bench run --analyse` (in-process plant trace) and from `bench analyse BAG`
(a graph bag of `bench up`, decoded with rosbags) agree: the same transient.csv, byte for byte, and the same
plant-wide balance per engine cycle (plant_transient.csv: computed in-process, and by the graph's analyser
node on /analyser/plant_cycle)."""
import csv
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.ros
ROOT = Path(__file__).resolve().parents[2]
SCENARIO = str(ROOT / "config" / "scenarios" / "load_ramp.yaml")
SETS = ["--set", "transient_cycles=3", "--set", "ramp_time_s=0.1", "--set", "block_deg=10"]


def _bench(*args, timeout=900):
    proc = subprocess.run([sys.executable, "-m", "bench", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc


def test_transient_csv_of_bench_run_and_of_a_graph_bag_agree(tmp_path):
    _bench("run", SCENARIO, *SETS, "--out", str(tmp_path / "run"), "--analyse", "-q")
    _bench("up", SCENARIO, *SETS, "--cycles", "3", "--out", str(tmp_path / "bag"), "-q")
    _bench("analyse", str(tmp_path / "bag"), "--out", str(tmp_path / "bag_analysis"), "--no-figures")
    from_run = (tmp_path / "run/transient.csv").read_text()
    from_bag = (tmp_path / "bag_analysis/transient.csv").read_text()
    rows = list(csv.DictReader(from_run.splitlines()))
    assert {r["cylinder"] for r in rows} == {str(i) for i in range(1, 7)} and len(rows) >= 12
    assert from_bag == from_run
    plant_run = (tmp_path / "run/plant_transient.csv").read_text()
    assert (tmp_path / "bag_analysis/plant_transient.csv").read_text() == plant_run
    plant_rows = list(csv.DictReader(plant_run.splitlines()))
    assert len(plant_rows) >= 2
    for r in plant_rows:    # the plant-wide balance closes in the transient too
        assert abs(float(r["closure_pct"])) < 0.1 and float(r["plant_irreversibility_pct"]) > 0
    # bench up's report: availability.json beside the bag with the last engine cycle's plant balance
    import json

    up = json.loads((tmp_path / "bag_run" / "availability.json").read_text())
    last = plant_rows[-1]
    assert up["plant"]["closure_pct"] == float(last["closure_pct"])
    assert up["plant"]["exhaust_to_ambient_pct"] == float(last["exhaust_to_ambient_pct"])
    assert up["engine_mean"]["exhaust_pct"] > up["plant"]["exhaust_to_ambient_pct"]
    for name in ("fig11_cylinder1_terms.png", "fig12_main_vs_prechamber.png", "fig13_reduced_terms.png"):
        assert (tmp_path / "run/transient" / name).stat().st_size > 10_000, name
