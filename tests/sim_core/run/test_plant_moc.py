"""The plant with the injection line (fuel_pump.model: moc): what the lines inject is what the cylinders
receive, mass closes, every cylinder logs its injections, and a run is deterministic."""
import math

import numpy as np
import pytest

from sim_core.config import CONFIG_DIR
from sim_core.fuel_system import fuel_line as fl
from sim_core.run.plant import RPM_PER_RAD_S
from sim_core.run.scenario_config import load_scenario
from sim_core.run.scenarios import build_plant

STEADY = CONFIG_DIR / "scenarios" / "steady.yaml"


def _run(K=60, cycles=3, rpm=1250.0):
    ls = load_scenario(STEADY, [f"speed_rpm={rpm}", "load_pct=75", f"block_deg={K}", "record_cycles=1",
                                "fuel_pump.model=moc"])
    plant = build_plant(ls.engine, ls.scenario)
    plant.c.dyno.hold_speed(rpm / RPM_PER_RAD_S)
    injected = np.zeros(6)
    for _ in range(cycles * 720 // K):
        b = plant.step()
        injected += [float(c.fuel_injected_kg.sum()) for c in b.cylinders]
    return plant, injected


@pytest.fixture(scope="module")
def moc_run():
    return _run()


def test_cylinders_receive_what_their_lines_inject_and_mass_closes(moc_run):
    plant, injected = moc_run
    for i, cyl in enumerate(plant.c.cylinders):
        line_injected = cyl._ls[fl.LS_INJ]
        assert injected[i] > 0.0
        assert injected[i] == pytest.approx(line_injected, rel=1e-12)
        assert len(cyl.injection_log) >= 2
        last = cyl.injection_log[-1]
        assert last["mass_kg"] > 0.0 and 150.0 < last["start_deg"] < 165.0 and last["duration_deg"] > 5.0
        assert last["mean_dp_pa"] > 3e6 and last["peak_pressure_pa"] > last["mean_dp_pa"]
    for c in plant.cycles:
        assert abs(c["mass_closure_rel"]) < 1e-13, c
        assert all(math.isfinite(c[f"injection_mg_c{i}"]) for i in range(1, 7))


def test_moc_run_is_bit_identical_when_repeated(moc_run):
    plant, injected = moc_run
    plant2, injected2 = _run()
    assert np.array_equal(injected, injected2)
    assert [c["torque_nm"] for c in plant.cycles] == [c["torque_nm"] for c in plant2.cycles]
