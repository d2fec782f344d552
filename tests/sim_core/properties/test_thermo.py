"""sim_core.properties.thermo against Cantera's gri30.yaml and against the fuel definitions."""
import math

import numpy as np
import pytest

cantera = pytest.importorskip("cantera")

from sim_core.properties import thermo
from sim_core.records import SPECIES

T_GRID = np.linspace(300.0, 3000.0, 28)


@pytest.fixture(scope="module")
def gas():
    return cantera.Solution("gri30.yaml")


def _cantera_species(gas, name, t):
    sp = gas.species(name).thermo
    mw = gas.molecular_weights[gas.species_index(name)] * 1e-3  # kg/mol
    # Cantera returns molar values per kmol
    return sp.cp(t) / 1e3 / mw, sp.h(t) / 1e3 / mw, sp.s(t) / 1e3 / mw


@pytest.mark.validation
def test_molar_masses_match_cantera(gas):
    for i, name in enumerate(SPECIES):
        assert thermo.MW_KG_PER_MOL[i] == pytest.approx(gas.molecular_weights[gas.species_index(name)] * 1e-3,
                                                        rel=1e-9)


@pytest.mark.validation
@pytest.mark.parametrize("i,name", list(enumerate(SPECIES)))
def test_species_cp_h_s_match_cantera(gas, i, name):
    for t in T_GRID:
        cp, h, s = _cantera_species(gas, name, t)
        assert thermo.species_cp(i, t) == pytest.approx(cp, rel=1e-3)
        # absolute enthalpy: compare relative to the sensible scale where h crosses zero (O2, N2)
        scale = max(abs(h), cp * t)
        assert abs(thermo.species_h(i, t) - h) < 1e-3 * scale
        assert thermo.species_s0(i, t) == pytest.approx(s, rel=1e-3)
        assert thermo.species_u(i, t) == pytest.approx(thermo.species_h(i, t) - thermo.R_SPECIES_J_PER_KG_K[i] * t, rel=1e-12,
                                                       abs=1e-6)


def test_array_helpers_agree_with_kernels():
    h = thermo.species_h_array(T_GRID)
    assert h.shape == (T_GRID.size, 4)
    assert h[5, 2] == thermo.species_h(2, T_GRID[5])


@pytest.mark.validation
@pytest.mark.parametrize("t,p", [(350.0, 1.5e5), (900.0, 60e5), (2200.0, 90e5)])
def test_mixture_properties_match_cantera(gas, t, p):
    y = np.array([0.12, 0.72, 0.10, 0.06])
    gas.TPY = t, p, {"O2": y[0], "N2": y[1], "CO2": y[2], "H2O": y[3]}
    assert thermo.mix_cp(t, y) == pytest.approx(gas.cp_mass, rel=1e-3)
    assert thermo.mix_cv(t, y) == pytest.approx(gas.cv_mass, rel=1e-3)
    assert abs(thermo.mix_h(t, y) - gas.enthalpy_mass) < 1e-3 * gas.cp_mass * t
    assert abs(thermo.mix_u(t, y) - gas.int_energy_mass) < 1e-3 * gas.cp_mass * t
    assert thermo.mix_s(t, p, y) == pytest.approx(gas.entropy_mass, rel=1e-3)
    assert thermo.mix_r(y) == pytest.approx(p / (gas.density * t), rel=1e-9)
    # extensive form: masses instead of fractions give totals (entropy included)
    m = 0.0031 * y
    assert thermo.mix_s(t, p, m) == pytest.approx(0.0031 * thermo.mix_s(t, p, y), rel=1e-12)
    assert thermo.mix_u(t, m) == pytest.approx(0.0031 * thermo.mix_u(t, y), rel=1e-12)


@pytest.mark.validation
def test_temperature_from_u_inverts_u():
    y = np.array([0.05, 0.73, 0.14, 0.08])
    for t in (250.0, 640.0, 999.9, 1000.1, 1800.0, 2900.0):
        u = thermo.mix_u(t, y)
        assert thermo.temperature_from_u(u, y, 1200.0) == pytest.approx(t, rel=1e-10)


@pytest.mark.validation
def test_fuel_stoichiometry_conserves_mass_and_elements():
    nu = thermo.FUEL_STOICH_KG_PER_KG
    assert nu.sum() == 1.0
    assert nu[0] < 0 and nu[1] == 0 and nu[2] > 0 and nu[3] > 0
    mol = nu / thermo.MW_KG_PER_MOL * thermo.MW_FUEL_KG_PER_MOL  # mol per mol fuel
    assert mol[0] == pytest.approx(-18.5) and mol[2] == pytest.approx(12.0) and mol[3] == pytest.approx(13.0)
    # oxygen atoms balance: 2*18.5 = 2*12 + 13
    assert -2 * mol[0] == pytest.approx(2 * mol[2] + mol[3])


@pytest.mark.validation
def test_fuel_enthalpy_gives_the_papers_lhv_with_cantera_products(gas):
    """Burning 1 kg of fuel at 298.15 K to CO2 + H2O(vapour), with the products' enthalpies taken from Cantera
    (not from thermo, which defines FUEL_H), releases the paper's LHV of 42 500 kJ/kg."""
    t = 298.15
    products = 0.0
    for i, name in enumerate(SPECIES):
        products += thermo.FUEL_STOICH_KG_PER_KG[i] * _cantera_species(gas, name, t)[1]
    assert thermo.FUEL_H_J_PER_KG - products == pytest.approx(42.5e6, rel=1e-4)
    # MODEL.md 2: h_f of liquid dodecane ~ -626.4 kJ/mol (what an LHV of 42 500 kJ/kg implies)
    assert thermo.FUEL_H_J_PER_KG * thermo.MW_FUEL_KG_PER_MOL / 1e3 == pytest.approx(-626.4, abs=1.5)
    # NIST: S(liquid n-dodecane, 298.15 K) = 490.66 J/(mol K), molar mass 170.34 g/mol
    assert thermo.FUEL_S_J_PER_KG_K == pytest.approx(490.66 / 0.17034, rel=1e-4)


def test_transport():
    assert thermo.viscosity(1000.0) == pytest.approx(3.3e-7 * 1000.0 ** 0.7)
    assert thermo.viscosity(300.0) == pytest.approx(1.8e-5, rel=0.1)  # air at 300 K: 1.85e-5 Pa s
    cp = 1100.0
    assert thermo.conductivity(800.0, cp) == pytest.approx(thermo.viscosity(800.0) * cp / 0.7)
    assert math.isfinite(thermo.conductivity(2500.0, 1400.0))
