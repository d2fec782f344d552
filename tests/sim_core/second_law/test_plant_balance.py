"""Plant-wide second law (sim_core.second_law.plant_balance): the balance closes per steady engine cycle, every
irreversibility is >= 0, and each component obeys the second law -- checks that fail when a term's sign or
size is wrong, or when a record describes an impossible process."""
import copy
import dataclasses
from pathlib import Path

import numpy as np
import pytest

from sim_core.second_law.plant_balance import (
    IRREVERSIBILITY_TERMS,
    LOSS_TERMS,
    STORED_TERMS,
    PlantBalanceParams,
    balance_blocks,
    blocks_from_per_degree,
    validate_balance,
)

ROOT = Path(__file__).resolve().parents[3]


def _steady(*overrides):
    from sim_core.run.scenario_config import load_scenario
    from sim_core.run.scenarios import run_scenario

    loaded = load_scenario(ROOT / "config/scenarios/steady.yaml", ["record_cycles=3", *overrides])
    result = run_scenario(loaded)
    assert result.converged, overrides
    return loaded, result


@pytest.fixture(scope="module", params=[(), ("speed_rpm=1500", "load_pct=100")], ids=["nominal", "full_load_1500"])
def steady(request):
    loaded, result = _steady(*request.param)
    params = PlantBalanceParams.from_engine(loaded.engine)
    blocks = [result.plant.record_lead, *result.plant.recorded_blocks()]
    return params, blocks, balance_blocks(blocks, params)


def test_plant_balance_closes_per_steady_cycle_within_0_1_pct_of_the_fuel(steady):
    """fuel = brake work + friction + heat losses + exhaust to ambient + every irreversibility (+ stored change)
    within 0.1 % of the fuel availability, for each of the two fully recorded steady cycles."""
    _, _, balances = steady
    assert len(balances) == 2
    for b in balances:
        fuel = b["fuel_availability_injected_j"]
        assert fuel > 0
        rhs = (sum(b[f"{k}_j"] for k in LOSS_TERMS) + sum(b[f"{k}_j"] for k in IRREVERSIBILITY_TERMS)
               + sum(b[f"{k}_j"] for k in STORED_TERMS))
        assert abs(fuel - rhs) <= 1e-3 * fuel
        assert abs(b["closure_pct"]) <= 0.1
        # steady state: the stored availability does not change over a cycle (the cylinders, the manifolds,
        # the T/C and the shaft return to where they were)
        assert abs(b["stored_change_pct"]) < 0.05
        assert validate_balance(b) == [], validate_balance(b)


def test_every_irreversibility_is_non_negative_and_the_terms_are_where_they_belong(steady):
    _, _, balances = steady
    for b in balances:
        for k in IRREVERSIBILITY_TERMS:
            assert b[f"{k}_j"] >= 0.0, k
        for k in ("cylinder_irreversibility", "exhaust_manifold_irreversibility", "compressor_irreversibility",
                  "turbine_irreversibility", "turbocharger_friction"):
            assert b[f"{k}_j"] > 0.0, k
        # the plant total includes the cylinders' and more
        assert b["plant_irreversibility_pct"] > b["cylinder_irreversibility_pct"]
        # the turbine takes work out of the exhaust: less leaves to the ambient than left the cylinders
        assert 0.0 < b["exhaust_to_ambient_pct"] < b["exhaust_pct"]
        assert b["exhaust_pct"] - b["exhaust_to_ambient_pct"] > b["turbine_work_pct"]
        # the T/C shaft: turbine work = compressor work + bearing loss + the (small) change of its kinetic energy
        assert b["turbine_work_j"] == pytest.approx(b["compressor_work_j"] + b["turbocharger_friction_j"]
                                                    + b["turbocharger_kinetic_change_j"], rel=1e-9)
        assert abs(b["turbocharger_kinetic_change_j"]) < 0.02 * b["turbine_work_j"]
        # brake + friction = indicated work over a steady cycle
        assert b["brake_work_j"] + b["friction_j"] == pytest.approx(b["indicated_work_j"], rel=1e-3)
        # fuel not burned by EVO leaves with the exhaust (issue 11): a term of its own, < 1 % at >= 25 % load
        assert 0.0 <= b["exhaust_fuel_chemical_pct"] < 1.0


def test_each_component_balance_route_equals_its_entropy_generation(steady):
    """Compressor, aftercooler and turbine: I from the availability balance (work and flows) equals T0 S_gen
    (Gouy-Stodola) -- a flipped sign of a work, a heat or a flow term breaks the equality."""
    _, _, balances = steady
    for b in balances:
        for k in ("compressor", "aftercooler", "turbine"):
            assert b[f"{k}_irreversibility_j"] == pytest.approx(b[f"{k}_irreversibility_balance_j"], rel=1e-6,
                                                                abs=1e-6), k


