"""Scenarios with the real plant: steady convergence, the load-ramp transient, the full-load curve."""
import math

import numpy as np
import pytest

from sim_core.config import CONFIG_DIR
from sim_core.run.scenario_config import load_scenario
from sim_core.run.scenarios import run_scenario

STEADY = CONFIG_DIR / "scenarios" / "steady.yaml"
RAMP = CONFIG_DIR / "scenarios" / "load_ramp.yaml"


@pytest.fixture(scope="module")
def nominal():
    return run_scenario(load_scenario(STEADY))


@pytest.fixture(scope="module")
def ramp():
    return run_scenario(load_scenario(RAMP))


def test_steady_nominal_point_converges(nominal):
    r = nominal
    assert r.converged, r.notes
    last = r.steady
    assert last == r.plant.cycles[r.steady_cycles - 1]
    t_fl = r.plant.c.dyno.full_load_torque(1180 * math.pi / 30)
    assert last["torque_nm"] == pytest.approx(0.75 * t_fl, rel=2e-3)
    assert last["speed_rpm"] == pytest.approx(1180, rel=1e-9)
    for prev in r.plant.cycles[r.steady_cycles - 4:r.steady_cycles - 1]:     # the convergence window
        for key in ("imep_bar", "boost_bar"):
            assert abs(last[key] - prev[key]) < 1e-3 * abs(last[key])
    # the free shaft + governor equilibrium was set for a transient start
    eq = r.equilibrium
    assert eq["load_coefficient_nm_s2"] == pytest.approx(last["torque_nm"] / (1180 * math.pi / 30) ** 2)
    assert 0.0 <= eq["speed_lever"] <= 1.0


def test_steady_start_is_an_equilibrium_of_the_free_shaft(nominal):
    """Released from the steady state with nothing else changed, the shaft stays (within 0.5 %)."""
    import copy
    # a copy of the fixture's plant (at the end of its steady phase: the fixture stays as it is for the other
    # tests); keep running it free for 5 cycles
    plant = copy.deepcopy(nominal.plant)
    cycles_before = len(nominal.plant.cycles)
    plant.c.dyno.hold_speed(None)
    free = plant.run_cycles(5)
    for c in free:
        assert c["speed_rpm"] == pytest.approx(1180, rel=5e-3)
        assert c["rack_mm"] == pytest.approx(nominal.steady["rack_mm"], rel=2e-2)
    assert len(nominal.plant.cycles) == cycles_before and nominal.plant.c.dyno.time < plant.c.dyno.time


def _build_cycles(cyc, key, start, fraction):
    """Cycles after ``start`` (the ramp's first cycle) until ``key`` made ``fraction`` of its change."""
    v = np.array([c[key] for c in cyc])
    level = v[0] + fraction * (v[-1] - v[0])
    return int(np.flatnonzero(v >= level)[0]) - start


@pytest.mark.calibration
def test_transient_load_builds_over_tens_of_cycles_and_speed_settles(ramp):
    """Issue 11: the brake's fill makes the 0.2 s lever ramp a load change over tens of cycles
    (``dyno.fill_time_constant_s`` was fitted to 20 cycles on the brake alone; here the whole plant). With it the
    governor follows the load: the speed falls to the droop speed without the undershoot the instantaneous
    brake gave (1110 rpm at cycle 5, docs/validation.md). Figures (docs/validation.md, margins 3 rpm, 2 cycles,
    0.05 mm): 1180 -> 1120 rpm, the minimum (cycle 45) 0.07 rpm under the final value; rack 4.01 -> 9.20 mm;
    90 % of the absorbed-torque change 19 cycles after the ramp starts."""
    r = ramp
    cyc = r.plant.cycles[r.transient_from_cycle:]
    assert len(cyc) >= 65
    start = r.scenario.ramp_start_cycle               # the lever moves in cycle index `start` (0-based)
    assert cyc[start - 1]["brake_lever"] == pytest.approx(cyc[0]["brake_lever"], abs=1e-12)
    assert cyc[start + 2]["brake_lever"] == pytest.approx(cyc[-1]["brake_lever"], abs=1e-12)  # lever: 0.2 s
    n90 = _build_cycles(cyc, "load_torque_nm", start, 0.9)
    assert n90 >= 10, "the load must build over >= 10 cycles"
    assert n90 == pytest.approx(19, abs=2)
    assert _build_cycles(cyc, "brake_fill", start, 0.5) >= 3
    n0 = r.steady["speed_rpm"]
    speeds = np.array([c["speed_rpm"] for c in cyc])
    final = speeds[-5:]
    assert np.ptp(final) < 0.5, "speed must settle"
    assert final.mean() < n0 - 10.0
    assert n0 == pytest.approx(1180.0, abs=0.5)
    assert final.mean() == pytest.approx(1121.0, abs=3.0)
    assert speeds.min() == pytest.approx(final.mean(), abs=0.5)        # no undershoot below the droop speed
    racks = np.array([c["rack_mm"] for c in cyc])
    assert r.steady["rack_mm"] == pytest.approx(4.03, abs=0.05)
    assert racks[-1] == pytest.approx(9.20, abs=0.05) and racks.max() <= racks[-1] + 0.05
    boost = np.array([c["boost_bar"] for c in cyc])
    assert 1.0 <= boost.min() and boost.max() <= 1.4                   # inside Fig. 3's boost axis
    # the load cell's cycle mean lags the absorbed torque while the load builds, and meets it at the end
    lag = [c["load_torque_nm"] - c["measured_torque_nm"] for c in cyc]
    assert max(lag) > 5.0 and abs(lag[-1]) < 0.1


