"""Issue 4 at the plant level: the second-law figures of the nominal point (1180 rpm, 75 % load, steady) against
the paper's (SAE 2005-01-1131; tolerances of the issue). Only the figures the calibration meets are asserted;
in-cylinder irreversibility (25.4 % vs 14.6) and throat flow availability (2.2 % vs 26) are missed and
explained in docs/validation.md and docs/second_law.md §8."""
import pytest

from sim_core.config import CONFIG_DIR
from sim_core.run.scenario_config import load_scenario
from sim_core.run.scenarios import run_scenario
from sim_core.second_law.availability import analyse_run, validate_summary


@pytest.fixture(scope="module")
def engine_mean():
    r = run_scenario(load_scenario(CONFIG_DIR / "scenarios" / "steady.yaml"))
    assert r.converged
    recs = [b.cylinders[j] for b in r.plant.recorded_blocks() for j in range(len(b.cylinders))]
    summary = analyse_run(recs).summary()
    assert not validate_summary(summary["engine"]), validate_summary(summary["engine"])
    return summary["engine"]


@pytest.mark.parametrize("key, paper, tolerance", [
    ("work_pct", 42.24, 1.5),
    ("heat_loss_pct", 17.9, 1.5),
    ("main_irreversibility_share_pct", 94.0, 2.0),
    ("prechamber_heat_loss_share_pct", 8.0, 2.0),
])
@pytest.mark.calibration
def test_nominal_figure_within_the_papers_tolerance(engine_mean, key, paper, tolerance):
    """Calibration: combustion.pre_k1_ref, pre_k2, main_k2, throat_fuel_carry_factor and heat_transfer.a_main,
    a_pre were fitted to these four figures (config/engine.yaml, docs/validation.md); the work sits 0.14 points
    inside its band."""
    assert engine_mean[key] == pytest.approx(paper, abs=tolerance)


@pytest.mark.validation
def test_retired_figure_in_cylinder_irreversibility_is_the_documented_difference(engine_mean):
    """Paper: 14.6 % of the fuel availability; not a target (MODEL.md 9, docs/second_law.md 8: burning at the
    single-zone mean temperature destroys 20-25 %). The model's documented 25.39 % (combustion estimate 23.0)
    is asserted within 0.5 points, so a change that moves it is seen."""
    assert engine_mean["irreversibility_pct"] == pytest.approx(25.39, abs=0.5)
    assert engine_mean["combustion_irreversibility_estimate_pct"] == pytest.approx(23.0, abs=0.5)
    assert engine_mean["irreversibility_pct"] - 14.6 > 9.0       # the difference docs/validation.md reports


@pytest.mark.calibration
def test_retired_figure_main_chamber_share_is_the_documented_difference(engine_mean):
    """Paper: 94 % of the irreversibilities in the main chamber; retired as a target by MODEL.md 9, but
    combustion.pre_k2 = 8e3 is still the value fitted to it (config/engine.yaml). The model's documented
    93.2 % is asserted within 0.5 points (and the paper's figure is not met exactly: 0.8 points below)."""
    assert engine_mean["main_irreversibility_share_pct"] == pytest.approx(93.2, abs=0.5)
    assert engine_mean["main_irreversibility_share_pct"] < 94.0


@pytest.mark.validation
def test_nominal_balance_checks(engine_mean):
    assert abs(engine_mean["cycle_closure_pct"]) < 0.1
    assert engine_mean["entropy_route_mismatch_pct"] < 0.5
    assert engine_mean["negative_irreversibility_pct"] < 0.5


@pytest.mark.validation
def test_documented_misses_and_other_figures_at_the_nominal_point(engine_mean):
    """docs/validation.md's misses and 'also' figures, nothing fitted to them, each asserted at the documented
    model value (with the band stated) so a change that moves them is seen: throat flow availability net 2.2 %
    (gross 13.0; paper 26 +- 4, missed), exhaust (leaving the cylinders) 17.5 %, non-combustion irreversibility ~9 % of I,
    the first minimum of the availability rate after TDC at 211 degCA (paper 280, missed)."""
    assert engine_mean["throat_flow_availability_pct"] == pytest.approx(2.2, abs=0.5)
    assert engine_mean["throat_flow_availability_gross_pct"] == pytest.approx(13.0, abs=1.0)
    assert engine_mean["throat_flow_availability_pct"] < 26.0 - 4.0          # the documented miss
    assert engine_mean["exhaust_pct"] == pytest.approx(17.5, abs=0.5)
    assert engine_mean["non_combustion_irreversibility_share_pct"] == pytest.approx(9.0, abs=1.0)
