"""What numba compiled in this node process: nothing, when the run's first step (sim_core.run.initial_state.prepare)
has filled numba's disk cache; anything else is a kernel the warm-up missed (sim_core.run.kernel_warm_up), and a
node that compiles mid-run holds the whole graph up. The nodes' closing log lines report it."""
from __future__ import annotations

import time

from numba.core import event


class CompileCounter(event.Listener):
    """Counts numba's ``numba:compile`` events (a kernel compiled, not loaded from the disk cache) and their
    wall time (a kernel compiled inside another's compilation counts once in the time)."""

    def __init__(self) -> None:
        self.kernels = 0
        self.seconds = 0.0
        self._depth = 0
        self._t0 = 0.0

    def on_start(self, ev) -> None:
        if self._depth == 0:
            self._t0 = time.perf_counter()
        self._depth += 1

    def on_end(self, ev) -> None:
        self._depth -= 1
        self.kernels += 1
        if self._depth == 0:
            self.seconds += time.perf_counter() - self._t0


COUNTER = CompileCounter()
event.register("numba:compile", COUNTER)


def summary() -> str:
    return f"numba compiled {COUNTER.kernels} kernels ({COUNTER.seconds:.1f} s)"


def process_summary() -> str:
    """The closing lines' tail: this process's CPU time and what numba compiled in it."""
    return f"process CPU {time.process_time():.2f} s; {summary()}"
