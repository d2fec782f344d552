"""bench study --cluster: a local Dask distributed cluster of 2 worker processes gives the serial study.csv."""
import io

import pytest
from study_samples import write_tiny_spec

from bench_studies.spec import load_spec
from bench_studies.study import run_study

distributed = pytest.importorskip("distributed")


def test_a_local_dask_cluster_of_two_workers_gives_the_serial_result(tmp_path):
    spec = load_spec(write_tiny_spec(tmp_path / "tiny.yaml"))
    serial = run_study(spec, tmp_path / "serial", workers=1, figures=False, stream=io.StringIO())
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  host="127.0.0.1") as cluster:
        with distributed.Client(cluster) as client:
            assert len(client.scheduler_info()["workers"]) == 2
        stream = io.StringIO()
        on_dask = run_study(spec, tmp_path / "dask", cluster=cluster.scheduler_address, figures=False,
                            stream=stream)
    assert serial.ran == on_dask.ran == 4 and not on_dask.failed
    assert (tmp_path / "dask/study.csv").read_text() == (tmp_path / "serial/study.csv").read_text()
    assert "4/4 points" in stream.getvalue()
    # on a cluster the run directories stay on the workers: only point.json and curves.npz are kept here
    assert not any((tmp_path / "dask/points").glob("*/run"))
