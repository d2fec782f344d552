"""sim_core.cylinder.friction: the six Rezeka-Henein parts and the calibrated fmep at rated."""
import math

import numpy as np
import pytest

from sim_core.cylinder.cylinder import CylinderParams
from sim_core.cylinder.friction import friction_torque_parts
from sim_core.cylinder.geometry import piston_kinematics


@pytest.fixture(scope="module")
def params():
    return CylinderParams.load()


def test_parts_are_nonnegative_and_sum(params):
    fp = params.friction.as_array()
    g = params.geometry
    out = np.zeros(6)
    w = 1500 * math.pi / 30
    for phi in np.arange(0.0, 720.0, 7.0):
        _, ds, d2s = piston_kinematics(phi, g.crank_radius_m, g.conrod_to_crank_ratio)
        p = 80e5 if 170 < phi < 220 else 2e5
        f = (p - 1e5) * g.piston_area_m2 - 5.5 * w * w * d2s
        tot = friction_torque_parts(fp, phi, w, p, ds, f, 0.2, 0.0, out)
        assert np.all(out >= 0.0)
        assert tot == pytest.approx(out.sum())


def test_auxiliary_and_speed_laws(params):
    fr = params.friction
    fp = fr.as_array()
    out = np.zeros(6)
    w = 1200 * math.pi / 30
    friction_torque_parts(fp, 90.0, w, 1e5, 0.0, 0.0, 0.0, 0.0, out)
    n = 1200.0
    assert out[4] == pytest.approx(fr.aux_a0 + fr.aux_a1 * n + fr.aux_a2 * n * n)
    assert out[3] == pytest.approx(fr.c_valve * math.sqrt(fr.valve_ref_rpm / n))
    assert out[0] == 0.0 and out[2] == 0.0      # no piston motion -> no piston-group friction
    assert out[5] == pytest.approx(fr.c_bearing_petroff * w)


def test_piston_group_parts_in_closed_form(params):
    """The module docstring's forms at one state, by hand: 40 deg after firing TDC, 60 bar, 1500 rpm.
    Ring viscous c_rv sqrt(|U_p| (p_g + p_e)) |ds|, ring mixed c_rm (p_g + p_e)(1 - |sin a|) |ds|, skirt
    c_sk |U_p| |ds|, bearings c_pet w + c_load |F| (p_g gas pressure above the crankcase)."""
    fr = params.friction
    g = params.geometry
    out = np.zeros(6)
    w = 1500 * math.pi / 30
    phi = 220.0
    _, ds, _ = piston_kinematics(phi, g.crank_radius_m, g.conrod_to_crank_ratio)
    p, force = 60e5, 5.0e4
    friction_torque_parts(fr.as_array(), phi, w, p, ds, force, 0.4, 0.1, out)
    pg, pe, up = p - fr.crankcase_p_pa, fr.ring_elastic_pressure_pa, abs(w * ds)
    a = math.radians(phi - 180.0)
    assert out[0] == pytest.approx(fr.c_ring_viscous * math.sqrt(up * (pg + pe)) * abs(ds), rel=1e-12)
    assert out[1] == pytest.approx(fr.c_ring_mixed * (pg + pe) * (1 - abs(math.sin(a))) * abs(ds), rel=1e-12)
    assert out[2] == pytest.approx(fr.c_skirt * up * abs(ds), rel=1e-12)
    assert out[3] == pytest.approx(fr.c_valve * math.sqrt(fr.valve_ref_rpm / 1500.0)
                                   * (1 + fr.valve_lift_gain * 0.5), rel=1e-12)
    assert out[5] == pytest.approx(fr.c_bearing_petroff * w + fr.c_bearing_load * force, rel=1e-12)
    # below the crankcase pressure the gas does not load the rings: only the elastic pressure does
    friction_torque_parts(fr.as_array(), phi, w, 0.5e5, ds, force, 0.0, 0.0, out)
    assert out[1] == pytest.approx(fr.c_ring_mixed * pe * (1 - abs(math.sin(a))) * abs(ds), rel=1e-12)


@pytest.mark.calibration
def test_rated_fmep_and_split(params):
    """Full load, 1500 rpm: fmep 1.5-2.0 bar; accessories 20-30 %; piston group ~ valve train + bearings.

    Calibration: the friction constants (friction.c_ring_viscous, c_ring_mixed, c_skirt, c_valve, aux_a0-a2,
    c_bearing_petroff, c_bearing_load) were fitted to this fmep (~1.75 bar) and split (config/engine.yaml)."""
    from cylinder_standalone import run_fixed

    rec, cyl = run_fixed(params, n_cycles=3, speed_rpm=1500.0, intake=(1.7e5, 330.0, None),
                         exhaust=(1.6e5, 800.0, None), fuel_mass_kg=205e-6, start_deg=159.2, duration_deg=26.3,
                         mean_dp_pa=12.1e6, block_deg=720)
    sl = slice(1440, 2160)
    g = params.geometry
    fmep = rec.friction_torque_nm[sl].sum() * math.pi / 180 / g.swept_volume_m3 * 1e-5
    assert 1.5 <= fmep <= 2.0
    # split from the recorded pressure trace, part by part
    fp = params.friction.as_array()
    w = 1500 * math.pi / 30
    parts = np.zeros(6)
    acc = np.zeros(6)
    for phi, p in zip(rec.crank_angle_deg[sl], rec.main_p_pa[sl]):
        phim = phi - 0.5
        _, ds, d2s = piston_kinematics(phim, g.crank_radius_m, g.conrod_to_crank_ratio)
        f = (p - 1e5) * g.piston_area_m2 - params.settings.reciprocating_mass_kg * w * w * d2s
        friction_torque_parts(fp, phim, w, p, ds, f, 0.3, 0.3, parts)
        acc += parts
    share = acc / acc.sum()
    assert 0.20 <= share[4] <= 0.30
    piston = share[0] + share[1] + share[2]
    assert piston == pytest.approx(share[3] + share[5], rel=0.35)
