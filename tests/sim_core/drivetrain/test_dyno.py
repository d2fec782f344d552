import dataclasses
import math

import numpy as np
import pytest
from component_params import section

from sim_core.cycle_predictor import MAX_PREDICTED_BLOCK_DEG
from sim_core.drivetrain.dyno import Dyno, DynoParams, LeverRamp, StallError
from sim_core.records import BlockWindow

DP = section("dyno", DynoParams)
RPM = math.pi / 30.0
DTH = math.pi / 180.0


def run(d, te, tf, n, K=1, start=0):
    outs = []
    for k in range(n // K):
        outs.append(d.advance(BlockWindow(k, start + k * K, K), np.full(K, te), np.full(K, tf)))
    return {f: np.concatenate([getattr(o, f) for o in outs]) for f in outs[0].arrays()}


@pytest.mark.validation
@pytest.mark.parametrize("K", [1, 10, 720])
def test_constant_net_torque_gives_the_analytic_speed_change(K):
    d = Dyno(DP, 1000 * RPM, lever=0.0)
    T = 300.0
    out = run(d, 500.0, 200.0, 720, K)
    w0 = 1000 * RPM
    w = np.sqrt(w0 ** 2 + 2 * T * DTH * np.arange(1, 721) / DP.inertia_kg_m2)
    assert np.allclose(out["speed_rad_s"], w, rtol=1e-13)
    alpha = T / DP.inertia_kg_m2
    assert np.allclose(out["time_s"], (w - w0) / alpha, rtol=1e-10)
    assert np.all(out["load_torque_nm"] == 0.0)
    assert np.array_equal(out["crank_angle_deg"], np.arange(1.0, 721.0))


@pytest.mark.validation
def test_load_torque_is_k_omega_squared_and_tends_to_the_balance():
    """The exact solution for a constant torque from theta = 0: without the torque prediction, whose first
    predicted block (at 720 deg) applies the previous block's torques and its own (the one-block catch-up)."""
    d = Dyno(dataclasses.replace(DP, torque_prediction=False), 1200 * RPM, lever=0.6)
    k = d.load_coefficient(0.6)
    T = 1400.0
    out = run(d, T + 150.0, 150.0, 7200, K=60)
    u0 = (1200 * RPM) ** 2
    th = DTH * np.arange(1, 7201)
    u = T / k + (u0 - T / k) * np.exp(-2 * k * th / DP.inertia_kg_m2)   # exact solution in theta
    assert np.allclose(out["speed_rad_s"] ** 2, u, rtol=1e-12)
    # mean load torque over a degree lies between k w^2 at the degree's ends
    w = out["speed_rad_s"]
    w_prev = np.concatenate([[1200 * RPM], w[:-1]])
    lo, hi = np.minimum(k * w ** 2, k * w_prev ** 2), np.maximum(k * w ** 2, k * w_prev ** 2)
    assert np.all(out["load_torque_nm"] >= lo - 1e-9) and np.all(out["load_torque_nm"] <= hi + 1e-9)
    assert np.all(out["load_coefficient_nm_s2"] == k)


def test_brake_never_drives():
    d = Dyno(DP, 1500 * RPM, lever=1.0)
    out = run(d, 0.0, 0.0, 720)              # engine off: the brake only decelerates
    assert np.all(np.diff(out["speed_rad_s"]) < 0) and np.all(out["load_torque_nm"] > 0)
    d = Dyno(DP, 1500 * RPM, lever=0.0)
    out = run(d, 0.0, 0.0, 720)              # no water: no torque at all
    assert np.all(out["speed_rad_s"] == 1500 * RPM) and np.all(out["load_torque_nm"] == 0.0)


def test_speed_hold_mode():
    d = Dyno(DP, 1180 * RPM, lever=0.5)
    d.hold_speed(1180 * RPM)
    out = run(d, 3000.0, 100.0, 360)
    assert np.all(out["speed_rad_s"] == 1180 * RPM)
    assert np.allclose(out["time_s"], DTH * np.arange(1, 361) / (1180 * RPM), rtol=1e-12)
    assert np.allclose(out["load_torque_nm"], d.load_coefficient(0.5) * (1180 * RPM) ** 2, rtol=1e-14)
    d.hold_speed(None)
    out = run(d, 3000.0, 100.0, 10, start=360)
    assert out["speed_rad_s"][-1] > 1180 * RPM


@pytest.mark.parametrize("lever0, target", [(0.2, 0.8), (0.8, 0.2)], ids=["load", "unload"])
def test_lever_ramp_evaluated_at_each_degree_time(lever0, target):
    """With an instantaneous fill (no lag, no dead time) k_L follows the lever through the static map; a ramp
    down (unloading) is as linear in time as a ramp up."""
    d = Dyno(dataclasses.replace(DP, fill_time_constant_s=0.0, drain_time_constant_s=0.0, fill_dead_time_s=0.0),
             1180 * RPM, lever=lever0)
    d.hold_speed(1180 * RPM)
    d.set_lever_ramp(LeverRamp(start_time_s=0.01, duration_s=0.2, target=target))
    out = run(d, 0.0, 0.0, 3600, K=36)
    t_start = np.concatenate([[0.0], out["time_s"][:-1]])          # lever held over a degree from its start
    expect = lever0 + (target - lever0) * np.clip((t_start - 0.01) / 0.2, 0.0, 1.0)
    assert np.allclose(out["brake_lever"], expect, rtol=0, atol=1e-14)
    assert out["brake_lever"][0] == lever0 and out["brake_lever"][-1] == target
    # k over a degree is k(F) with F at the degree's start = the lever command of the degree before
    fill_start = np.concatenate([[lever0], expect[:-1]])
    assert np.allclose(out["load_coefficient_nm_s2"], np.interp(fill_start, DP.fill_points,
                                                                DP.load_coefficient_points_nm_s2), rtol=0, atol=1e-15)
    assert np.allclose(out["brake_fill"], expect, rtol=0, atol=1e-14)


def test_load_percent_conversion():
    d = Dyno(DP, 1250 * RPM)
    w = 1250 * RPM
    assert d.full_load_torque(w) == 1520.0
    assert d.load_coefficient_for_load(1.0, w) == pytest.approx(0.0887, abs=5e-5)   # MODEL.md 1
    for load, rpm in [(0.1, 1180.0), (0.75, 1180.0), (0.95, 1380.0), (1.0, 1000.0)]:
        kl = d.load_coefficient_for_load(load, rpm * RPM)
        assert d.load_fraction(kl, rpm * RPM) == pytest.approx(load, rel=1e-12)
        lever = d.lever_for_load(load, rpm * RPM)
        assert d.load_coefficient(lever) == pytest.approx(kl, rel=1e-12)
    assert d.full_load_torque(1500 * RPM) == pytest.approx(236e3 / (1500 * RPM), rel=1e-4)
    # the per-degree form (what the dyno node publishes) is the scalar one, sample by sample
    k, w = np.linspace(0.0, 0.12, 7), np.linspace(900.0, 1600.0, 7) * RPM
    assert d.load_pct(k, w).tolist() == [100.0 * d.load_fraction(a, b) for a, b in zip(k, w)]


def test_input_validation_names_the_field():
    d = Dyno(DP, 1200 * RPM)
    w = BlockWindow(0, 0, 2)
    with pytest.raises(ValueError, match="engine_torque_nm"):
        d.advance(w, np.array([1.0, np.nan]), np.zeros(2))
    with pytest.raises(ValueError, match="friction_torque_nm"):
        d.advance(w, np.zeros(2), np.array([-5.0, 0.0]))
    with pytest.raises(ValueError, match="engine_torque_nm"):
        d.advance(w, np.zeros(3), np.zeros(2))
    with pytest.raises(ValueError, match="brake_lever"):
        d.set_lever(-0.1)
    with pytest.raises(ValueError, match="brake_lever"):
        d.set_lever(float("nan"))
    with pytest.raises(ValueError, match="target"):
        LeverRamp(0.0, 0.2, 1.2)
    with pytest.raises(ValueError, match="duration_s"):
        LeverRamp(0.0, -0.2, 0.5)
    with pytest.raises(ValueError, match="load_fraction"):
        d.load_coefficient_for_load(-0.1, 100.0)
    with pytest.raises(ValueError, match="speed_rad_s"):
        Dyno(DP, 0.0)


def test_stall_is_reported():
    d = Dyno(DP, 50 * RPM, lever=1.0)
    with pytest.raises(StallError, match="stalled"):
        run(d, 0.0, 2000.0, 720)


def test_deterministic():
    outs = []
    for _ in range(2):
        d = Dyno(DP, 1180 * RPM, lever=0.3)
        d.set_lever_ramp(LeverRamp(0.0, 0.2, 0.7))
        rng = np.random.default_rng(3)
        s = [d.advance(BlockWindow(k, k * 8, 8), 1200 + 400 * rng.standard_normal(8), np.full(8, 180.0)).speed_rad_s
             for k in range(300)]
        outs.append(np.concatenate(s))
    assert np.array_equal(outs[0], outs[1])


def test_stall_names_the_degree_the_energy_balance_gives():
    """Net torque -1000 N m from 10 rad/s: J w^2 / 2 is used up after theta* = J w0^2 / (2 |T|) = 0.780 rad
    = 44.7 deg, so the 45th degree of the block (engine angle 100 + 45) is the one that stalls."""
    d = Dyno(DP, 10.0, lever=0.0)
    theta_star = DP.inertia_kg_m2 * 10.0 ** 2 / (2 * 1000.0) / DTH
    assert 44.0 < theta_star < 45.0
    with pytest.raises(StallError, match=r"at engine angle 145 deg \(speed [0-9.]+ rad/s, net torque -1000\.0 N m\)"):
        d.advance(BlockWindow(0, 100, 90), np.zeros(90), np.full(90, 1000.0))


def test_a_coasting_shaft_runs_down_to_any_positive_speed():
    """Net torque -1000 N m and no water: w^2 falls by 2 |T| dtheta / J per degree exactly, so from
    w0^2 = 0.25 + 45 * 2 |T| dtheta / J the shaft is at 0.5 rad/s after 45 degrees, still turning; the 46th
    degree would need more energy than is left and is the one that stalls."""
    drop = 2 * 1000.0 * DTH / DP.inertia_kg_m2
    d = Dyno(DP, math.sqrt(0.25 + 45 * drop), lever=0.0)
    o = d.advance(BlockWindow(0, 0, 45), np.zeros(45), np.full(45, 1000.0))
    assert np.allclose(o.speed_rad_s ** 2, 0.25 + drop * np.arange(44, -1, -1), rtol=0, atol=1e-11)
    assert d.speed == pytest.approx(0.5, rel=1e-10)
    with pytest.raises(StallError, match="at engine angle 46 deg"):
        d.advance(BlockWindow(1, 45, 1), np.zeros(1), np.full(1, 1000.0))


def test_lever_ramps_reach_both_ends_of_the_lever_range():
    """A ramp may end at a full (1) or an empty (0) brake: with an instantaneous fill the held shaft then
    absorbs the table's full-fill k_L w^2, and nothing once drained."""
    d = Dyno(dataclasses.replace(DP, fill_time_constant_s=0.0, drain_time_constant_s=0.0, fill_dead_time_s=0.0),
             1180 * RPM, lever=0.5)
    w = 1180 * RPM
    d.hold_speed(w)
    for i, (target, k_end) in enumerate(((1.0, DP.load_coefficient_points_nm_s2[-1]), (0.0, 0.0))):
        d.set_lever_ramp(LeverRamp(d.time, 0.05, target))
        o = d.advance(BlockWindow(i, 720 * i, 720), np.zeros(720), np.zeros(720))   # 0.1 s: past the ramp's end
        assert o.brake_lever[-1] == target and o.brake_fill[-1] == target
        assert o.load_torque_nm[-1] == pytest.approx(k_end * w * w, rel=1e-12, abs=0.0)


def test_lever_at_inside_a_ramp_and_the_initial_output():
    d = Dyno(DP, 1180 * RPM, lever=0.2)
    d.set_lever_ramp(LeverRamp(start_time_s=1.0, duration_s=0.5, target=0.8))
    assert d.lever_at(0.5) == 0.2 and d.lever_at(1.25) == pytest.approx(0.5, rel=1e-15) and d.lever_at(2.0) == 0.8
    d2 = Dyno(DP, 1180 * RPM, lever=0.3)
    d2.set_lever_ramp(LeverRamp(start_time_s=0.0, duration_s=0.2, target=0.7))
    d2.advance(BlockWindow(0, 0, 5), np.zeros(5), np.zeros(5))
    t = d2.time
    # a new ramp starts from the lever the running one has reached at its start time
    d2.set_lever_ramp(LeverRamp(start_time_s=t, duration_s=0.1, target=0.1))
    assert d2.lever_at(t) == pytest.approx(0.3 + 0.4 * t / 0.2, rel=1e-12)
    init = Dyno(DP, 1180 * RPM, lever=0.5).initial_output()
    assert init.crank_angle_deg.tolist() == [0.0] and init.time_s.tolist() == [0.0]
    assert init.brake_lever.tolist() == [0.5]


def test_torque_inputs_one_row_broadcast_and_wrong_shapes_named():
    a, b = Dyno(DP, 1180 * RPM, lever=0.3), Dyno(DP, 1180 * RPM, lever=0.3)
    oa = a.advance(BlockWindow(0, 0, 4), np.array([900.0]), np.array([100.0]))
    ob = b.advance(BlockWindow(0, 0, 4), np.full(4, 900.0), np.full(4, 100.0))
    assert np.array_equal(oa.speed_rad_s, ob.speed_rad_s) and oa.engine_torque_nm.shape == (4,)
    with pytest.raises(ValueError, match=r"engine_torque_nm has shape \(2,\), expected \(4,\)"):
        a.advance(BlockWindow(1, 4, 4), np.zeros(2), np.zeros(4))


def test_config_fill_points_must_run_from_0_to_1():
    from component_params import read_yaml_section

    from sim_core.config import ConfigError, from_dict
    for points in ([0.0, 0.25, 0.5, 0.75, 0.9], [0.1, 0.25, 0.5, 0.75, 1.0], [0.0, 0.5, 0.25, 0.75, 1.0]):
        data = dict(read_yaml_section("dyno"), fill_points=points)
        with pytest.raises(ConfigError, match="must rise strictly from 0 to 1"):
            from_dict(DynoParams, data, "dyno")


def _periodic_engine_torque(th):
    """A 720-deg periodic engine torque [N m] at engine angles th [deg]."""
    return 1500.0 + 800.0 * np.sin(3 * th * DTH) + 90.0 * np.cos(th * DTH)


def _fed_periodic(d, K: int, cycles: int):
    """Feed the dyno, held at 1200 rpm, a periodic engine (``_periodic_engine_torque``) and friction torque the
    way the plant does (window k gets the torques of block k-1); returns (applied engine, applied friction, fed
    engine, fed friction) per degree of the windows."""
    d.hold_speed(1200 * RPM)
    tf_of = lambda th: 150.0 + 20.0 * np.cos(6 * th * DTH)  # noqa: E731
    out, fed = [], []
    for k in range(cycles * 720 // K):
        th = np.arange((k - 1) * K, k * K, dtype=np.float64)   # the degrees of block k-1
        fed.append((_periodic_engine_torque(th), tf_of(th)))
        out.append(d.advance(BlockWindow(k, k * K, K), *fed[-1]))
    cat = lambda f: np.concatenate(f)  # noqa: E731
    return (cat([o.engine_torque_nm for o in out]), cat([o.friction_torque_nm for o in out]),
            cat([f[0] for f in fed]), cat([f[1] for f in fed]))


@pytest.mark.parametrize("K", [1, 10, MAX_PREDICTED_BLOCK_DEG])
def test_the_torque_prediction_applies_each_torque_at_its_own_degree_and_exactly_once(K):
    """With torque_prediction the shaft takes block k's torques predicted from one engine cycle earlier, plus the
    previous block's prediction error (sim_core.cycle_predictor): a periodic torque then acts at its own
    degrees from the second predicted block on, where without it every torque acts K degrees late. Every fed
    torque is applied once: the applied sum equals the fed sum plus what the last block took ahead."""
    d = Dyno(dataclasses.replace(DP, torque_prediction=True), 1200 * RPM, lever=0.3)
    te, tf, fed_te, fed_tf = _fed_periodic(d, K, 3)
    own = 720 + K                                  # the first block after the catch-up at 720 deg
    th = np.arange(own, te.shape[0], dtype=np.float64)
    want = _periodic_engine_torque(th)
    assert np.max(np.abs(te[own:] - want)) < 1e-9
    ahead = d.predictor.ahead
    assert abs(te.sum() - (fed_te.sum() + ahead[:, 0].sum())) < 1e-12 * abs(fed_te).sum()
    assert abs(tf.sum() - (fed_tf.sum() + ahead[:, 1].sum())) < 1e-12 * abs(fed_tf).sum()
    # without the prediction the same torques act K degrees late
    d0 = Dyno(dataclasses.replace(DP, torque_prediction=False), 1200 * RPM, lever=0.3)
    te0, _, fed_te0, _ = _fed_periodic(d0, K, 3)
    np.testing.assert_array_equal(te0, fed_te0)
    assert np.max(np.abs(te0[own:] - want)) > 1.0


def test_blocks_longer_than_the_predicted_limit_take_the_torques_one_block_late():
    """K = 60 > MAX_PREDICTED_BLOCK_DEG: with torque_prediction on, the shaft still applies each block's fed
    torques unpredicted (sim_core.cycle_predictor.predicted), as the air path does its flows."""
    d = Dyno(dataclasses.replace(DP, torque_prediction=True), 1200 * RPM, lever=0.3)
    te, tf, fed_te, fed_tf = _fed_periodic(d, 60, 3)
    np.testing.assert_array_equal(te, fed_te)
    np.testing.assert_array_equal(tf, fed_tf)
    assert d.predictor.ahead is None
