"""Common part of the physics nodes: the plant snapshot they start from and the block bookkeeping."""
from __future__ import annotations

import dataclasses

import numpy as np

from bench_nodes import limits, parameters
from bench_nodes.limit_monitor import LimitMonitor, declare_limits
from bench_nodes.lockstep import LockstepNode
from bench_nodes.parameters import ParameterError
from bench_wire import convert, topics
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
        self._block_time_s = self.start_time_s    # sim time of the latest block: the stamp of our diagnostics
        self.limits = declare_limits(self)
        # the dyno applies its own alarms at its next block; the others' reach it through /diagnostics
        self.monitor = LimitMonitor(self, self.limits, reaction_delay_blocks=1 if name == "dyno" else 2)
        # the reports go out with the block they belong to, on the start gate and flushed at exit like the rest
        self._outputs[topics.DIAGNOSTICS] = self._diag
        self.fault_nan_at_block = parameters.declare(
            self, "fault_nan_at_block", 0, "TEST HOOK: at this block (0 = never) the node puts a NaN into the last "
            "sample of the first float field it publishes that is no axis (crank angle, time): the nonfinite "
            "limit's test; applies from the next block", min_value=0, max_value=2 ** 31 - 1,
            apply=lambda v: setattr(self, "fault_nan_at_block", int(v)))

    def diagnostics_stamp(self):
        return convert.time_msg(self._block_time_s)

    def monitored(self, block_index: int, t_s: float, record, topic: str, findings=()):
        """``record`` (a sim_core block record published on ``topic`` as block ``block_index``, stamped
        ``t_s``) after the limit checks: (the record, the /diagnostics messages to publish before it). The
        checks compare, nothing else: ``findings`` are the node's own, NaN / inf in any field is added here."""
        self._block_time_s = t_s
        if self.fault_nan_at_block and block_index == self.fault_nan_at_block:
            record = _with_nan(record)
        found = [limits.nonfinite(self.limits, topic, vars(record)), *findings]
        last = bool(self.stop_after_blocks) and block_index >= self.stop_after_blocks
        return record, self.monitor.report(block_index, t_s, found, last=last)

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


AXES = ("crank_angle_deg", "time_s")   # the samples' positions: the test hook leaves them alone


def _with_nan(record):
    """A copy of ``record`` whose first float array that is no axis ends with a NaN (the test hook; the node's
    state is untouched)."""
    for name, value in record.arrays().items():
        if value.dtype.kind == "f" and value.size and name not in AXES:
            bad = np.array(value, copy=True)
            bad.reshape(-1)[-1] = np.nan
            return dataclasses.replace(record, **{name: bad})
    return record
