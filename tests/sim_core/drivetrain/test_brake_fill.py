"""The hydraulic brake's water-fill dynamics (MODEL.md 6): dead time and fill/drain time constants recovered
from simulated steps, torque = k(F) w^2, the load cell's low-pass, the rotor inside G_tot, the load build-up
after the scenario's 0.2 s lever ramp."""
import dataclasses
import math
from types import SimpleNamespace as NS

import numpy as np
import pytest
from component_params import section

from sim_core.config import ConfigError, from_dict
from sim_core.drivetrain.brake_response import held_speed_run, load_build_cycles
from sim_core.drivetrain.dyno import Dyno, DynoParams, LeverRamp
from sim_core.measures.daq_channels import TIME_NAMES, time_channels
from sim_core.records import BlockWindow

DP = section("dyno", DynoParams)
RPM = math.pi / 30.0
OTHER = dataclasses.replace(DP, fill_time_constant_s=1.3, drain_time_constant_s=0.9, fill_dead_time_s=0.25)


def _fit_step(t, f, t_step, f0, f1):
    """(dead time, time constant) of a first-order step with dead time, from the samples alone (t, f at the
    end of each degree): the dead time is the start of the first degree over which f left f0 (the fill
    command is read at a degree's start, so this is the dead time rounded up to a degree), tau from a
    straight-line fit of ln|f1 - f| against t on the samples that moved (2 % ... 98 % of the change)."""
    j = int(np.flatnonzero(np.abs(f - f0) > 1e-12)[0])
    dead = t[j - 1] - t_step
    frac = (f - f0) / (f1 - f0)
    sel = (frac > 0.02) & (frac < 0.98)
    slope, _ = np.polyfit(t[sel], np.log(np.abs(f1 - f[sel])), 1)
    return dead, -1.0 / slope


@pytest.mark.validation
@pytest.mark.parametrize("params", [DP, OTHER], ids=["config", "other"])
def test_fill_step_recovers_dead_time_and_fill_time_constant(params):
    t_step = 0.05
    tr = held_speed_run(params, 1180.0, 0.2, LeverRamp(t_step, 0.0, 0.7), t_step + 8 * params.fill_time_constant_s)
    assert np.all(tr.brake_lever[tr.time_s > t_step + 1e-3] == 0.7)       # the lever steps at once ...
    dead, tau = _fit_step(tr.time_s, tr.brake_fill, t_step, 0.2, 0.7)  # ... the fill follows it late and slow
    dt_deg = (math.pi / 180.0) / (1180.0 * RPM)
    assert 0.0 <= dead - params.fill_dead_time_s < 1.001 * dt_deg
    assert tau == pytest.approx(params.fill_time_constant_s, rel=1e-6)
    assert np.all(np.diff(tr.brake_fill) >= 0) and tr.brake_fill[-1] == pytest.approx(0.7, abs=1e-3)


@pytest.mark.validation
@pytest.mark.parametrize("params", [DP, OTHER], ids=["config", "other"])
def test_drain_step_recovers_dead_time_and_drain_time_constant(params):
    t_step = 0.05
    tr = held_speed_run(params, 1180.0, 0.8, LeverRamp(t_step, 0.0, 0.3), t_step + 8 * params.drain_time_constant_s)
    dead, tau = _fit_step(tr.time_s, tr.brake_fill, t_step, 0.8, 0.3)
    dt_deg = (math.pi / 180.0) / (1180.0 * RPM)
    assert 0.0 <= dead - params.fill_dead_time_s < 1.001 * dt_deg
    assert tau == pytest.approx(params.drain_time_constant_s, rel=1e-6)
    assert params.drain_time_constant_s != params.fill_time_constant_s    # the two are told apart


def test_absorbed_torque_follows_the_fill_not_the_lever():
    w = 1180.0 * RPM
    tr = held_speed_run(DP, 1180.0, 0.2, LeverRamp(0.02, 0.2, 0.7), 1.5)
    fill_start = np.concatenate([[0.2], tr.brake_fill[:-1]])            # k over a degree: F at its start
    k = np.interp(fill_start, DP.fill_points, DP.load_coefficient_points_nm_s2)
    assert np.allclose(tr.load_torque_nm, k * w * w, rtol=1e-13)
    # at the end of the lever ramp the lever is there, the load is still far from it
    i = int(np.searchsorted(tr.time_s, 0.22))
    k_end = np.interp(0.7, DP.fill_points, DP.load_coefficient_points_nm_s2)
    assert tr.brake_lever[i + 1] == 0.7 and tr.load_torque_nm[i] < 0.3 * k_end * w * w


