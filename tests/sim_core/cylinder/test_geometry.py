"""sim_core.cylinder.geometry: slider-crank volumes, derived Table 1 values, valve lift and areas."""
import math

import pytest

from sim_core.config import ConfigError, from_dict
from sim_core.cylinder.geometry import (
    EngineGeometry,
    load_geometry,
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


def test_valve_lift_curve(g):
    lmax = 0.013
    assert valve_lift(g.ivo_deg, g.ivo_deg, g.ivc_deg, lmax) == 0.0
    dur = (g.ivc_deg - g.ivo_deg) % 720
    assert dur == pytest.approx(291.0)
    mid = (g.ivo_deg + dur / 2) % 720
    assert valve_lift(mid, g.ivo_deg, g.ivc_deg, lmax) == pytest.approx(lmax)
    assert valve_lift(100.0, g.ivo_deg, g.ivc_deg, lmax) == 0.0          # compression: closed
    assert valve_lift(200.0, g.evo_deg, g.evc_deg, 0.0125) == 0.0        # expansion: exhaust closed
    assert valve_lift(400.0, g.evo_deg, g.evc_deg, 0.0125) > 0.0
    # quarter of the open period: (1 - cos(pi/2))/2 = 1/2
    q = (g.ivo_deg + dur / 4) % 720
    assert valve_lift(q, g.ivo_deg, g.ivc_deg, lmax) == pytest.approx(0.5 * lmax)


def test_valve_effective_area():
    d = 0.05
    assert valve_effective_area(0.0, d, 1, 0.7, 0.5, 0.25) == 0.0
    full = valve_effective_area(0.013, d, 1, 0.7, 0.5, 0.25)
    assert full == pytest.approx(0.5 * math.pi * d * 0.013)
    small = valve_effective_area(0.001, d, 2, 0.7, 0.5, 0.25)
    cd = 0.7 + (0.5 - 0.7) * (0.001 / d) / 0.25
    assert small == pytest.approx(2 * cd * math.pi * d * 0.001)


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
