"""One short bench run (load ramp, 6 transient cycles) shared by the lab-data tests."""
import pytest
from labdata_samples import bench_run


@pytest.fixture(scope="session")
def run_dir(tmp_path_factory):
    return bench_run(tmp_path_factory.mktemp("labdata") / "run")
