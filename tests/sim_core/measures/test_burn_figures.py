"""Burn-shape figures of one cylinder cycle (sim_core.measures.burn_figures) on a synthetic record."""
from types import SimpleNamespace

import numpy as np
import pytest

from sim_core.measures.burn_figures import burn_figures


def _record(dribble_kg):
    """720 degrees (ends 1 … 720 → 0 … 719): a 40 mg half-sine injection over 150-175 °CA burned 10° later,
    and ``dribble_kg`` entering in the degree ending at 136 (the line's sac at its window's start)."""
    phi_end = np.arange(1.0, 721.0)
    inj = np.zeros(720)
    start = np.arange(150, 175)
    inj[start] = np.sin(np.pi * (start - 150 + 0.5) / 25.0)
    inj *= 40e-6 / inj.sum()
    inj[135] += dribble_kg
    burned = np.roll(inj, 10)
    flat = np.ones(720)
    return SimpleNamespace(crank_angle_deg=phi_end % 720.0, fuel_injected_kg=inj, main_fuel_burned_kg=0.6 * burned,
                           pre_fuel_burned_kg=0.4 * burned, main_p_pa=1e5 * flat, pre_p_pa=1e5 * flat,
                           main_t_k=300 * flat, pre_t_k=300 * flat)


@pytest.mark.parametrize("dribble_kg", [0.0, 4e-10])
def test_the_start_of_injection_is_the_injections_first_degree_not_a_sac_dribble(dribble_kg):
    """With the line model the sac decompresses into the prechamber when the line's window opens (4e-4 mg at
    135 °CA, 1250 rpm full load): until 2026-12-25 that was read as the start of injection (SOI 135 °CA and
    SOI -> 1 % burned 29.6 °CA at the nominal point with moc)."""
    f = burn_figures(_record(dribble_kg), 4.4e7)
    assert f["soi_deg"] == 150.0
    assert f["fuel_injected_mg"] == pytest.approx(40.0 + dribble_kg * 1e6, rel=1e-12)
