"""sim_core.cylinder.combustion: Whitehouse-Way integrators, Hiroyasu SMD, and a constant-volume adiabatic burn."""
import math

import numpy as np
import pytest

from sim_core.cylinder.combustion import hiroyasu_smd_um, k1_scale, prepare_step, react_step, reaction_rate_constant
from sim_core.properties import thermo


@pytest.mark.validation
def test_hiroyasu_hand_value():
    # 25.1 * 10^-0.135 * 20^0.12 * 200^0.131 = 25.1 * 0.73282 * 1.43260 * 2.00187 = 52.75 um
    assert hiroyasu_smd_um(10.0, 20.0, 200.0) == pytest.approx(52.75, rel=1e-4)
    assert hiroyasu_smd_um(20.0, 20.0, 200.0) < hiroyasu_smd_um(10.0, 20.0, 200.0)   # finer at higher dp
    assert k1_scale(40.0, 40.0) == 1.0
    assert k1_scale(20.0, 40.0) == pytest.approx(4.0)


def _integrate_prep(mu, mi, po2, k1, x, m, h, n=200000):
    dt = h / n
    for _ in range(n):
        mu -= dt * k1 * mi ** (1 - x) * max(mu, 0.0) ** x * po2 ** m
    return max(mu, 0.0)


@pytest.mark.validation
@pytest.mark.parametrize("x", [0.3, 0.5, 0.7])
def test_prepare_step_is_the_exact_solution(x):
    mu, mi, po2, k1, m, h = 1e-4, 1.5e-4, 12.0, 0.05, 0.4, 2.0
    got = prepare_step(mu, mi, po2, k1, x, m, h)
    assert got == pytest.approx(mu - _integrate_prep(mu, mi, po2, k1, x, m, h), rel=1e-4)


def test_prepare_step_never_exceeds_the_pool():
    assert prepare_step(1e-5, 1e-4, 20.0, 10.0, 0.5, 0.4, 5.0) == 1e-5
    assert prepare_step(1e-5, 1e-4, 0.0, 10.0, 0.5, 0.4, 5.0) == 0.0   # no oxygen, no preparation


def test_react_step_exact_and_bounded():
    k = reaction_rate_constant(15.0, 1500.0, 1200.0, 2e7, 8000.0)
    assert k == pytest.approx(2e7 * 15.0 / (1500.0 * math.sqrt(1200.0)) * math.exp(-8000.0 / 1200.0))
    assert react_step(1e-5, k, 1.0) == pytest.approx(1e-5 * (1 - math.exp(-k)))
    assert react_step(1e-5, 1e6, 1.0) == pytest.approx(1e-5)
    assert reaction_rate_constant(0.0, 1500.0, 1200.0, 2e7, 8000.0) == 0.0


@pytest.mark.validation
def test_constant_volume_adiabatic_burn_energy_balance():
    """Burn dodecane in air at constant volume with no heat loss: U_after = U_before + h_f m_f.

    The final temperature from thermo must equal the one found independently with Cantera's (frozen,
    no-dissociation) product mixture and the same fuel enthalpy; and the temperature rise must agree with
    the classic estimate LHV m_f / (m cv_mean), LHV the paper's and cv_mean Cantera's (band below)."""
    cantera = pytest.importorskip("cantera")
    t0 = 850.0
    m_air = np.array([0.233, 0.767, 0.0, 0.0]) * 1.0e-3      # kg
    m_fuel = 0.03e-3                                          # lean, phi ~ 0.45
    u0 = thermo.mix_u(t0, m_air)
    m1 = m_air + thermo.FUEL_STOICH_KG_PER_KG * m_fuel
    assert m1.sum() == pytest.approx(m_air.sum() + m_fuel, rel=1e-15)
    u1 = u0 + thermo.FUEL_H_J_PER_KG * m_fuel
    t1 = thermo.temperature_from_u(u1 / m1.sum(), m1 / m1.sum(), 1500.0)
    # independent: Cantera frozen products at constant (u, v)
    gas = cantera.Solution("gri30.yaml")
    y = {s: m1[i] / m1.sum() for i, s in enumerate(("O2", "N2", "CO2", "H2O"))}
    gas.TPY = 1000.0, 1e6, y
    gas.UV = u1 / m1.sum(), gas.v
    assert gas.T == pytest.approx(t1, rel=2e-3)
    # the classic estimate: the paper's LHV (42 500 kJ/kg, not thermo's constants) over the products' mean cv
    # between t0 and t1 from Cantera. The heat of reaction falls with temperature (the products' heat capacity
    # exceeds the reactants'), so at 850 K the rise is 2.7 % below the estimate; a band of 0-4 % below.
    gas.TPY = t0, 1e6, y
    u_t0 = gas.int_energy_mass
    gas.TPY = t1, 1e6, y
    cv_mean = (gas.int_energy_mass - u_t0) / (t1 - t0)
    estimate = 42.5e6 * m_fuel / (m1.sum() * cv_mean)
    assert 0.0 < 1.0 - (t1 - t0) / estimate < 0.04
    assert 1500.0 < t1 < 2300.0
