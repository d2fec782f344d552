"""The plant's Jacobi block schedule and bookkeeping, checked with tiny fake components."""
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))
from plant_fakes import fake_components  # noqa: E402

from sim_core.run.plant import Plant  # noqa: E402


@pytest.mark.parametrize("K", [1, 10, 60])
def test_every_component_sees_the_previous_block(K):
    comps = fake_components()
    plant = Plant(comps, K, swept_volume_m3=1e-3, record_cycles=1)
    plant.run_cycles(2)
    nblocks = plant.k
    assert nblocks == 2 * 720 // K
    dyno_speed = lambda k: 120.0 + 0.001 * (k + 1)  # fake dyno output of block k (k = -1: initial)
    for cyl in comps.cylinders:
        for k, speed, p_in, _, _ in cyl.log:
            # speed and manifold state from block k-1
            assert speed == dyno_speed(k - 1) if k > 0 else speed == 120.0
            assert p_in == 1.5e5 + (k - 1)
    for k, speeds in comps.pump.log:
        assert np.all(speeds == (dyno_speed(k - 1) if k > 0 else 120.0))
    for k, te, tf in comps.dyno.log:
        # cylinders' gas torque of block k-1 encodes the speed they were given in block k-1 (block k-2's)
        if k == 0:
            assert np.all(te == 0.0)
        else:
            expect = 6 * (dyno_speed(k - 2) if k > 1 else 120.0)
            assert np.allclose(te, expect, rtol=0, atol=1e-9)
            assert np.all(tf == 6.0)
    # injection commands issued in block k are delivered to the cylinders in block k+1 and land at phi = 154
    for cyl in comps.cylinders:
        for k, _, _, _, cmds in cyl.log:
            for cmd in cmds:
                lo, hi = k * K + 1, (k + 1) * K
                phi = [(t - cyl.offset) % 720 for t in range(lo, hi + 1)]
                assert 154 in phi
    fuel = [c["fuel_mg_per_cyl"] for c in plant.cycles]
    assert fuel[1] > 0


@pytest.mark.parametrize("K", [1, 10])
def test_mass_closure_with_fakes(K):
    plant = Plant(fake_components(), K, swept_volume_m3=1e-3, record_cycles=0)
    plant.run_cycles(3)
    for c in plant.cycles:
        assert abs(c["mass_closure_rel"]) < 1e-12
    assert abs(plant.mass_residual()) < 1e-15 * 1e3


def test_per_degree_records_and_cylinder_cycles():
    plant = Plant(fake_components(), 10, swept_volume_m3=1e-3, record_cycles=2)
    plant.run_cycles(3)
    pd = plant.per_degree()
    assert pd["theta_deg"].shape == (1440,)
    assert pd["theta_deg"][0] == 721 and pd["theta_deg"][-1] == 2160
    assert pd["cyl3.main_p_pa"].shape == (1440,)
    assert pd["cyl1.main_mass_kg"].shape == (1440, 4)
    complete = [c for c in plant.cylinder_cycles if c["complete"]]
    assert {c["cylinder"] for c in complete} == set(range(1, 7))
    for c in complete:
        assert c["imep_bar"] == pytest.approx(720 / 1e-3 * 1e-5)


def test_block_size_must_divide_720():
    with pytest.raises(ValueError, match="block_deg"):
        Plant(fake_components(), 7, swept_volume_m3=1e-3)
