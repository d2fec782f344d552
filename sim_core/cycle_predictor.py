"""The block coupling's prediction rule, shared by the components that take the cylinders' outputs per degree
(docs/components.md, "Block coupling").

On the Jacobi schedule a component advances block k with its partners' outputs of block k-1, so without a
prediction it receives every per-degree increment one block (K degrees) late. ``CyclePredictor`` predicts the
increments of block k by those at the same engine degrees one engine cycle (720 deg) earlier, and adds the error
of the previous block's prediction:

    applied(k) = P(k) + A(k-1) - P(k-1),    P(k) = A(k - 720/K) for blocks starting at theta >= 720, else 0,

with A what the partners delivered. Every increment of A is applied exactly once: by block k the component has
taken A(0..k-1) + P(k), so P(k) is "ahead" of its partners (``ahead``). At a steady state P(k) = A(k) and each
increment is applied in its own block. Users: the air path's manifolds (the cylinders' valve flows,
``sim_core.airpath.flow_predictor``) and the engine shaft (the cylinders' torques, ``sim_core.drivetrain.dyno``).
"""
from __future__ import annotations

import numpy as np

CYCLE_DEG = 720


# The prediction's correction lags one block, so it helps only while a block is short against the cycle. At
# 1500 rpm, speed held, the sixth cycle against K = 1 (docs/components.md, "Block coupling"): K = 20 with it air
# flow 0.4 %, without 5.4 %; K = 40 0.5 % / 7.7 %; K = 60 pmax +1.5 % / -1.4 %, air -7.6 % / -4.9 %; K = 180
# pmax +21 % / +1.4 %; at K = 360 and 720 it diverges (K = 720: NaN manifold pressures in the sixth block).
# Longer blocks take their partners' increments one block late, unpredicted.
MAX_PREDICTED_BLOCK_DEG = 40


def predicted(start_deg: int, n_deg: int) -> bool:
    """Whether the block of ``n_deg`` degrees starting at engine angle ``start_deg`` is predicted (one whole
    engine cycle lies before it, and the block is at most MAX_PREDICTED_BLOCK_DEG long): the rule every party
    of a balance applies alike."""
    return int(start_deg) >= CYCLE_DEG and int(n_deg) <= MAX_PREDICTED_BLOCK_DEG


def _rows(first_deg: int, n: int):
    """The history rows of n degrees from engine angle first_deg: a slice unless they wrap around 720."""
    r0 = first_deg % CYCLE_DEG
    return slice(r0, r0 + n) if r0 + n <= CYCLE_DEG else np.arange(first_deg, first_deg + n) % CYCLE_DEG


class CyclePredictor:
    """The increments a component applies per block (module docstring): one engine cycle of its inputs per
    degree (``ncol`` columns), and the prediction applied in the last block. ``owner`` and ``inputs`` name the
    component and what it predicts, for the refusal of a prediction without history."""

    def __init__(self, ncol: int, owner: str, inputs: str):
        self.owner, self.inputs = owner, inputs
        self.history = np.zeros((CYCLE_DEG, int(ncol)))   # actual inputs at engine degree d mod 720 (latest cycle)
        self.known = np.zeros(CYCLE_DEG, dtype=bool)
        self.ahead = None                                  # (n, ncol): P of the last block, None if not predicted

    def applied(self, start_deg: int, actual_prev: np.ndarray) -> np.ndarray:
        """The increments to apply in the block starting at ``start_deg``; ``actual_prev`` (n, ncol) are the
        inputs of the block before it (for block 0: what the initial outputs give)."""
        n = actual_prev.shape[0]
        if start_deg > 0:
            rows = _rows(start_deg - n, n)
            self.history[rows] = actual_prev
            self.known[rows] = True
        out = actual_prev.copy()
        if self.ahead is not None:
            out -= self.ahead
        if predicted(start_deg, n):
            rows = _rows(start_deg, n)
            if not self.known[rows].all():
                raise ValueError(f"{self.owner}: the prediction for the block at theta = {start_deg} deg needs "
                                 f"the {self.inputs} of one engine cycle earlier, which this {self.owner} has not "
                                 f"seen (it must run from theta = 0 or be resumed from a snapshot)")
            self.ahead = self.history[rows].copy()
            out += self.ahead
        else:
            self.ahead = None
        return out
