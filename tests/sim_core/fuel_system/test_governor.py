import math

import numpy as np
import pytest
from component_params import section
from scipy.optimize import brentq

from sim_core.fuel_system.governor import Governor, GovernorParams

GP = section("governor", GovernorParams)
RPM = math.pi / 30.0


def steady_rack(gov, speed, n_deg=6000):
    """Rack after integrating Eq. 6 at constant speed from rest at the no-load rack."""
    gov.set_state(GP.no_load_rack_mm, 0.0)
    z, _ = gov.integrate(np.full(n_deg, speed))
    return z[-1], z


def test_lever_for_equilibrium_is_an_equilibrium():
    gov = Governor(GP)
    for rack, rpm in [(5.0, 1180.0), (9.0, 1250.0), (11.0, 1500.0), (3.0, 1400.0)]:
        w = rpm * RPM
        gov.set_lever(gov.lever_for_equilibrium(rack, w))
        gov.set_state(rack, 0.0)
        z, v = gov.integrate(np.full(720, w))
        assert np.max(np.abs(z - rack)) < 1e-9 and np.max(np.abs(v)) < 1e-7


def test_lever_for_unreachable_point_raises():
    with pytest.raises(ValueError, match="lever"):
        Governor(GP).lever_for_equilibrium(11.0, 2500 * RPM)


@pytest.mark.calibration
@pytest.mark.parametrize("rated_rpm", [1000.0, 1250.0, 1500.0])
def test_droop_6_to_10_percent_from_the_ode(rated_rpm):
    """Set the lever so the rack just reaches the full-load stop at rated_rpm; find by simulation the speed
    at which the steady rack is the no-load rack; droop = that speed / rated - 1.

    Calibration: governor.c3_mm_s2_per_rad2 and c4_per_rad2 were solved for 8 % droop at 1500 rpm."""
    gov = Governor(GP)
    w_fl = rated_rpm * RPM
    gov.set_lever(gov.lever_for_equilibrium(GP.full_load_stop_mm, w_fl))
    z_fl, _ = steady_rack(gov, w_fl)
    assert z_fl == pytest.approx(GP.full_load_stop_mm, abs=1e-6)
    w_nl = brentq(lambda w: steady_rack(gov, w)[0] - GP.no_load_rack_mm, w_fl, 1.5 * w_fl, xtol=1e-9)
    droop = w_nl / w_fl - 1.0
    assert 0.06 <= droop <= 0.10
    assert droop == pytest.approx(gov.droop(), rel=1e-5)


@pytest.mark.calibration
@pytest.mark.parametrize("rpm", [1000.0, 1180.0, 1500.0])
def test_well_damped_and_settles_in_a_few_cycles(rpm):
    """Calibration: governor.c1_per_s (damping ratio 0.70 at 1500 rpm) and c2/c4 (natural frequency) were set
    for this settling (config/engine.yaml)."""
    gov = Governor(GP)
    w = rpm * RPM
    gov.set_lever(gov.lever_for_equilibrium(8.0, w))
    gov.set_state(4.0, 0.0)                      # 4 mm step below the equilibrium
    n = 3 * 720                                  # three engine cycles
    z, _ = gov.integrate(np.full(n, w))
    overshoot = (z.max() - 8.0) / 4.0
    assert overshoot < 0.05                      # damping ratio >= ~0.7
    assert abs(z[-1] - 8.0) < 0.02 * 4.0         # settled within 2 % in 3 cycles
    wn, zeta = gov.natural_frequency(w)
    assert 0.6 <= zeta <= 1.2


def test_clamped_at_the_stops():
    gov = Governor(GP, lever=1.0)
    gov.set_state(10.0, 0.0)
    z, v = gov.integrate(np.full(2000, 900 * RPM))
    assert z.max() == GP.full_load_stop_mm and v[-1] == 0.0
    gov.set_lever(0.0)
    z, v = gov.integrate(np.full(4000, 1700 * RPM))
    assert z.min() == GP.idle_stop_mm and z[-1] == GP.idle_stop_mm


def test_rack_falls_with_speed_at_fixed_lever():
    gov = Governor(GP, lever=0.6)
    racks = [gov.equilibrium_rack(r * RPM) for r in (1000, 1100, 1200, 1300)]
    assert all(a > b for a, b in zip(racks, racks[1:]))


def test_bad_inputs_named():
    gov = Governor(GP)
    with pytest.raises(ValueError, match="speed lever"):
        gov.set_lever(1.5)
    with pytest.raises(ValueError, match="rack_mm"):
        gov.set_state(float("nan"))
    with pytest.raises(ValueError, match="rack_mm"):
        gov.set_state(GP.full_load_stop_mm + 1.0)
    with pytest.raises(ValueError, match="speed_rad_s"):
        gov.integrate(np.array([100.0, -1.0]))


