"""sim_core.run.snapshot: a plant snapshot survives the file exactly; a foreign pickle is refused unexecuted."""
import os
import pickle

import numpy as np
import pytest

from sim_core.records import BlockWindow
from sim_core.run import snapshot
from sim_core.run.scenarios import RampCommand


def test_a_snapshot_comes_back_exactly(tmp_path):
    snap = snapshot.PlantSnapshot(components={"w": np.linspace(0.0, 1.0, 7), "window": BlockWindow(3, 30, 10)},
                                  prev=None, next_block=4, block_deg=10, meta={"scenario": "x"},
                                  ramp=RampCommand(75.0, 0.2, 2.5, 1180.0), run_blocks=72)
    back = snapshot.load(snapshot.save(snap, tmp_path / "s.pkl"))
    np.testing.assert_array_equal(back.components["w"], snap.components["w"])
    assert back.components["window"] == snap.components["window"]
    assert (back.ramp, back.run_blocks, back.meta, back.next_block) == (snap.ramp, 72, {"scenario": "x"}, 4)


class _Calls:
    """Unpickling this calls ``func(*args)``: what a malicious file would do."""

    def __init__(self, func, *args):
        self.func, self.args = func, args

    def __reduce__(self):
        return self.func, self.args


@pytest.mark.parametrize("payload", [_Calls(os.getcwd), _Calls(snapshot.save, None, "/tmp/never-written.pkl")])
def test_a_pickle_that_calls_a_function_is_refused_before_it_runs(tmp_path, payload):
    path = tmp_path / "evil.pkl"
    path.write_bytes(pickle.dumps(payload))
    with pytest.raises(ValueError, match="not a plant snapshot"):
        snapshot.load(path)
    assert not os.path.exists("/tmp/never-written.pkl")


def test_a_file_that_is_no_snapshot_is_refused(tmp_path):
    (tmp_path / "junk.pkl").write_bytes(b"not a pickle at all")
    with pytest.raises(ValueError, match="junk.pkl"):
        snapshot.load(tmp_path / "junk.pkl")
    (tmp_path / "list.pkl").write_bytes(pickle.dumps([1, 2]))
    with pytest.raises(ValueError, match="not a plant snapshot"):
        snapshot.load(tmp_path / "list.pkl")
