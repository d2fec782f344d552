"""sim_core.cylinder.geometry: slider-crank volumes, derived Table 1 values, valve lift and areas."""
import math

import numpy as np
import pytest

from sim_core.config import ConfigError, from_dict
from sim_core.cylinder.geometry import (
    EngineGeometry,
    cam_vector,
    load_geometry,
    polydyne_coefficients,
    piston_kinematics,
    valve_effective_area,
    valve_lift,
)


@pytest.fixture(scope="module")
def g():
    return load_geometry()


@pytest.mark.validation
def test_table1_derived_values(g):
    assert g.swept_volume_m3 == pytest.approx(math.pi / 4 * 0.14 ** 2 * 0.18, rel=1e-12)
    assert g.swept_volume_m3 == pytest.approx(2.7709e-3, rel=1e-4)
    assert g.clearance_volume_m3 == pytest.approx(165.9e-6, rel=1e-3)
    assert g.prechamber_volume_m3 == pytest.approx(43.332e-6, rel=1e-4)
    assert g.prechamber_volume_m3 == pytest.approx(g.swept_volume_m3 / 64, rel=2e-3)
    assert g.main_clearance_volume_m3 == pytest.approx(122.6e-6, rel=1e-3)
    assert g.throat_area_m2 == pytest.approx(2 * math.pi / 4 * 0.005 ** 2)


@pytest.mark.validation
def test_volume_at_tdc_and_bdc_gives_compression_ratio(g):
    v_tdc = g.main_volume(180.0) + g.prechamber_volume_m3
    v_bdc = g.main_volume(0.0) + g.prechamber_volume_m3
    assert v_tdc == pytest.approx(g.clearance_volume_m3, rel=1e-12)
    assert v_bdc == pytest.approx(g.clearance_volume_m3 + g.swept_volume_m3, rel=1e-12)
    assert v_bdc / v_tdc == pytest.approx(17.7, rel=1e-12)
    assert g.main_volume(540.0) == pytest.approx(g.main_volume(180.0), rel=1e-12)
    assert g.main_volume(360.0) == pytest.approx(g.main_volume(0.0), rel=1e-12)


def test_derivatives_match_finite_differences(g):
    r, lam = g.crank_radius_m, g.conrod_to_crank_ratio
    h = 1e-4  # deg
    for phi in (10.0, 95.0, 179.0, 230.0, 400.0, 611.0):
        s, ds, d2s = piston_kinematics(phi, r, lam)
        sp, dsp, _ = piston_kinematics(phi + h, r, lam)
        sm, dsm, _ = piston_kinematics(phi - h, r, lam)
        hr = h * math.pi / 180
        assert ds == pytest.approx((sp - sm) / (2 * hr), rel=1e-6, abs=1e-9)
        assert d2s == pytest.approx((dsp - dsm) / (2 * hr), rel=1e-5, abs=1e-8)
        assert g.main_volume_derivative(phi) == pytest.approx(g.piston_area_m2 * ds)
    # textbook limits: at TDC the acceleration is r(1 + 1/lambda), speed r omega f with f = sin(a)(...)
    _, _, d2s_tdc = piston_kinematics(180.0, r, lam)
    assert d2s_tdc == pytest.approx(r * (1 + 1 / lam), rel=1e-12)
    assert g.piston_speed(270.0, 100.0) == pytest.approx(100.0 * r, rel=1e-12)  # 90 deg aTDC: U = r omega
    assert g.mean_piston_speed(1500 * math.pi / 30) == pytest.approx(2 * 0.18 * 1500 / 60)


def test_liner_height(g):
    x_bdc = g.liner_height(0.0)
    x_tdc = g.liner_height(180.0)
    assert x_bdc - x_tdc == pytest.approx(g.stroke_m, rel=1e-12)
    assert x_tdc == pytest.approx(g.main_clearance_volume_m3 / g.piston_area_m2)


@pytest.fixture(scope="module")
def valves():
    from sim_core.config import CONFIG_DIR, read_yaml
    from sim_core.cylinder.geometry import ValveParams

    return from_dict(ValveParams, read_yaml(CONFIG_DIR / "engine.yaml")["valves"], "valves")


def _lift_curve(g, valves, lmax):
    """Lift of the configured cam over the intake period extended by the ramps, 0.01 deg resolution."""
    cam = cam_vector(valves)
    dur = (g.ivc_deg - g.ivo_deg) % 720
    n = int(100 * (dur + 2 * valves.ramp_deg + 2)) + 1
    x = np.linspace(-valves.ramp_deg - 1.0, dur + valves.ramp_deg + 1.0, n)
    lift = np.array([valve_lift((g.ivo_deg + xi) % 720, g.ivo_deg, g.ivc_deg, lmax, cam) for xi in x])
    return x, lift, dur


def test_polydyne_coefficients_close_the_flank():
    """g(w) = 1 + c2 w^2 + cp w^p + cq w^(p+4) + cr w^(p+8): g and its first three derivatives vanish at
    w = 1; p = 10 gives the classical 2-10-14-18 polydyne (-1.640625, 1.96875, -1.875, 0.546875)."""
    assert polydyne_coefficients(10) == pytest.approx((-1.640625, 1.96875, -1.875, 0.546875), rel=1e-12)
    for p in (10, 24, 40):
        c = np.array(polydyne_coefficients(p))
        pw = np.array([2.0, p, p + 4.0, p + 8.0])
        assert 1.0 + c.sum() == pytest.approx(0.0, abs=1e-12)
        assert (c * pw).sum() == pytest.approx(0.0, abs=1e-9)
        assert (c * pw * (pw - 1)).sum() == pytest.approx(0.0, abs=1e-7)
        assert (c * pw * (pw - 1) * (pw - 2)).sum() == pytest.approx(0.0, abs=1e-5)


