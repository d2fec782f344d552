"""The air path's half of the block coupling: which cylinder flows the manifolds take in a block.

On the Jacobi schedule (docs/components.md) the air path advances block k with the cylinders' flow increments
of block k-1, so without a prediction the manifolds receive every flow one block (K degrees) late. That lag
moves the exhaust blowdown pulses against the other cylinders' valve overlap; at K = 10 it cost 1.6 % of the
air flow and 0.7 % of pmax against K = 1 (docs/validation.md, "Block size").

``CycleFlowPredictor`` predicts the flows of block k by those at the same engine degrees one engine cycle
(720 deg) earlier, and adds the error of the previous block's prediction:

    applied(k) = P(k) + A(k-1) - P(k-1),    P(k) = A(k - 720/K) for blocks starting at theta >= 720, else 0,

with A the flows the cylinders delivered.  Every kg and J of A is applied exactly once: by block k the
manifolds have taken A(0..k-1) + P(k), so P(k) is "ahead" of the cylinders (``ahead``), and the plant's mass
closure and the plant balance count it (``flows_ahead_kg``, ``plant_balance``).  At a steady state
P(k) = A(k) and the manifolds see each flow in its own block.

Columns of a flow array (n, NCOL): intake species masses (4), intake enthalpy, exhaust species masses (4),
exhaust enthalpy; per degree, as summed over the six cylinders.
"""
from __future__ import annotations

import numpy as np

from sim_core.records import N_SPECIES

NCOL = 2 * (N_SPECIES + 1)
INTAKE_MASS = slice(0, N_SPECIES)
INTAKE_ENTHALPY = N_SPECIES
EXHAUST_MASS = slice(N_SPECIES + 1, 2 * N_SPECIES + 1)
EXHAUST_ENTHALPY = 2 * N_SPECIES + 1
CYCLE_DEG = 720


def stack(intake_mass_kg, intake_enthalpy_j, exhaust_mass_kg, exhaust_enthalpy_j) -> np.ndarray:
    """The (n, NCOL) flow array of the four flow fields ((n, 4), (n,), (n, 4), (n,))."""
    return np.column_stack((intake_mass_kg, intake_enthalpy_j, exhaust_mass_kg, exhaust_enthalpy_j))


def split(flows: np.ndarray) -> list[np.ndarray]:
    """The four flow fields of an (n, NCOL) flow array, each contiguous (the inverse of ``stack``)."""
    return [np.ascontiguousarray(flows[:, c]) for c in (INTAKE_MASS, INTAKE_ENTHALPY, EXHAUST_MASS,
                                                         EXHAUST_ENTHALPY)]


def predicted(start_deg: int) -> bool:
    """Whether the flows of the block starting at engine angle ``start_deg`` are predicted (one whole engine
    cycle of flows lies before it): the rule every party of the balance applies alike."""
    return int(start_deg) >= CYCLE_DEG


def _rows(first_deg: int, n: int):
    """The history rows of n degrees from engine angle first_deg: a slice unless they wrap around 720."""
    r0 = first_deg % CYCLE_DEG
    return slice(r0, r0 + n) if r0 + n <= CYCLE_DEG else np.arange(first_deg, first_deg + n) % CYCLE_DEG


class CycleFlowPredictor:
    """The flows the manifolds take per block (module docstring): one engine cycle of the cylinders' summed
    flows per degree, and the prediction applied in the last block."""

    def __init__(self):
        self.history = np.zeros((CYCLE_DEG, NCOL))     # actual flows at engine degree d mod 720 (latest cycle)
        self.known = np.zeros(CYCLE_DEG, dtype=bool)
        self.ahead = None                               # (n, NCOL): P of the last block, None if not predicted

    def applied(self, start_deg: int, actual_prev: np.ndarray) -> np.ndarray:
        """The flows to apply in the block starting at ``start_deg``; ``actual_prev`` (n, NCOL) are the
        cylinders' flows of the block before it (zeros for the initial outputs)."""
        n = actual_prev.shape[0]
        if start_deg > 0:
            rows = _rows(start_deg - n, n)
            self.history[rows] = actual_prev
            self.known[rows] = True
        out = actual_prev.copy()
        if self.ahead is not None:
            out -= self.ahead
        if predicted(start_deg):
            rows = _rows(start_deg, n)
            if not self.known[rows].all():
                raise ValueError(f"air path: the flow prediction for the block at theta = {start_deg} deg needs "
                                 f"the cylinder flows of one engine cycle earlier, which this air path has not "
                                 f"seen (it must run from theta = 0 or be resumed from a snapshot)")
            self.ahead = self.history[rows].copy()
            out += self.ahead
        else:
            self.ahead = None
        return out

    def ahead_kg(self) -> tuple[float, float]:
        """(intake, exhaust) mass the manifolds took ahead of the cylinders (P of the last block) [kg]."""
        if self.ahead is None:
            return 0.0, 0.0
        return float(self.ahead[:, INTAKE_MASS].sum()), float(self.ahead[:, EXHAUST_MASS].sum())