@pytest.mark.validation
def test_transient_rack_moves_and_cylinders_differ(ramp):
    r = ramp
    cyc = r.plant.cycles[r.transient_from_cycle:]
    rack0, rack1 = r.steady["rack_mm"], cyc[-1]["rack_mm"]
    assert rack1 > rack0 + 1.0
    spread = [max(c[f"fuel_mg_{i}"] for i in range(1, 7)) - min(c[f"fuel_mg_{i}"] for i in range(1, 7))
              for c in cyc[:15]]
    mean = np.mean([cyc[-1][f"fuel_mg_{i}"] for i in range(1, 7)])
    assert max(spread) > 0.03 * mean, "cylinders get visibly different fuel in the first cycles after the ramp"
    # at the end they are equal again
    last = cyc[-1]
    assert max(last[f"fuel_mg_{i}"] for i in range(1, 7)) - min(last[f"fuel_mg_{i}"] for i in range(1, 7)) \
        < 0.01 * mean
    for c in cyc:
        assert abs(c["mass_closure_rel"]) < 1e-13


@pytest.fixture(scope="module")
def full_load():
    out = {}
    for rpm in (1250, 1500):
        out[rpm] = run_scenario(load_scenario(STEADY, [f"speed_rpm={rpm}", "load_pct=100"]))
    return out


@pytest.mark.calibration
def test_table1_full_load_torque_and_power(full_load):
    """Issue 3: Table 1's 1520 N m at 1250 rpm and 236 kW at 1500 rpm. Calibration: fuel_pump.rated_delivery_kg,
    speed_coeff_2 and turbine.effective_area_m2 were fitted to these (with the other targets of issue 11's
    multi-point fit, scripts/calibrate_plant.py --fit)."""
    r1250, r1500 = full_load[1250], full_load[1500]
    assert r1250.converged and r1500.converged
    # docs/validation.md: model 1492.9 N m and 240.2 kW
    assert r1250.last["torque_nm"] == pytest.approx(1520, abs=45)
    assert r1500.last["power_kw"] == pytest.approx(236, abs=7)
    assert r1250.last["torque_nm"] == pytest.approx(1492.9, abs=1.0)
    assert r1500.last["power_kw"] == pytest.approx(240.2, abs=0.2)


@pytest.mark.validation
def test_full_load_bsfc_boost_and_tc_speed_in_the_papers_ranges(full_load):
    """Nothing was fitted to these: bsfc in 195-240 g/kWh, boost (absolute) on Fig. 2's 1.0-1.7 bar axis,
    T/C speed <= 45 000 rpm (docs/validation.md: 217.7 / 213.4 g/kWh, 1.454 / 1.692 bar, 35 100 / 43 300 rpm).
    Issue 11 fitted the turbine area to the 1500 rpm boost (1.5-1.7) and T/C speed (35 000-45 000): those two
    are calibration figures now, asserted in their bands here too."""
    documented = {1250: (217.7, 1.454, 35100.0), 1500: (213.4, 1.692, 43300.0)}
    for rpm, r in full_load.items():
        s = r.last
        assert 195 <= s["bsfc_g_per_kwh"] <= 240, s["bsfc_g_per_kwh"]
        assert 1.0 <= s["boost_bar"] <= 1.7, s["boost_bar"]
        assert s["tc_speed_rpm"] <= 45000, s["tc_speed_rpm"]
        bsfc, boost, tc = documented[rpm]
        assert s["bsfc_g_per_kwh"] == pytest.approx(bsfc, abs=0.5)
        assert s["boost_bar"] == pytest.approx(boost, abs=0.01)
        assert s["tc_speed_rpm"] == pytest.approx(tc, abs=200.0)


@pytest.mark.validation
def test_transient_main_chamber_pmax_is_the_documented_miss(ramp):
    """Fig. 3's pmax axis spans 40-80 bar; docs/validation.md (issue 11's engine with the brake's fill): 60.6 ->
    86.3 bar, rising with the load, the end of the ramp above the axis (missed; the multi-point fit had the
    nominal pmax <= 80 bar as a target and left it at 91 bar). Asserted at the documented values (margin 1 bar)
    so a change is seen."""
    cyc = ramp.plant.cycles[ramp.transient_from_cycle:]
    pmax = np.array([c["pmax_main_bar"] for c in cyc])
    assert ramp.steady["pmax_main_bar"] == pytest.approx(60.6, abs=1.0)
    assert pmax[-1] == pytest.approx(86.3, abs=1.0)
    assert pmax.max() <= 86.3 + 1.0
    assert 40.0 <= pmax.min() and pmax.max() > 80.0                      # the documented miss


@pytest.mark.validation
def test_part_load_bsfc_is_the_documented_miss():
    """1180 rpm, 20 % load: the paper's Fig. 2 bsfc axis is 160-230 g/kWh; the model gives 306 g/kWh
    (docs/validation.md: outside the axis), asserted within 3 g/kWh so a change is seen."""
    r = run_scenario(load_scenario(STEADY, ["load_pct=20"]))
    assert r.converged
    assert r.last["bsfc_g_per_kwh"] == pytest.approx(306.1, abs=3.0)
    assert r.last["bsfc_g_per_kwh"] > 230.0