def test_equilibrium_rack_is_where_the_ode_settles():
    """Eq. 6 integrated at constant speed settles on equilibrium_rack (unclamped, inside the stops), which is
    z_eq = -(c3 w^2 + c5) / (c2 + c4 w^2) in closed form."""
    for rack, rpm in ((6.0, 1180.0), (10.0, 1400.0)):
        w = rpm * RPM
        lever = Governor(GP).lever_for_equilibrium(rack, w)
        gov = Governor(GP, lever=lever)
        z_eq = gov.equilibrium_rack(w)
        c5 = GP.c5_min_mm_s2 + lever * (GP.c5_max_mm_s2 - GP.c5_min_mm_s2)
        closed = -(GP.c3_mm_s2_per_rad2 * w * w + c5) / (GP.c2_per_s2 + GP.c4_per_rad2 * w * w)
        assert z_eq == pytest.approx(closed, rel=1e-12)
        assert z_eq == pytest.approx(rack, rel=1e-9)
        gov.set_state(GP.no_load_rack_mm, 0.0)
        z, _ = gov.integrate(np.full(20000, w))
        assert z[-1] == pytest.approx(z_eq, abs=1e-6)


def test_bad_speed_and_unreachable_point_are_named():
    gov = Governor(GP)
    with pytest.raises(ValueError, match=r"speed_rad_s = -5\.0: must be finite"):
        gov.integrate(np.array([150.0, -5.0, 150.0]))
    with pytest.raises(ValueError, match=r"speed_rad_s = nan: must be finite"):
        gov.integrate(np.array([150.0, np.nan]))
    with pytest.raises(ValueError, match=r"at 2500\.0 rpm"):
        gov.lever_for_equilibrium(11.0, 2500 * RPM)


def test_config_refuses_a_lever_range_upside_down():
    from component_params import read_yaml_section

    from sim_core.config import ConfigError, from_dict
    data = dict(read_yaml_section("governor"), c5_min_mm_s2=65000.0, c5_max_mm_s2=10000.0)
    with pytest.raises(ConfigError, match="c5_max_mm_s2 = 10000.0: must be > c5_min_mm_s2"):
        from_dict(GovernorParams, data, "governor")


def test_config_refuses_a_no_load_rack_outside_the_stops():
    """The no-load rack (droop's end point) must lie strictly between the idle and the full-load stop."""
    from component_params import read_yaml_section

    from sim_core.config import ConfigError, from_dict
    base = read_yaml_section("governor")
    for bad in (base["idle_stop_mm"] - 0.5, base["idle_stop_mm"], base["full_load_stop_mm"] + 0.5):
        with pytest.raises(ConfigError, match="need idle_stop_mm < no_load_rack_mm < full_load_stop_mm"):
            from_dict(GovernorParams, dict(base, no_load_rack_mm=bad), "governor")
    # any no-load rack above an idle stop at 0 is a valid set-up, however small
    assert from_dict(GovernorParams, dict(base, idle_stop_mm=0.0, no_load_rack_mm=0.5), "governor").no_load_rack_mm == 0.5


def test_equilibrium_speed_ends_at_the_zero_speed_rack():
    """Eq. 6's steady state w^2 = -(c2 z + c5) / (c3 + c4 z) is positive only below z0 = -c5 / c2, the rack the
    spring and preload alone hold at rest: just below z0 the governor holds the rack at a low speed (and
    equilibrium_rack of that speed gives it back), at and above z0 no speed does, and the error names the rack
    and the lever asked about."""
    gov = Governor(GP, lever=0.5)
    z0 = -GP.c5_min_mm_s2 / GP.c2_per_s2                      # lever 0
    for z in (0.99 * z0, 0.9999 * z0):                       # the steady speed falls continuously to 0 at z0
        w = gov.equilibrium_speed(z, lever=0.0)
        closed = -(GP.c2_per_s2 * z + GP.c5_min_mm_s2) / (GP.c3_mm_s2_per_rad2 + GP.c4_per_rad2 * z)
        assert w == pytest.approx(math.sqrt(closed), rel=1e-12) and 0.0 < w < 100 * RPM
        assert gov.equilibrium_rack(w, lever=0.0) == pytest.approx(z, rel=1e-9)
    assert w < 1.0                                            # 0.45 rad/s a ten-thousandth below z0
    for z in (z0, 1.01 * z0):
        with pytest.raises(ValueError, match=rf"no positive speed holds rack {z} mm at lever 0\.0$"):
            gov.equilibrium_speed(z, lever=0.0)
