"""Common part of the physics nodes: the plant snapshot they start from and the block bookkeeping."""
from __future__ import annotations

from bench_nodes.lockstep import LockstepNode
from bench_wire.header import Header
from sim_core.records import BlockWindow
from sim_core.run import snapshot as snapshots


class PhysicsNode(LockstepNode):
    """A LockstepNode around one sim_core component, continuing the plant snapshot given by parameter
    ``snapshot``: published block b >= 1 is sim_core block ``snapshot.next_block + b - 1``."""

    def __init__(self, name: str, **kwargs) -> None:
        super().__init__(name, **kwargs)
        self.declare_parameter("snapshot", "")
        path = self.get_parameter("snapshot").value
        if not path:
            raise ValueError(f"{name}: parameter snapshot is empty: the launcher passes the plant snapshot file")
        self.snap = snapshots.load(path)
        self.K = self.snap.block_deg
        self.k0 = self.snap.next_block
        self.start_time_s = float(self.snap.prev.shaft.time_s[-1])

    def warm_up(self, step) -> None:
        """Advance a copy of the component once from the snapshot (compiles the numba kernels, loads caches)
        before this node joins the start barrier, so its first real block is not late for its partners."""
        import copy

        step(copy.deepcopy(self.snap.components), self.snap.prev, self.window(1))

    def window(self, block_index: int) -> BlockWindow:
        k = self.k0 + block_index - 1
        return BlockWindow(k, k * self.K, self.K)

    def header(self, block_index: int, start_time_s: float) -> Header:
        """BlockHeader of published block ``block_index`` (0 = this run's initial state)."""
        if block_index == 0:
            return Header.make(0, self.k0 * self.K, 0, start_time_s)
        w = self.window(block_index)
        return Header.make(block_index, w.start_deg, w.n_deg, start_time_s)
