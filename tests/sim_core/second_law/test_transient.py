"""Transient second law per cylinder cycle (sim_core.second_law.transient) on a short in-process load ramp."""
from pathlib import Path

import pytest

from sim_core.run.scenario_config import load_scenario
from sim_core.run.scenarios import run_scenario
from sim_core.second_law.availability import analyse_run
from sim_core.second_law.transient import analyse_plant_trace

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def ramp():
    # 12 cycles: the load follows the brake's water fill (issue 11), the fuel per cycle doubles by ~cycle 10
    loaded = load_scenario(ROOT / "config/scenarios/load_ramp.yaml",
                           ["transient_cycles=12", "ramp_time_s=0.1", "record_cycles=2"])
    return run_scenario(loaded)


def test_every_cylinder_gets_its_complete_transient_cycles(ramp):
    rows = analyse_plant_trace(ramp.plant).rows()
    by_cyl = {c: [r for r in rows if r["cylinder"] == c] for c in range(1, 7)}
    for c, rs in by_cyl.items():
        assert len(rs) >= 3, (c, len(rs))
        cycles = [r["cycle"] for r in rs]
        assert cycles == list(range(cycles[0], cycles[0] + len(cycles))), (c, cycles)
        assert all(r["n_deg"] == 720 for r in rs)


def test_the_last_cycles_equal_the_analysis_of_the_recorded_degrees(ramp):
    # bench analyse's path: the ring buffer of the last record_cycles cycles, analysed from its first sample
    trace = analyse_plant_trace(ramp.plant)
    blocks = ramp.plant.recorded_blocks()
    batch = analyse_run([rec for b in blocks for rec in b.cylinders])
    for c, result in batch.last_cycles().items():
        assert trace.last_cycles[c].cycle == result.cycle
        assert trace.last_cycles[c].summary == result.summary, c


def test_the_ramp_shows_in_the_cycles_and_the_transient_closure_holds(ramp):
    rows = analyse_plant_trace(ramp.plant).rows()
    cyl1 = [r for r in rows if r["cylinder"] == 1]
    # 10 % -> 75 % load: the fuel availability per cycle grows through the ramp
    assert cyl1[-1]["fuel_availability_injected_j"] > 2.0 * cyl1[0]["fuel_availability_injected_j"]
    for r in rows:
        assert abs(r["cycle_closure_pct"]) <= 0.40, (r["cylinder"], r["cycle"], r["cycle_closure_pct"])
        assert r["irreversibility_j"] > 0 and r["pre_irreversibility_j"] > 0
        parts = r["main_irreversibility_j"] + r["pre_irreversibility_j"]
        assert parts == pytest.approx(r["irreversibility_j"], rel=1e-12)
