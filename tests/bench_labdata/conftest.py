"""One short bench run (load ramp, 6 transient cycles) shared by the lab-data tests."""
import pytest
from labdata_samples import bench_run


@pytest.fixture(scope="session")
def run_dir(tmp_path_factory):
    return bench_run(tmp_path_factory.mktemp("labdata") / "run")


@pytest.fixture(scope="session")
def steady_dir(tmp_path_factory):
    """The nominal steady point (1180 rpm, 75 %), three cycles recorded per degree."""
    import subprocess
    import sys

    from labdata_samples import ROOT

    out = tmp_path_factory.mktemp("labdata") / "steady"
    proc = subprocess.run([sys.executable, "-m", "bench", "run", str(ROOT / "config/scenarios/steady.yaml"),
                           "--set", "record_cycles=3", "--out", str(out)], cwd=ROOT, capture_output=True, text=True,
                          timeout=900)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return out