@pytest.mark.validation
def test_load_cell_is_a_first_order_low_pass_at_its_bandwidth():
    """Instantaneous fill: the absorbed torque steps, the load cell's reading relaxes with tau = 1/(2 pi f)."""
    p = dataclasses.replace(DP, fill_time_constant_s=0.0, drain_time_constant_s=0.0, fill_dead_time_s=0.0)
    assert 5.0 <= DP.load_cell_bandwidth_hz <= 10.0                      # MODEL.md 6
    tr = held_speed_run(p, 1180.0, 0.3, LeverRamp(0.05, 0.0, 0.6), 0.3)
    j = int(np.flatnonzero(tr.load_torque_nm > tr.load_torque_nm[0] + 1.0)[0])
    t1 = tr.load_torque_nm[j]
    assert np.all(tr.load_torque_nm[j:] == t1)
    m = tr.measured_torque_nm[j:]
    slope, _ = np.polyfit(tr.time_s[j:], np.log(t1 - m), 1)
    assert -1.0 / slope == pytest.approx(1.0 / (2 * math.pi * DP.load_cell_bandwidth_hz), rel=1e-6)
    assert np.all(m < t1) and np.all(tr.measured_torque_nm[:j] == tr.load_torque_nm[0])


def test_daq_brake_torque_channel_is_the_load_cell():
    d = Dyno(DP, 1180 * RPM, lever=0.3)
    d.set_lever_ramp(LeverRamp(0.0, 0.2, 0.7))
    prev_t = 0.0
    lags = []
    for k in range(300):
        o = d.advance(BlockWindow(k, 10 * k, 10), np.full(10, 1200.0), np.full(10, 150.0))
        pump = NS(rack_mm=np.zeros(10))
        air = NS(**{f: np.ones(10) for f in ("intake_p_pa", "exhaust_p_pa", "tc_speed_rad_s", "intake_t_k",
                                             "exhaust_t_k", "compressor_outlet_t_k", "compressor_mass_flow_kg_s")})
        ch = time_channels(o, pump, air, [NS(fuel_injected_kg=np.zeros(10))], prev_t)
        prev_t = float(o.time_s[-1])
        v = dict(zip(TIME_NAMES, ch.values))
        assert np.array_equal(v["brake_torque_nm"], o.measured_torque_nm)
        lags.append(o.load_torque_nm[-1] - o.measured_torque_nm[-1])
    assert max(lags) > 1.0            # while the load builds the reading lags the absorbed torque


def test_rotor_inertia_is_part_of_g_tot_and_counted_once():
    assert DP.inertia_kg_m2 == 15.6 and DP.rotor_inertia_kg_m2 == 5.375        # Table 1 and the paper's text
    runs = []
    for rotor in (DP.rotor_inertia_kg_m2, 1.0):
        d = Dyno(dataclasses.replace(DP, rotor_inertia_kg_m2=rotor), 1000 * RPM, lever=0.0)
        o = d.advance(BlockWindow(0, 0, 720), np.full(720, 500.0), np.full(720, 200.0))
        runs.append(o.speed_rad_s)
    assert np.array_equal(runs[0], runs[1])          # the rotor is inside G_tot, not added to it
    w0 = 1000 * RPM
    assert runs[0][-1] ** 2 == pytest.approx(w0 ** 2 + 2 * 300.0 * 4 * math.pi / DP.inertia_kg_m2, rel=1e-12)
    data = dataclasses.asdict(DP)
    with pytest.raises(ConfigError, match="rotor_inertia_kg_m2"):
        from_dict(DynoParams, dict(data, rotor_inertia_kg_m2=16.0), "dyno")


def test_settled_brake_is_the_static_map_and_hold_keeps_the_history():
    """``set_load_coefficient`` (the scenario's equilibrium) settles the fill; a later lever step (the dyno
    node's hold) still reaches the fill only after the dead time."""
    w = 1180 * RPM
    d = Dyno(DP, w)
    d.hold_speed(w)
    d.set_load_coefficient(0.05)
    assert d.fill == pytest.approx(d.lever_at(d.time)) and d.measured_torque == pytest.approx(0.05 * w * w)
    o = d.advance(BlockWindow(0, 0, 10), np.zeros(10), np.zeros(10))
    assert np.allclose(o.load_coefficient_nm_s2, 0.05, rtol=1e-12) and np.all(o.brake_fill == d.fill)
    f0 = d.fill
    d.set_lever(0.9)
    o = d.advance(BlockWindow(1, 10, 10), np.zeros(10), np.zeros(10))
    assert np.all(o.brake_lever == 0.9) and np.all(o.brake_fill == f0)   # 10 degrees << dead time


@pytest.mark.calibration
def test_load_builds_over_tens_of_cycles_after_the_scenarios_lever_ramp():
    """``dyno.fill_time_constant_s`` was fitted to this (scripts/calibrate_brake_fill.py): 10 -> 75 % at
    1180 rpm, 0.2 s lever ramp, 90 % of the torque change after 20 engine cycles (recomputed here)."""
    n90 = load_build_cycles(DP, 1180.0, 10.0, 75.0, 0.2)
    assert n90 == pytest.approx(20.0, abs=0.5)
    assert load_build_cycles(DP, 1180.0, 10.0, 75.0, 0.2, fraction=0.1) > 2.0     # and it starts late
    instant = dataclasses.replace(DP, fill_time_constant_s=0.0, drain_time_constant_s=0.0, fill_dead_time_s=0.0)
    assert load_build_cycles(instant, 1180.0, 10.0, 75.0, 0.2) < 2.0          # what the lever alone gave