def test_cam_lift_properties(g, valves):
    """Configured cam: closed outside the period and its ramps, symmetric, maximum lift at mid-period,
    monotonic flanks, lash ramps of the configured height at the Table 1 timing angles, continuous lift,
    bounded flank velocity, a gentle flank start, and fuller than a half-cosine of the same duration."""
    lmax = valves.intake_max_lift_m
    x, lift, dur = _lift_curve(g, valves, lmax)
    assert dur == pytest.approx(291.0)
    assert lift.min() == 0.0 and lift.max() == pytest.approx(lmax, rel=1e-9)
    assert lift[x < -valves.ramp_deg].max() == 0.0 and lift[x > dur + valves.ramp_deg].max() == 0.0
    assert np.allclose(lift, lift[::-1], atol=1e-9 * lmax)                      # symmetric
    assert x[np.argmax(lift)] == pytest.approx(dur / 2, abs=0.01)
    rising = lift[(x >= -valves.ramp_deg) & (x <= dur / 2)]
    assert np.all(np.diff(rising) >= -1e-15)                                    # monotonic opening
    cam = cam_vector(valves)
    at_open = valve_lift(g.ivo_deg, g.ivo_deg, g.ivc_deg, lmax, cam)
    assert at_open == pytest.approx(valves.ramp_height_fraction * lmax, rel=1e-9)
    v = np.diff(lift) / np.diff(x)                                              # m/deg
    assert np.abs(np.diff(lift)).max() < 0.002 * lmax                           # continuous at 0.01 deg
    ramp_v = valves.ramp_height_fraction * lmax / valves.ramp_deg
    flank = (x[1:] > 1.0) & (x[1:] < dur - 1.0)
    assert np.abs(v[flank]).max() < 0.05 * lmax                                 # < 5 % of L_max per deg
    near_open = (x[1:] > 0.0) & (x[1:] < 0.5)
    assert np.abs(v[near_open]).max() < 2.0 * ramp_v + 1e-12                    # the flank starts gently
    assert np.trapezoid(lift, x) > 1.2 * 0.5 * lmax * dur                       # fuller than a half-cosine


def test_valve_closed_outside_its_period(g, valves):
    cam = cam_vector(valves)
    assert valve_lift(100.0, g.ivo_deg, g.ivc_deg, 0.013, cam) == 0.0          # compression: closed
    assert valve_lift(200.0, g.evo_deg, g.evc_deg, 0.0125, cam) == 0.0         # expansion: exhaust closed
    assert valve_lift(400.0, g.evo_deg, g.evc_deg, 0.0125, cam) > 0.0


def test_valve_effective_area():
    d = 0.05
    ld = np.array([0.0, 0.1, 0.25, 0.0, 0.0, 0.0, 0.0, 0.0])
    cd = np.array([0.7, 0.6, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0])
    assert valve_effective_area(0.0, d, 1, ld, cd, 3) == 0.0
    full = valve_effective_area(0.013, d, 1, ld, cd, 3)                         # L/D 0.26: beyond the table
    assert full == pytest.approx(0.5 * math.pi * d * 0.013)
    small = valve_effective_area(0.001, d, 2, ld, cd, 3)                        # L/D 0.02
    assert small == pytest.approx(2 * (0.7 - 0.1 * 0.02 / 0.1) * math.pi * d * 0.001)
    mid = valve_effective_area(0.0075, d, 1, ld, cd, 3)                         # L/D 0.15
    assert mid == pytest.approx((0.6 - 0.1 * 0.05 / 0.15) * math.pi * d * 0.0075)


def test_cd_table_validation():
    from sim_core.cylinder.geometry import ValveParams

    base = dict(intake_diameter_m=0.05, intake_max_lift_m=0.013, exhaust_diameter_m=0.045,
                exhaust_max_lift_m=0.0125)
    v = from_dict(ValveParams, base, "valves")
    assert v.cd_table("intake") == ([0.0, 0.25], [0.7, 0.5])                    # linear fallback
    with pytest.raises(ConfigError, match="valves.exhaust_cd_points"):
        from_dict(ValveParams, {**base, "exhaust_cd_ld_points": [0.0, 0.1], "exhaust_cd_points": [0.7]}, "valves")
    with pytest.raises(ConfigError, match="valves.intake_cd_ld_points"):
        from_dict(ValveParams, {**base, "intake_cd_ld_points": [0.1, 0.05], "intake_cd_points": [0.7, 0.6]},
                  "valves")


def test_validation_rejects_bad_geometry():
    base = dict(bore_m=0.14, stroke_m=0.18, compression_ratio=17.7, conrod_to_crank_ratio=3.7,
                prechamber_diameter_m=0.043578, throat_hole_diameter_m=0.005, throat_hole_count=2,
                n_cylinders=6, firing_order=[1, 5, 3, 6, 2, 4])
    from_dict(EngineGeometry, base, "engine")
    with pytest.raises(ConfigError, match="engine.bore_m"):
        from_dict(EngineGeometry, {**base, "bore_m": -0.1}, "engine")
    with pytest.raises(ConfigError, match="prechamber"):
        from_dict(EngineGeometry, {**base, "prechamber_diameter_m": 0.08}, "engine")
    with pytest.raises(ConfigError, match="firing_order"):
        from_dict(EngineGeometry, {**base, "firing_order": [1, 2, 3, 4, 5, 5]}, "engine")
