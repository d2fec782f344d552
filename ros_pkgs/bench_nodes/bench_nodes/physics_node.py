"""Common part of the physics nodes: the plant snapshot they start from and the block bookkeeping."""
from __future__ import annotations

from bench_nodes import parameters
from bench_nodes.lockstep import LockstepNode
from bench_nodes.parameters import ParameterError
from bench_wire.header import Header
from sim_core.records import BlockWindow
from sim_core.run import snapshot as snapshots


class PhysicsNode(LockstepNode):
    """A LockstepNode around one sim_core component, continuing the plant snapshot given by parameter
    ``snapshot``: published block b >= 1 is sim_core block ``snapshot.next_block + b - 1``."""

    def __init__(self, name: str, **kwargs) -> None:
        super().__init__(name, **kwargs)
        path = parameters.declare(
            self, "snapshot", "", "path of the plant snapshot (sim_core.run.snapshot) the node continues from: "
            "the components' state and the last block's outputs; per run", read_only=True)
        if not path:
            raise ParameterError(f"{name}: parameter snapshot is empty: the launcher passes the plant snapshot file")
        self.snap = snapshots.load(path)
        self.K = int(self.snap.block_deg)
        block_deg = parameters.declare(
            self, "block_deg", self.K, "crank degrees per lock-step block (K), the same on every node of the "
            "graph: the snapshot's; given, it must equal the snapshot's", read_only=True, min_value=1,
            max_value=720, constraints="divides 720; equals the snapshot's block_deg")
        if block_deg != self.K:
            raise ParameterError(f"parameter block_deg = {block_deg} of node {self.get_name()}, but the snapshot {path} was taken "
                                 f"with block_deg = {self.K}: leave block_deg unset or give {self.K}")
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
