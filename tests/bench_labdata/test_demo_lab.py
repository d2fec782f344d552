"""The small lab file `make demo` ends with (tests/data/demo_lab.mf4, scripts/make_demo_lab.py) against the
in-process run of the demo's scenario (bit for bit what the demo graph records): the known distortions are
recovered and the demo tolerances hold."""
import subprocess
import sys
from pathlib import Path

import pytest

from bench_labdata.compare import compare_paths

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo") / "run"
    proc = subprocess.run([sys.executable, "-m", "bench", "run", str(ROOT / "config/scenarios/load_ramp.yaml"), "--out",
                           str(out)], cwd=ROOT, capture_output=True, text=True, timeout=1200)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return out


def test_demo_lab_file_recovers_its_distortions_within_the_demo_tolerances(demo_run, tmp_path):
    r = compare_paths(demo_run, ROOT / "tests/data/demo_lab.mf4", ROOT / "config/labdata/demo.yaml", tmp_path,
                      ROOT / "config/labdata/demo_tolerances.yaml")
    assert r.ok, r.violations
    assert abs(r.shift_s - 0.020) < 1 / 200.0                       # one sample of the 200 Hz raster
    assert abs(r.channels["brake_torque_nm"]["gain"] / 1.02 - 1) < 0.05 * 0.02
    assert abs(r.channels["speed_rpm"]["rmse"] / 2.0 - 1) < 0.05
    p = r.pressure["cyl1_main_p"]
    assert abs(p["tdc_offset_deg"] - 0.5) < 0.2 and abs(p["rmse"] / 0.3 - 1) < 0.05
    assert (tmp_path / "report.html").is_file() and (tmp_path / "comparison.json").is_file()
