"""The in-process plant with the real components: mass closure, determinism, block sizes."""
import math

import numpy as np
import pytest

from sim_core.config import CONFIG_DIR
from sim_core.run.plant import RPM_PER_RAD_S
from sim_core.run.scenario_config import load_scenario
from sim_core.run.scenarios import build_plant

STEADY = CONFIG_DIR / "scenarios" / "steady.yaml"


def _plant(K, rpm=1500.0, load=75.0, record=2, extra=()):
    ls = load_scenario(STEADY, [f"speed_rpm={rpm}", f"load_pct={load}", f"block_deg={K}",
                                f"record_cycles={record}", *extra])
    plant = build_plant(ls.engine, ls.scenario)
    plant.c.dyno.hold_speed(rpm / RPM_PER_RAD_S)
    return plant


@pytest.fixture(scope="module")
def free_run():
    """K = 10, shaft free after one held cycle (so speed, boost and flows all vary), 4 cycles."""
    plant = _plant(10)
    plant.run_cycles(1)
    plant.c.dyno.hold_speed(None)
    plant.c.dyno.set_lever(0.5)
    plant.run_cycles(3)
    return plant


@pytest.mark.validation
def test_mass_closure_per_cycle(free_run):
    for c in free_run.cycles:
        # docs/validation.md: ~1e-14 relative per cycle (measured <= 2.2e-15); asserted 1e-13 (a margin of 10)
        assert abs(c["mass_closure_rel"]) < 1e-13, c
    # and the absolute residual since theta = 0, relative to the mass that went through
    through = free_run.prev.air.air_in_kg[-1]
    assert abs(free_run.mass_residual()) < 1e-9 * max(through, 1e-3)


@pytest.mark.validation
def test_cycle_summary_is_physical(free_run):
    c = free_run.cycles[-1]
    for key in ("speed_rpm", "imep_bar", "bmep_bar", "torque_nm", "power_kw", "bsfc_g_per_kwh", "boost_bar",
                "tc_speed_rpm", "rack_mm", "pmax_main_bar", "pmax_pre_bar", "fuel_mg_per_cyl"):
        assert math.isfinite(c[key]), key
    assert c["imep_bar"] > c["bmep_bar"] > 0
    # the last cycle (1500 rpm, lever 0.5): a fired cycle's pmax. Fig. 3's 40-80 bar axis (1180 rpm, 10 -> 75 %)
    # is checked where it applies, test_scenarios.py (documented miss since issue 11: 86 bar); here the model's
    # 99.5 bar must stay below the 150 bar of a robust IDI head and above a motored cycle's ~60 bar
    assert c["boost_bar"] > 0.9 and 65.0 <= c["pmax_main_bar"] <= 150.0
    assert all(c[f"fuel_mg_{i}"] > 0 for i in range(1, 7))


def test_two_runs_are_bit_identical():
    runs = []
    for _ in range(2):
        plant = _plant(10, record=1)
        plant.run_cycles(2)
        runs.append(plant.per_degree())
    a, b = runs
    assert a.keys() == b.keys()
    for k in a:
        assert np.array_equal(a[k], b[k]), k


@pytest.mark.validation
def test_block_sizes_1_and_10_agree():
    """K = 1 (strict per-degree lock-step) and K = 10 from the same start, 6 cycles at 1500 rpm: once the flow
    prediction has a cycle of history, imep, boost and pmax agree within 0.1 % and the air flow within 0.25 %
    (measured 0.06 / 0.01 / 0.05 / 0.18 % in cycles 4-6; with the manifolds one block late, as before the
    prediction, 0.3 / 0.2 / 0.7 / 1.5 %: docs/validation.md, "Block size")."""
    res = {}
    for K in (1, 10):
        plant = _plant(K, record=0)
        plant.run_cycles(6)
        res[K] = plant.cycles[3:]
        assert plant.k == 6 * 720 // K
    for c1, c10 in zip(res[1], res[10]):
        for key in ("imep_bar", "boost_bar", "pmax_main_bar"):
            assert c10[key] == pytest.approx(c1[key], rel=1e-3), (c1["cycle"], key)
        assert c10["air_kg_s"] == pytest.approx(c1["air_kg_s"], rel=2.5e-3), c1["cycle"]


def test_without_the_coupling_corrections_block_sizes_disagree():
    """The test above can fail: with the manifolds' flow prediction and the pressure extrapolation off, K = 10
    is more than 0.3 % off K = 1 in pmax by cycle 6."""
    res = {}
    for K in (1, 10):
        plant = _plant(K, record=0, extra=("turbocharger.flow_prediction=false",
                                           "cylinder.manifold_extrapolation_deg=0"))
        plant.run_cycles(6)
        res[K] = plant.cycles[-1]
    assert abs(res[10]["pmax_main_bar"] / res[1]["pmax_main_bar"] - 1.0) > 3e-3


def test_resume_from_a_snapshot_continues_bit_identically():
    import pickle

    from sim_core.run.plant import Plant
    from sim_core.run.snapshot import PlantSnapshot

    a = _plant(10, record=1)
    a.run_cycles(1)
    snap = pickle.loads(pickle.dumps(PlantSnapshot(a.c, a.prev, a.k, a.K, {})))
    a.run_cycles(1)
    b = Plant.resume(snap, a.vd, record_cycles=1)
    b.run_cycles(1)
    pa, pb = a.per_degree(), b.per_degree()
    assert pa.keys() == pb.keys()
    for k in pa:
        assert np.array_equal(pa[k], pb[k]), k
    assert abs(b.cycles[-1]["mass_closure_rel"]) < 1e-13


def test_no_cylinder_misfires_after_the_start():
    """Every cylinder starts at theta = 0 at its own phi (five of them inside a cycle); none stays misfiring."""
    plant = _plant(10, rpm=1250.0, load=100.0, record=0)
    plant.run_cycles(3)
    cc = plant.cylinder_cycles
    second = [c for c in cc if c["cycle"] == 2]
    assert len(second) == 6
    imeps = [c["imep_bar"] for c in second]
    assert min(imeps) > 0.9 * max(imeps), imeps
