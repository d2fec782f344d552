"""The air path's half of the block coupling: which cylinder flows the manifolds take in a block.

Without a prediction the manifolds receive every cylinder flow one block (K degrees) late. That lag moves the
exhaust blowdown pulses against the other cylinders' valve overlap; at K = 10 it cost 1.6 % of the air flow and
0.7 % of pmax against K = 1 (docs/validation.md, "Block size").

``CycleFlowPredictor`` applies the rule of ``sim_core.cycle_predictor`` to the flows: the flows of block k are
predicted by those at the same engine degrees one engine cycle earlier, plus the error of the previous block's
prediction. What the manifolds took ahead of the cylinders (P of the last block) is counted by the plant's mass
closure and the plant balance (``flows_ahead_kg``, ``plant_balance``).

Columns of a flow array (n, NCOL): intake species masses (4), intake enthalpy, exhaust species masses (4),
exhaust enthalpy; per degree, as summed over the six cylinders.
"""
from __future__ import annotations

import numpy as np

from sim_core.cycle_predictor import CyclePredictor
from sim_core.records import N_SPECIES

NCOL = 2 * (N_SPECIES + 1)
INTAKE_MASS = slice(0, N_SPECIES)
INTAKE_ENTHALPY = N_SPECIES
EXHAUST_MASS = slice(N_SPECIES + 1, 2 * N_SPECIES + 1)
EXHAUST_ENTHALPY = 2 * N_SPECIES + 1


def stack(intake_mass_kg, intake_enthalpy_j, exhaust_mass_kg, exhaust_enthalpy_j) -> np.ndarray:
    """The (n, NCOL) flow array of the four flow fields ((n, 4), (n,), (n, 4), (n,))."""
    return np.column_stack((intake_mass_kg, intake_enthalpy_j, exhaust_mass_kg, exhaust_enthalpy_j))


def split(flows: np.ndarray) -> list[np.ndarray]:
    """The four flow fields of an (n, NCOL) flow array, each contiguous (the inverse of ``stack``)."""
    return [np.ascontiguousarray(flows[:, c]) for c in (INTAKE_MASS, INTAKE_ENTHALPY, EXHAUST_MASS,
                                                         EXHAUST_ENTHALPY)]


class CycleFlowPredictor(CyclePredictor):
    """The flows the manifolds take per block (module docstring): one engine cycle of the cylinders' summed
    flows per degree, and the prediction applied in the last block."""

    def __init__(self):
        super().__init__(NCOL, "air path", "cylinder flows")

    def ahead_kg(self) -> tuple[float, float]:
        """(intake, exhaust) mass the manifolds took ahead of the cylinders (P of the last block) [kg]."""
        if self.ahead is None:
            return 0.0, 0.0
        return float(self.ahead[:, INTAKE_MASS].sum()), float(self.ahead[:, EXHAUST_MASS].sum())
