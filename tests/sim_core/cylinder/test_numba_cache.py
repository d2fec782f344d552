"""sim_core.numba_cache.guard: a kernel's disk cache is flushed when a module it inlines changes, and only then."""
import types

from sim_core.cylinder import kernel as cylinder_kernel
from sim_core.numba_cache import guard


class _FakeCache:
    def __init__(self, path):
        self.cache_path = str(path)
        self.flushes = 0

    def flush(self):
        self.flushes += 1


def _dispatcher(path):
    return types.SimpleNamespace(__name__="kernel", _cache=_FakeCache(path))


def test_flush_only_when_a_callee_module_changes(tmp_path):
    src = tmp_path / "callee.py"
    src.write_text("X = 1\n")
    callee = types.ModuleType("callee")
    callee.__file__ = str(src)
    d = _dispatcher(tmp_path / "cache")
    guard("t", [d], [callee])
    assert d._cache.flushes == 1          # first run: no stamp yet
    guard("t", [d], [callee])
    assert d._cache.flushes == 1          # unchanged sources: the cache is kept
    src.write_text("X = 2\n")
    guard("t", [d], [callee])
    assert d._cache.flushes == 2          # the callee changed: stale machine code is dropped


def test_the_cylinder_kernels_are_guarded():
    """Every cached kernel of the cylinder has a stamp of the modules it inlines (thermo, combustion, ...)."""
    from pathlib import Path

    for d in (cylinder_kernel.run_block, cylinder_kernel._rates, cylinder_kernel._combustion):
        stamp = Path(d._cache.cache_path) / f"cylinder_kernel.{d.__name__}.deps-sha256"
        assert stamp.is_file(), stamp
