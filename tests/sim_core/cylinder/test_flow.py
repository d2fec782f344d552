"""sim_core.cylinder.flow: isentropic nozzle against hand-computed textbook values, choking, reverse flow."""
import math

import pytest

from sim_core.cylinder.flow import linear_conductance, nozzle_flux, nozzle_mass_flow, restriction_flow

R_AIR = 287.0


def test_choked_flux_textbook():
    # gamma = 1.4: Psi* = sqrt(1.4) (2/2.4)^3 = 0.68473 (critical pressure ratio 0.5283)
    assert nozzle_flux(0.3, 1.4) == pytest.approx(0.68473, rel=1e-4)
    assert nozzle_flux(0.5283, 1.4) == pytest.approx(0.68473, rel=1e-4)
    # below the critical ratio the flux is constant, down to discharge into vacuum (pr = 0)
    assert nozzle_flux(0.1, 1.4) == nozzle_flux(0.4, 1.4)
    assert nozzle_flux(0.0, 1.4) == nozzle_flux(0.4, 1.4)


def test_subsonic_flux_hand_value():
    # pr = 0.9, gamma 1.4: 0.9^(1/1.4) = 0.92750, 0.9^(0.4/1.4) = 0.97034,
    # sqrt(7 (1 - 0.97034)) = 0.45562 -> Psi = 0.42258
    assert nozzle_flux(0.9, 1.4) == pytest.approx(0.42258, rel=1e-4)
    assert nozzle_flux(1.0, 1.4) == 0.0


def test_choked_mass_flow_air_textbook_constant():
    # textbook (air): m* = 0.0404 A p0 / sqrt(T0) in SI units
    a, p0, t0 = 1e-4, 2e5, 300.0
    m = nozzle_mass_flow(a, p0, t0, R_AIR, 1.4, 1e5)
    assert m == pytest.approx(0.0404 * a * p0 / math.sqrt(t0), rel=2e-3)
    assert m == pytest.approx(0.04666, rel=1e-3)


def test_restriction_flow_sign_and_reverse_carries_upstream_state():
    a = 3e-5
    fwd = restriction_flow(a, 50e5, 1500.0, 290.0, 1.3, 45e5, 900.0, 288.0, 1.35, 0.01)
    rev = restriction_flow(a, 45e5, 900.0, 288.0, 1.35, 50e5, 1500.0, 290.0, 1.3, 0.01)
    assert fwd > 0.0 and rev == pytest.approx(-fwd, rel=1e-14)
    # forward flow depends on the upstream temperature only
    hot = restriction_flow(a, 50e5, 1500.0, 290.0, 1.3, 45e5, 400.0, 288.0, 1.35, 0.01)
    assert hot == pytest.approx(fwd, rel=1e-14)
    assert restriction_flow(a, 3e5, 500.0, 287.0, 1.4, 3e5, 400.0, 287.0, 1.4, 0.01) == 0.0
    assert restriction_flow(0.0, 5e5, 500.0, 287.0, 1.4, 1e5, 400.0, 287.0, 1.4, 0.01) == 0.0


def test_linear_region_is_continuous_and_monotone():
    a, pu, tu = 1e-4, 2e5, 400.0
    eps = 0.01
    at_edge = restriction_flow(a, pu, tu, R_AIR, 1.4, pu * (1 - eps), tu, R_AIR, 1.4, eps)
    iso = nozzle_mass_flow(a, pu, tu, R_AIR, 1.4, pu * (1 - eps))
    assert at_edge == pytest.approx(iso, rel=1e-9)
    half = restriction_flow(a, pu, tu, R_AIR, 1.4, pu * (1 - eps / 2), tu, R_AIR, 1.4, eps)
    assert half == pytest.approx(iso / 2, rel=1e-9)
    last = 0.0
    for pr in (0.999, 0.995, 0.99, 0.95, 0.8, 0.6, 0.5, 0.3):
        m = restriction_flow(a, pu, tu, R_AIR, 1.4, pu * pr, tu, R_AIR, 1.4, eps)
        assert m >= last
        last = m
    assert linear_conductance(a, pu, tu, R_AIR, 1.4, eps) == pytest.approx(iso / (eps * pu))


def test_config_bounds_of_the_throat_section():
    """config/engine.yaml's throat section loads, and the bounds are those documented in the dataclass:
    0 < C_D <= 1, 0 <= exchange_per_deg <= 0.2; a value outside is refused naming the field."""
    from component_params import read_yaml_section

    from sim_core.config import ConfigError, from_dict
    from sim_core.cylinder.flow import ThroatParams
    base = read_yaml_section("throat")
    assert from_dict(ThroatParams, base, "throat").exchange_per_deg == 0.03
    edge = from_dict(ThroatParams, dict(base, discharge_coefficient=1.0, exchange_per_deg=0.2), "throat")
    assert (edge.discharge_coefficient, edge.exchange_per_deg) == (1.0, 0.2)
    for key, value in (("discharge_coefficient", 0.0), ("discharge_coefficient", 1.01),
                       ("exchange_per_deg", -0.01), ("exchange_per_deg", 0.21)):
        with pytest.raises(ConfigError, match=rf"throat\.{key} = {value!r}"):
            from_dict(ThroatParams, dict(base, **{key: value}), "throat")