def test_a_wrong_term_is_detected(steady):
    """The checks are not identities: a balance told the exhaust-manifold heat loss with its sign flipped fails
    the manifold's first law (the irreversibility, a residual, would silently absorb it); a wrong T/C
    mechanical efficiency breaks the plant closure."""
    params, blocks, balances = steady
    for good in balances:
        assert abs(good["exhaust_manifold_energy_residual_pct"]) < 1e-6
        assert abs(good["intake_manifold_energy_residual_pct"]) < 1e-6
    flipped = balance_blocks(blocks, dataclasses.replace(params, exhaust_heat_loss_w_per_k=-params.exhaust_heat_loss_w_per_k))
    for good, bad in zip(balances, flipped):
        assert abs(bad["exhaust_manifold_energy_residual_pct"]) > 1.0
        assert any("exhaust_manifold_energy_residual" in f for f in validate_balance(bad))
    wrong_mech = balance_blocks(blocks, dataclasses.replace(params, mechanical_efficiency=1.0))
    assert all(abs(b["closure_pct"]) > 0.02 for b in wrong_mech)


def _tamper(blocks, **changes):
    """A copy of the blocks with air-path record fields replaced by f(old)."""
    out = copy.deepcopy(blocks)
    for b in out:
        for name, fn in changes.items():
            setattr(b.air, name, fn(getattr(b.air, name)))
    return out


def test_impossible_processes_give_negative_irreversibilities(steady):
    """The second law per component: records describing an impossible process are flagged (I < 0)."""
    params, blocks, _ = steady
    cases = {
        # the compressor outlet below the isentropic temperature (efficiency > 1)
        "compressor_irreversibility": _tamper(blocks, compressor_outlet_t_k=lambda t: 298.15 + 0.3 * (t - 298.15)),
        # a turbine with efficiency above 1
        "turbine_irreversibility": _tamper(blocks, turbine_efficiency=lambda e: np.full_like(e, 1.3)),
    }
    for term, tampered in cases.items():
        bal = balance_blocks(tampered, params)[-1]
        assert bal[f"{term}_j"] < 0.0, term
        assert any(term in f for f in validate_balance(bal)), term
    # heat flowing from the charge air into a coolant hotter than it
    hot = balance_blocks(blocks, dataclasses.replace(params, coolant_t_k=500.0))[-1]
    assert hot["aftercooler_irreversibility_j"] < 0.0


def test_the_balance_of_a_run_directory_equals_the_in_process_one(steady, tmp_path):
    """Blocks rebuilt from the per-degree arrays of results.npz give the same balance bit for bit."""
    params, blocks, balances = steady
    from sim_core.run.plant import per_degree_of

    again = balance_blocks(blocks_from_per_degree(per_degree_of(blocks), len(blocks[0].shaft.time_s)), params)
    assert again == balances


@pytest.mark.parametrize("block_deg", [1, 10])
def test_a_run_from_the_initial_outputs_balances_from_its_first_cycle(block_deg):
    """From theta = 0 (the components' initial outputs, flagged ``initial``) every engine cycle is reported and
    closes, also at K = 1 (one-row blocks are not mistaken for initial outputs); without the flag the first
    cycle only leads in."""
    from sim_core.run.scenario_config import load_scenario
    from sim_core.run.scenarios import build_plant

    loaded = load_scenario(ROOT / "config/scenarios/steady.yaml", [f"block_deg={block_deg}"])
    plant = build_plant(loaded.engine, loaded.scenario)
    plant.c.dyno.hold_speed(1180 * np.pi / 30)
    first = plant.prev
    blocks = [plant.step() for _ in range(2 * 720 // block_deg)]
    params = PlantBalanceParams.from_engine(loaded.engine)
    from_start = balance_blocks(blocks, params, prev=first, initial=True)
    assert [b["start_deg"] for b in from_start] == [0.0, 720.0]
    for b in from_start:   # the start-up is no steady state, but the balance still closes
        assert abs(b["closure_pct"]) < 0.1, b["closure_pct"]
    assert [b["start_deg"] for b in balance_blocks(blocks, params, prev=first)] == [720.0]
    assert balance_blocks(blocks, params, prev=first)[0] == from_start[1]


def test_the_balance_closes_through_a_load_ramp_counting_what_the_shaft_and_manifolds_took_ahead():
    """Through the load build-up (free shaft, speed and torques changing every cycle) the balance closes to
    rounding, because it applies the block coupling's rule as the components do: the shaft and the manifolds
    took part of each block's cylinder work and flows one engine cycle ahead (sim_core.cycle_predictor). A
    balance that ignored the shaft's prediction would miss by a changing part of a block's work."""
    from sim_core.run.scenario_config import load_scenario
    from sim_core.run.scenarios import run_scenario

    loaded = load_scenario(ROOT / "config/scenarios/load_ramp.yaml", ["transient_cycles=12", "record_cycles=12"])
    assert loaded.engine["dyno"].torque_prediction and loaded.engine["turbocharger"].flow_prediction
    plant = run_scenario(loaded).plant
    params = PlantBalanceParams.from_engine(loaded.engine)
    balances = balance_blocks(plant.recorded_blocks(), params, prev=plant.record_lead)
    assert len(balances) == 11
    durations = [b["end_time_s"] - b["start_time_s"] for b in balances]
    assert max(durations) / min(durations) > 1.005    # the shaft slows through the ramp: a transient
    for b in balances:
        assert abs(b["closure_pct"]) < 1e-9, b["closure_pct"]
    blind = dataclasses.replace(params, torque_prediction=False)
    missed = [abs(b["closure_pct"]) for b in balance_blocks(plant.recorded_blocks(), blind, prev=plant.record_lead)]
    assert max(missed) > 1e-3, max(missed)
