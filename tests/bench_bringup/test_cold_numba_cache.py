"""`bench up` on a machine whose numba disk cache is empty (a fresh clone, or a kernel just changed): the run's
first step compiles every kernel of the graph (sim_core.run.kernel_warm_up), so no node process compiles one.
Before, the analyser compiled the second-law kernels at its first cycle, the graph waited for it at the DDS
history bound, and the lock-step stall budget ended a fresh clone's first `make demo`."""
import os
import re

import pytest
from bench_up import SCENARIO, bench

pytestmark = pytest.mark.ros
NODES = ("dyno", "fuel_pump", "turbocharger", *(f"cylinder_{i}" for i in range(1, 7)), "analyser", "daq")


def test_a_graph_started_on_an_empty_numba_cache_compiles_nothing_in_its_nodes(tmp_path):
    cache = tmp_path / "numba_cache"
    cache.mkdir()
    out = tmp_path / "bag"
    proc = bench("up", SCENARIO, "--cycles", "2", "--out", str(out), "-q",
                 env={**os.environ, "NUMBA_CACHE_DIR": str(cache)})
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "numba kernels compiled in" in proc.stderr   # the warm-up found the cache empty and filled it
    compiled = {}
    for name in NODES:
        log = (out.with_name(out.name + "_run") / f"{name}.log").read_text()
        m = re.search(r"numba compiled (\d+) kernels", log)
        assert m, f"{name}: no compile report in its log:\n{log[-1500:]}"
        compiled[name] = int(m.group(1))
    assert compiled == {name: 0 for name in NODES}, compiled
