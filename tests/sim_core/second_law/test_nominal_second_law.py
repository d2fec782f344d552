"""Issue 4 at the plant level: the second-law figures of the nominal point (1180 rpm, 75 % load, steady) against
the paper's (SAE 2005-01-1131; tolerances of the issue). Targets since issue 11 (MODEL.md 9): work and heat loss; the
in-cylinder irreversibility (25.8 % vs 14.6), the main-chamber share (68 % vs 94) and the prechamber share of the
heat loss (21 % vs 8) are reported at the model's documented values (docs/validation.md, docs/second_law.md §8)."""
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
])
@pytest.mark.calibration
def test_nominal_figure_within_the_papers_tolerance(engine_mean, key, paper, tolerance):
    """Calibration: the multi-point fit of issue 11 (combustion.pre_k1_ref, main_k1_ref, heat_transfer.a_main
    and the plant constants, scripts/calibrate_plant.py --fit) had these among its targets (docs/validation.md).
    Issue 11 retired the main-chamber share (94 %) and MODEL.md 9 no longer lists the prechamber heat share."""
    assert engine_mean[key] == pytest.approx(paper, abs=tolerance)


@pytest.mark.validation
def test_retired_figure_in_cylinder_irreversibility_is_the_documented_difference(engine_mean):
    """Paper: 14.6 % of the fuel availability; not a target (MODEL.md 9, docs/second_law.md 8: burning at the
    single-zone mean temperature destroys 20-25 %). The model's documented 25.99 % (combustion estimate 23.8)
    is asserted within 0.5 points, so a change that moves it is seen."""
    assert engine_mean["irreversibility_pct"] == pytest.approx(25.99, abs=0.5)
    assert engine_mean["combustion_irreversibility_estimate_pct"] == pytest.approx(23.8, abs=0.5)
    assert engine_mean["irreversibility_pct"] - 14.6 > 9.0       # the difference docs/validation.md reports


@pytest.mark.validation
def test_retired_figures_main_chamber_and_prechamber_heat_shares_are_the_documented_difference(engine_mean):
    """Paper: 94 % of the irreversibilities in the main chamber, 8 % of the heat loss in the prechamber; not
    targets (MODEL.md 9, issue 11): the prechamber that ignites first and burns a third of the fuel takes a
    larger share of both. Asserted at the documented 68.0 % and 21.4 % (0.5 / 1 point) so a change is seen."""
    assert engine_mean["main_irreversibility_share_pct"] == pytest.approx(68.0, abs=0.5)
    assert engine_mean["prechamber_heat_loss_share_pct"] == pytest.approx(21.4, abs=1.0)
    assert engine_mean["main_irreversibility_share_pct"] < 94.0 - 2.0


@pytest.mark.validation
def test_nominal_balance_checks(engine_mean):
    assert abs(engine_mean["cycle_closure_pct"]) < 0.1
    assert engine_mean["entropy_route_mismatch_pct"] < 0.5
    assert engine_mean["negative_irreversibility_pct"] < 0.5


@pytest.mark.validation
def test_documented_misses_and_other_figures_at_the_nominal_point(engine_mean):
    """docs/validation.md's misses and 'also' figures, nothing fitted to them, each asserted at the documented
    model value (with the band stated) so a change that moves them is seen (issue 11 model): throat flow
    availability net 22.4 % (gross 29.2; paper 26 +- 4, met), exhaust (leaving the cylinders) 16.9 %, non-combustion
    irreversibility ~8 % of I, the first minimum of the availability rate after TDC at 231 degCA (paper 280,
    missed)."""
    assert engine_mean["throat_flow_availability_pct"] == pytest.approx(22.4, abs=0.5)
    assert engine_mean["throat_flow_availability_gross_pct"] == pytest.approx(29.2, abs=1.0)
    assert abs(engine_mean["throat_flow_availability_pct"] - 26.0) <= 4.0
    assert engine_mean["exhaust_pct"] == pytest.approx(16.9, abs=0.5)
    assert engine_mean["non_combustion_irreversibility_share_pct"] == pytest.approx(7.9, abs=1.0)
