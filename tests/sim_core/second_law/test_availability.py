"""Second-law analysis (sim_core.second_law.availability) on closed problems with known answers.

Synthetic CylinderOutput records are built from states that satisfy the first law (with sim_core.properties.thermo);
expected values come from closed-form results or from Cantera (an independent property implementation),
never from the code under test.  Cantera's gri30 NASA-7 entropies are referenced to 1 atm where
sim_core.properties.thermo takes them at 1 bar; the helpers below evaluate Cantera at p * 1.01325 so both describe
the same gas (availabilities A and B do not depend on that choice, S_gen does slightly).
"""
from __future__ import annotations

import importlib.util
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from sim_core.properties import thermo
from sim_core.records import CylinderOutput
from sim_core.second_law.availability import (
    AvailabilityAnalyser,
    DeadState,
    analyse_run,
    concat_records,
    cycle_summary,
    engine_mean,
    fuel_chemical_availability,
    validate_summary,
)
from sim_core.second_law.terms import (
    FUEL_G_J_PER_KG,
    chamber_availability,
    cylinder_terms,
    dead_chemical_potentials,
    flow_availability,
    stream_dead_gibbs,
)

DEAD = DeadState()
T0, P0 = DEAD.t0_k, DEAD.p0_pa
A_FCH = fuel_chemical_availability()
NU = thermo.FUEL_STOICH_KG_PER_KG
AIR = np.array([0.2314, 0.7686, 0.0, 0.0])
V_PRE = 43.332e-6

cantera = pytest.importorskip("cantera")
_CT_P_FACTOR = 101325.0 / thermo.P_REF_PA


@pytest.fixture(scope="module")
def gas():
    return cantera.Solution("gri30.yaml")


# ------------------------------------------------------------------------------------------ helpers
def _ct_set(gas, t, p, m):
    gas.TPY = t, p * _CT_P_FACTOR, {"O2": m[0], "N2": m[1], "CO2": m[2], "H2O": m[3]}
    return float(np.sum(m))


def ct_availability(gas, t, v, m):
    """A = U + p0 V - T0 S - G(T0, p0) of a gas state from Cantera (independent of sim_core)."""
    mt = float(np.sum(m))
    p = mt * thermo.mix_r(np.asarray(m) / mt) * t / v
    _ct_set(gas, t, p, m)
    u, s = gas.int_energy_mass * mt, gas.entropy_mass * mt
    _ct_set(gas, T0, P0, m)
    return u + P0 * v - T0 * s - gas.gibbs_mass * mt


def ct_entropy(gas, t, p, m):
    mt = _ct_set(gas, t, p, m)
    return gas.entropy_mass * mt


def ct_dead_gibbs(gas, m):
    mt = _ct_set(gas, T0, P0, m)
    return gas.gibbs_mass * mt


def pressure(t, v, m):
    return thermo.mix_r(np.ascontiguousarray(m)) * t / v


def record(n: int, phi0: float = 0.0, cylinder: int = 1, cycle0: int = 0) -> CylinderOutput:
    """Zero record with n samples at phi0+1 .. phi0+n (mod 720) and a cycle index counting passes through 0."""
    rec = CylinderOutput.zeros(n, cylinder=cylinder)
    phi_abs = phi0 + np.arange(1, n + 1)
    rec.crank_angle_deg = np.mod(phi_abs, 720.0)
    rec.cycle = (cycle0 + np.floor(phi_abs / 720.0)).astype(np.float64)
    return rec


def set_chamber(rec, prefix, t, v, m):
    """Fill a chamber's states (n samples) with p from the ideal-gas law."""
    t = np.asarray(t, dtype=float)
    v = np.broadcast_to(np.asarray(v, dtype=float), t.shape).copy()
    m = np.broadcast_to(np.asarray(m, dtype=float), t.shape + (4,)).copy()
    setattr(rec, prefix + "t_k", t)
    setattr(rec, prefix + "v_m3", v)
    setattr(rec, prefix + "mass_kg", m)
    setattr(rec, prefix + "p_pa", np.array([pressure(t[k], v[k], m[k]) for k in range(len(t))]))


def inert_chamber(rec, prefix, n):
    """A closed chamber that does nothing (air at 400 K in the prechamber volume)."""
    set_chamber(rec, prefix, np.full(n, 400.0), V_PRE, 5e-5 * AIR)


def split(rec: CylinderOutput, k: int) -> tuple[CylinderOutput, CylinderOutput]:
    """(first k samples, the rest) of a record."""
    def take(sl):
        kw = {}
        for name in rec.__dataclass_fields__:
            val = getattr(rec, name)
            kw[name] = val[sl] if isinstance(val, np.ndarray) else val
        return CylinderOutput(**kw)
    return take(slice(0, k)), take(slice(k, None))


def constant_volume_combustion(n=40, m_fuel=10e-6, heat_per_deg=0.0, energy_heat=True, t_start=900.0):
    """Prechamber: closed rigid chamber burning m_fuel over n degrees (sine-squared rate) with optional heat loss.

    Sample 0 is the initial state (zero increments).  energy_heat=False leaves Q out of the energy equation
    while still reporting it: a deliberately broken 'cylinder'.
    """
    m0 = 1.0e-3 * np.array([0.20, 0.74, 0.04, 0.02])
    x = np.linspace(0.0, 1.0, n + 1)
    burned = m_fuel * (x - np.sin(2 * np.pi * x) / (2 * np.pi))
    dm_fb = np.diff(burned)
    t = [t_start]
    m = [m0]
    q = np.full(n, heat_per_deg)
    q_over_t = np.zeros(n)
    for k in range(n):
        m_new = m[-1] + NU * dm_fb[k]
        u_new = thermo.mix_u(t[-1], m[-1]) + thermo.FUEL_H_J_PER_KG * dm_fb[k] - (q[k] if energy_heat else 0.0)
        t_new = thermo.temperature_from_u(u_new, m_new, t[-1])
        q_over_t[k] = q[k] / (0.5 * (t[-1] + t_new))  # constant heat rate over the degree, T ~ linear
        t.append(t_new)
        m.append(m_new)
    rec = record(n + 1, phi0=160.0 - 1.0)
    inert_chamber(rec, "main_", n + 1)
    set_chamber(rec, "pre_", np.array(t), V_PRE, np.array(m))
    rec.pre_fuel_burned_kg[1:] = dm_fb
    rec.pre_heat_j[1:] = q
    rec.pre_heat_over_t_j_per_k[1:] = q_over_t
    rec.fuel_injected_kg[1:] = dm_fb
    return split(rec, 1)


def slider_crank_volume(phi_deg):
    bore, stroke, cr, lam = 0.14, 0.18, 17.7, 3.7
    r = stroke / 2
    vs = math.pi * bore ** 2 / 4 * stroke
    vc = vs / (cr - 1) - V_PRE
    th = np.radians(np.asarray(phi_deg) - 180.0)   # paper axis: TDC at 180
    x = r * (1 - np.cos(th)) + r * lam * (1 - np.sqrt(1 - (np.sin(th) / lam) ** 2))
    return vc + math.pi * bore ** 2 / 4 * x


def isentropic_compression(n=180, mass=3.2e-3, t_start=330.0, work_sign=1.0):
    """Main chamber: closed adiabatic reversible compression of air BDC -> TDC (phi 0 -> 180)."""
    m = mass * AIR
    phi = np.arange(0, n + 1, dtype=float)
    v = slider_crank_volume(phi)
    s_target = thermo.mix_s(t_start, pressure(t_start, v[0], m), m)
    t = np.array([brentq(lambda tt: thermo.mix_s(tt, pressure(tt, vk, m), m) - s_target, 200.0, 3000.0,
                         xtol=1e-13) for vk in v])
    u = np.array([thermo.mix_u(tk, m) for tk in t])
    rec = record(n + 1, phi0=-1.0)
    set_chamber(rec, "main_", t, v, m)
    inert_chamber(rec, "pre_", n + 1)
    rec.work_j[1:] = -work_sign * np.diff(u)       # adiabatic: W = -dU per degree
    return split(rec, 1)


def reversible_cycle(n_cycles=3, phi_start=250.0, mass=3.0e-3, subdiv=64):
    """Main chamber, closed, periodic reversible cycle with heat exchange: T(phi) and V(phi) prescribed,
    dQ_loss = -T dS, W = int p dV (both integrated on a fine sub-grid), int dQ/T = -dS exactly."""
    m = mass * AIR
    n = int(720 * n_cycles)
    phi_f = phi_start + np.linspace(0.0, n, n * subdiv + 1)
    t_f = 700.0 + 300.0 * np.sin(np.radians(phi_f)) + 120.0 * np.cos(np.radians(2 * phi_f))
    v_f = slider_crank_volume(np.mod(phi_f, 720.0))
    p_f = np.array([pressure(a, b, m) for a, b in zip(t_f, v_f)])
    s_f = np.array([thermo.mix_s(a, b, m) for a, b in zip(t_f, p_f)])
    seg = np.arange(n + 1) * subdiv

    def per_degree_integral(f, g):  # int f dg, trapezoid on the sub-grid, per degree
        c = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(g))])
        return np.diff(c[seg])
    rec = record(n + 1, phi0=phi_start - 1.0)
    set_chamber(rec, "main_", t_f[seg], v_f[seg], m)
    inert_chamber(rec, "pre_", n + 1)
    rec.work_j[1:] = per_degree_integral(p_f, v_f)
    rec.main_heat_j[1:] = -per_degree_integral(t_f, s_f)
    rec.main_heat_over_t_j_per_k[1:] = -np.diff(s_f[seg])
    return split(rec, 1)


# ------------------------------------------------------------------------------------------ definitions
@pytest.mark.validation
def test_fuel_chemical_availability_eq11():
    assert A_FCH == pytest.approx(42.5e6 * (1.0422 + 0.011925 * 26 / 12 - 0.042 / 12), rel=1e-14)
    assert A_FCH / thermo.LHV_J_PER_KG == pytest.approx(1.064, abs=1e-3)


@pytest.mark.validation
def test_dead_state_has_zero_availability_and_matches_cantera(gas):
    m = 2e-3 * np.array([0.15, 0.73, 0.08, 0.04])
    v_dead = thermo.mix_r(m) * T0 / P0
    assert abs(chamber_availability([T0], [P0], [v_dead], [m])[0]) < 1e-9 * thermo.mix_h(T0, m).__abs__()
    for t, v in [(350.0, 2e-3), (1800.0, 2e-4), (900.0, 1e-3)]:
        a = chamber_availability([t], [pressure(t, v, m)], [v], [m])[0]
        assert a == pytest.approx(ct_availability(gas, t, v, m), rel=1e-7, abs=1e-6)


@pytest.mark.validation
def test_stream_dead_gibbs_is_cantera_gibbs(gas):
    dm = 1e-4 * np.array([0.1, 0.7, 0.12, 0.08])
    assert stream_dead_gibbs(dm)[0] == pytest.approx(ct_dead_gibbs(gas, dm), rel=1e-7)
    # homogeneous of degree one in the carried masses, odd in the direction
    assert stream_dead_gibbs(-3 * dm)[0] == pytest.approx(-3 * stream_dead_gibbs(dm)[0], rel=1e-12)
    # mu_i0 reproduces G0 (Euler) and falls as x_i falls (ideal mixing)
    mu = dead_chemical_potentials(dm)[0]
    assert mu @ dm == pytest.approx(stream_dead_gibbs(dm)[0], rel=1e-12)


@pytest.mark.validation
@pytest.mark.parametrize("t,p1,p2", [(300.0, 2.5e5, 1.0e5), (800.0, 40e5, 12e5), (1500.0, 3e5, 2.9e5)])
def test_throttling_flow_availability_drop(t, p1, p2):
    """Flow availability of an ideal gas at the same T falls by T0 R ln(p1/p2) per kg."""
    y = AIR
    b1 = flow_availability([y], [thermo.mix_h(t, y)], [thermo.mix_s(t, p1, y)])[0]
    b2 = flow_availability([y], [thermo.mix_h(t, y)], [thermo.mix_s(t, p2, y)])[0]
    assert b1 - b2 == pytest.approx(T0 * thermo.mix_r(y) * math.log(p1 / p2), rel=1e-10)


# ------------------------------------------------------------------------------------------ closed problems
@pytest.mark.validation
def test_adiabatic_constant_volume_combustion(gas):
    init, rec = constant_volume_combustion()
    r = cylinder_terms(init, rec)
    p = r.pre
    m_fb = rec.pre_fuel_burned_kg.sum()
    a_start = ct_availability(gas, init.pre_t_k[0], V_PRE, init.pre_mass_kg[0])
    a_end = ct_availability(gas, rec.pre_t_k[-1], V_PRE, rec.pre_mass_kg[-1])
    # availability balance: Delta A + I = fuel availability
    assert p.control_volume.sum() == pytest.approx(a_end - a_start, rel=1e-6)
    assert p.control_volume.sum() + p.irreversibility.sum() == pytest.approx(A_FCH * m_fb, rel=1e-12)
    i_expected = A_FCH * m_fb - (a_end - a_start)
    assert p.irreversibility.sum() == pytest.approx(i_expected, rel=1e-5)
    # entropy route: S_gen = S_end - S_start - s_f m_fb (Cantera entropies)
    s_gen = (ct_entropy(gas, rec.pre_t_k[-1], rec.pre_p_pa[-1], rec.pre_mass_kg[-1])
             - ct_entropy(gas, init.pre_t_k[0], init.pre_p_pa[0], init.pre_mass_kg[0])
             - thermo.FUEL_S_J_PER_KG_K * m_fb)
    assert p.irreversibility_entropy.sum() == pytest.approx(T0 * s_gen, rel=1e-5)
    # the two routes differ by exactly the chemical-reference term D (closed: D = m_fb (a - g_f) + Delta G0)
    d = m_fb * (A_FCH - FUEL_G_J_PER_KG) + ct_dead_gibbs(gas, rec.pre_mass_kg[-1]) - ct_dead_gibbs(
        gas, init.pre_mass_kg[0])
    assert p.irreversibility.sum() - p.irreversibility_entropy.sum() == pytest.approx(d, rel=1e-4)
    assert np.all(p.reference_mixing == 0.0)
    assert abs(p.reference_remainder.sum()) < 1e-3 * abs(d)
    assert np.abs(p.energy_residual).max() < 1e-6
    assert np.abs(p.mismatch).max() < 1e-6 * A_FCH * m_fb
    # combustion is irreversible at every degree, on both routes; nothing happens in the main chamber
    assert p.irreversibility.min() > 0.0 and p.irreversibility_entropy.min() > 0.0
    assert np.abs(r.main.irreversibility).max() < 1e-9
    # the irreversibility is a sizeable part of the fuel availability (order 20-30 % in engines)
    assert 0.1 < p.irreversibility.sum() / (A_FCH * m_fb) < 0.5


@pytest.mark.parametrize("t_start", [900.0, 1500.0])
def test_combustion_estimate_tracks_the_burn_irreversibility(t_start):
    """Adiabatic rigid burn: the heat-at-T estimate dm [a_fch - LHV (1 - T0/T)] ignores the composition
    change and the temperature dependence of the heat of reaction (0.2 % of I from 900 K, 2.5 % from
    1500 K): a yardstick to a few % of I, not a balance term."""
    init, rec = constant_volume_combustion(t_start=t_start)
    p = cylinder_terms(init, rec).pre
    assert p.combustion_estimate.sum() == pytest.approx(p.irreversibility.sum(), rel=0.05)
    t_mid = 0.5 * (rec.pre_t_k + np.concatenate([init.pre_t_k, rec.pre_t_k[:-1]]))
    by_hand = rec.pre_fuel_burned_kg * (A_FCH - thermo.LHV_J_PER_KG * (1.0 - T0 / t_mid))
    assert p.combustion_estimate == pytest.approx(by_hand, rel=1e-12, abs=1e-15)


@pytest.mark.validation
def test_burning_hotter_destroys_less_availability():
    cool = cylinder_terms(*constant_volume_combustion(t_start=900.0)).pre
    hot = cylinder_terms(*constant_volume_combustion(t_start=1500.0)).pre
    assert hot.irreversibility.sum() < cool.irreversibility.sum()
    assert hot.combustion_estimate.sum() < cool.combustion_estimate.sum()


@pytest.mark.validation
def test_isentropic_compression_has_no_irreversibility(gas):
    init, rec = isentropic_compression()
    r = cylinder_terms(init, rec)
    mc = r.main
    work_in = (rec.work_j - P0 * np.diff(np.concatenate([init.main_v_m3, rec.main_v_m3])))
    scale = np.abs(work_in).max()
    assert np.abs(mc.irreversibility).max() < 1e-7 * scale
    assert np.abs(mc.entropy_generation_j_per_k).max() < 1e-8 * scale / T0
    np.testing.assert_allclose(mc.control_volume, mc.work, rtol=1e-7, atol=1e-7 * scale)
    a0 = ct_availability(gas, init.main_t_k[0], init.main_v_m3[0], init.main_mass_kg[0])
    a1 = ct_availability(gas, rec.main_t_k[-1], rec.main_v_m3[-1], rec.main_mass_kg[-1])
    assert mc.control_volume.sum() == pytest.approx(a1 - a0, rel=1e-6)
    assert mc.work.sum() == pytest.approx(-work_in.sum(), rel=1e-12)
    assert np.abs(mc.mismatch).max() < 1e-7 * scale


@pytest.mark.validation
def test_steady_throttling_control_volume():
    """A chamber held at (T, p2) with air entering at (T, p1) and leaving at (T, p2): I = dm T0 R ln(p1/p2)."""
    n, t, p1, v = 10, 600.0, 3.0e5, 1.5e-3
    dm = 2e-5
    m = AIR * (v * 1.0e5 / (thermo.mix_r(AIR) * t))
    p2 = pressure(t, v, m)
    rec = record(n + 1, phi0=500.0)
    set_chamber(rec, "main_", np.full(n + 1, t), v, m)
    inert_chamber(rec, "pre_", n + 1)
    rec.intake_mass_kg[:] = dm * AIR
    rec.intake_enthalpy_j[:] = dm * thermo.mix_h(t, AIR)
    rec.intake_entropy_j_per_k[:] = dm * thermo.mix_s(t, p1, AIR)
    rec.exhaust_mass_kg[:] = dm * AIR
    rec.exhaust_enthalpy_j[:] = dm * thermo.mix_h(t, AIR)
    rec.exhaust_entropy_j_per_k[:] = dm * thermo.mix_s(t, p2, AIR)
    init, rec = split(rec, 1)
    r = cylinder_terms(init, rec)
    expected = dm * T0 * thermo.mix_r(AIR) * math.log(p1 / p2)
    np.testing.assert_allclose(r.main.irreversibility, expected, rtol=1e-9)
    np.testing.assert_allclose(r.main.irreversibility_entropy, expected, rtol=1e-9)
    np.testing.assert_allclose(r.intake_flow - r.exhaust_flow, expected, rtol=1e-9)
    assert np.abs(r.main.mismatch).max() < 1e-9 * expected
    assert np.abs(r.main.reference_mixing).max() < 1e-9 * expected


@pytest.mark.validation
def test_mixing_term_is_the_ideal_mixing_exergy():
    """Air flowing (same T, p) into burned gas: I - T0 S_gen = the mixing term = -T0 n R ln-divergence."""
    t, v = 700.0, 1e-3
    y_cv = np.array([0.05, 0.74, 0.14, 0.07])
    m0 = y_cv * (v * 2e5 / (thermo.mix_r(y_cv) * t))
    p = pressure(t, v, m0)
    dm = 1e-7 * AIR
    m1 = m0 + dm
    # energy: U1 = U0 + h_in dm (no work, no heat)
    t1 = thermo.temperature_from_u(thermo.mix_u(t, m0) + thermo.mix_h(t, dm), m1, t)
    rec = record(2, phi0=500.0)
    set_chamber(rec, "main_", np.array([t, t1]), v, np.array([m0, m1]))
    inert_chamber(rec, "pre_", 2)
    rec.intake_mass_kg[1] = dm
    rec.intake_enthalpy_j[1] = thermo.mix_h(t, dm)
    rec.intake_entropy_j_per_k[1] = thermo.mix_s(t, p, dm)
    init, rec = split(rec, 1)
    r = cylinder_terms(init, rec).main
    x_cv = (y_cv / thermo.MW_KG_PER_MOL) / (y_cv / thermo.MW_KG_PER_MOL).sum()
    n_in = dm / thermo.MW_KG_PER_MOL
    x_in = n_in / n_in.sum()
    nz = x_in > 0
    expected = -T0 * thermo.R_UNIVERSAL * np.sum(n_in[nz] * np.log(x_in[nz] / x_cv[nz]))
    assert expected < 0.0
    # the code takes mu at the mid-point composition, the closed form at the start one: O(dm/m) = 1e-4 apart
    assert r.reference_mixing[0] == pytest.approx(expected, rel=5e-4)
    assert r.irreversibility[0] - r.irreversibility_entropy[0] == pytest.approx(expected, rel=5e-4)
    assert r.irreversibility_entropy[0] > 0.0      # mixing generates entropy
    assert abs(r.mismatch[0]) < 1e-6 * abs(expected)


# ------------------------------------------------------------------------------------------ the identity


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2 ** 31 - 1))
def test_route_relation_is_the_energy_residual_for_any_record(seed):
    """For arbitrary (even unphysical) records, I - T0 S_gen - D equals the first-law residual E exactly:
    the derivation in docs/second_law.md checked numerically, all flows and both chambers."""
    rng = np.random.default_rng(seed)
    n = 6
    rec = record(n + 1, phi0=float(rng.integers(0, 720)))
    set_chamber(rec, "main_", rng.uniform(300, 2500, n + 1), rng.uniform(4e-5, 2e-3, n + 1),
                rng.uniform(1e-6, 1e-3, (n + 1, 4)))
    set_chamber(rec, "pre_", rng.uniform(300, 2500, n + 1), V_PRE, rng.uniform(1e-6, 1e-3, (n + 1, 4)))
    for name in ("work_j", "main_heat_j", "pre_heat_j", "intake_enthalpy_j", "exhaust_enthalpy_j",
                 "throat_enthalpy_j"):
        setattr(rec, name, rng.normal(0, 50, n + 1))
    for name in ("main_heat_over_t_j_per_k", "pre_heat_over_t_j_per_k", "intake_entropy_j_per_k",
                 "exhaust_entropy_j_per_k", "throat_entropy_j_per_k"):
        setattr(rec, name, rng.normal(0, 0.1, n + 1))
    for name in ("intake_mass_kg", "exhaust_mass_kg", "throat_mass_kg"):
        setattr(rec, name, rng.uniform(0, 1e-5, (n + 1, 4)) * rng.choice([-1, 1], (n + 1, 1)))
    rec.main_fuel_burned_kg = rng.uniform(0, 1e-6, n + 1)
    rec.pre_fuel_burned_kg = rng.uniform(0, 1e-6, n + 1)
    init, rec = split(rec, 1)
    r = cylinder_terms(init, rec)
    for c in (r.main, r.pre):
        scale = np.abs(c.irreversibility).max() + np.abs(c.irreversibility_entropy).max() + 1.0
        np.testing.assert_allclose(c.mismatch, c.energy_residual, atol=1e-9 * scale, rtol=0)
        np.testing.assert_allclose(c.reference_total, c.irreversibility - c.irreversibility_entropy
                                   - c.energy_residual, atol=1e-9 * scale, rtol=0)
    # Eq. 13: the cylinder balance without the throat terms gives the same total irreversibility
    i13 = (r.main.work + r.total("heat") + r.total("fuel") + r.intake_flow - r.exhaust_flow
           - r.total("control_volume"))
    np.testing.assert_allclose(r.total("irreversibility"), i13, atol=1e-9 * np.abs(i13).max())


# ------------------------------------------------------------------------------------------ the check can fail
def _summary_of(init, rec):
    return cycle_summary(cylinder_terms(init, rec))


def test_consistent_records_pass_the_checks():
    s = _summary_of(*constant_volume_combustion(heat_per_deg=0.4))
    assert s["entropy_route_mismatch_pct"] < 1e-4
    assert s["negative_irreversibility_pct"] == 0.0
    # closure is not expected for a non-cyclic process; the other checks pass
    assert [f for f in validate_summary(s) if "closure" not in f] == []


def test_energy_equation_error_in_the_cylinder_is_detected():
    s = _summary_of(*constant_volume_combustion(heat_per_deg=0.4, energy_heat=False))
    assert s["entropy_route_mismatch_pct"] > 0.5
    assert any("mismatch" in f for f in validate_summary(s))
    assert s["energy_residual_j"] == pytest.approx(-0.4 * 40, rel=1e-6)


def test_wrong_work_sign_is_detected():
    s = _summary_of(*isentropic_compression(work_sign=-1.0))
    assert s["entropy_route_mismatch_j"] > 0.5 * abs(s["work_j"])


def test_wrong_heat_entropy_sign_is_detected():
    """The entropy data enter both routes alike, so a wrong int dQ/T does not show in the mismatch; it
    shows as negative entropy generation / irreversibility (second law violated)."""
    init, rec = reversible_cycle(n_cycles=1, phi_start=0.0)
    rec.main_heat_over_t_j_per_k *= -1.0
    s = _summary_of(init, rec)
    assert s["negative_irreversibility_entropy_route_j"] > 0.1 * abs(s["work_j"])
    assert any("negative_irreversibility" in f for f in validate_summary(s))


# ------------------------------------------------------------------------------------------ cycles, analyser
@pytest.mark.validation
def test_reversible_periodic_cycle_closes_and_has_no_irreversibility():
    init, rec = reversible_cycle(n_cycles=1, phi_start=0.0)
    r = cylinder_terms(init, rec)
    s = cycle_summary(r)
    scale = abs(s["work_j"])
    assert scale > 50.0                                       # a real cycle with net work
    assert abs(s["cycle_closure_j"]) < 1e-9 * scale          # steady cyclic: sum dA = 0
    assert np.abs(r.main.irreversibility).max() < 1e-5 * scale
    assert np.abs(r.main.irreversibility_entropy).max() < 1e-9 * scale
    # net work delivered = net heat availability received (sum -A_L), nothing destroyed
    assert s["work_j"] == pytest.approx(-s["heat_loss_j"], rel=1e-5)


@pytest.mark.parametrize("block", [1, 7, 120])
def test_analyser_block_by_block_matches_batch_and_reports_complete_cycles(block):
    init, rec = reversible_cycle(n_cycles=3, phi_start=250.0)
    # without the initial state: the first cycle is partial, the run then has two complete cycles
    n = len(rec.crank_angle_deg)
    blocks = [_slice(rec, slice(k, min(k + block, n))) for k in range(0, n, block)]
    an = AvailabilityAnalyser(initial=init)
    got, rates = [], []
    for b in blocks:
        r, cyc = an.feed(b)
        rates.append(r)
        got.extend(cyc)
    assert [c.cycle for c in got] == [1, 2]
    for c in got:
        assert len(c.terms) == 720
        assert c.terms.crank_angle_deg[0] == 1.0 and c.terms.crank_angle_deg[-1] == 720.0
        assert np.all(c.terms.cycle == c.cycle)
        assert abs(c.summary["cycle_closure_j"]) < 1e-9 * abs(c.summary["work_j"])
    whole = cylinder_terms(init, rec)
    batch = analyse_run(blocks, initial=init)
    np.testing.assert_allclose(batch.rates[1].total("irreversibility"), whole.total("irreversibility"),
                               rtol=0, atol=1e-12 * np.abs(whole.main.control_volume).max())
    assert batch.cycles[1][-1].summary == pytest.approx(got[-1].summary, nan_ok=True)
    assert batch.summary()["engine"]["work_j"] == pytest.approx(got[-1].summary["work_j"])


def test_analyser_without_initial_state_and_with_a_gap():
    init, rec = reversible_cycle(n_cycles=2, phi_start=0.0)
    an = AvailabilityAnalyser()
    r, cyc = an.feed(_slice(rec, slice(0, 100)))
    assert len(r) == 99 and cyc == []
    with pytest.raises(ValueError, match="contiguous"):
        an.feed(_slice(rec, slice(101, 200)))
    an.reset()
    _, cyc = an.feed(_slice(rec, slice(718, 1440)))   # starts at phi = 719: degree ending at 720 is the start
    assert len(cyc) == 1 and len(cyc[0].terms) == 720 and cyc[0].cycle == 1


REQUIRED_KEYS = ("work_pct", "heat_loss_pct", "irreversibility_pct", "main_irreversibility_share_pct",
                 "prechamber_irreversibility_share_pct", "prechamber_heat_loss_share_pct",
                 "throat_flow_availability_pct", "exhaust_pct", "cycle_closure_pct",
                 "entropy_route_mismatch_pct", "work_j", "heat_loss_j", "irreversibility_j", "exhaust_j",
                 "throat_flow_availability_j", "cycle_closure_j", "work_pct_burned", "irreversibility_pct_burned")


def test_summary_keys_and_shares():
    s = _summary_of(*constant_volume_combustion(heat_per_deg=0.4))
    e = engine_mean([s, s])
    for d in (s, e):
        assert set(REQUIRED_KEYS) <= set(d)
    # all the burning is in the prechamber here
    assert s["prechamber_irreversibility_share_pct"] == pytest.approx(100.0, abs=1e-6)
    assert s["prechamber_heat_loss_share_pct"] == pytest.approx(100.0)
    assert s["heat_loss_j"] > 0.0 and s["heat_loss_j"] < 0.4 * 40    # part of the heat is availability
    assert s["irreversibility_pct"] == pytest.approx(100 * s["irreversibility_j"] / (A_FCH * 10e-6), rel=1e-9)


def test_engine_mean_is_ratio_of_sums():
    s1 = _summary_of(*constant_volume_combustion(m_fuel=8e-6))
    s2 = _summary_of(*constant_volume_combustion(m_fuel=14e-6))
    e = engine_mean([s1, s2])
    assert e["irreversibility_j"] == pytest.approx(0.5 * (s1["irreversibility_j"] + s2["irreversibility_j"]))
    assert e["irreversibility_pct"] == pytest.approx(
        100 * (s1["irreversibility_j"] + s2["irreversibility_j"])
        / (s1["fuel_availability_injected_j"] + s2["fuel_availability_injected_j"]))


def test_flat_arrays_view():
    init, rec = constant_volume_combustion()
    r = cylinder_terms(init, rec)
    flat = r.as_arrays()
    np.testing.assert_array_equal(flat["cylinder_irreversibility"], r.main.irreversibility + r.pre.irreversibility)
    assert all(v.shape[0] == len(r) for v in flat.values())


def test_concat_records_roundtrip():
    init, rec = isentropic_compression(n=20)
    a, b = split(rec, 8)
    back = concat_records([a, b])
    for name, v in rec.arrays().items():
        np.testing.assert_array_equal(getattr(back, name), v)


def _slice(rec, sl):
    kw = {}
    for name in rec.__dataclass_fields__:
        val = getattr(rec, name)
        kw[name] = val[sl] if isinstance(val, np.ndarray) else val
    return CylinderOutput(**kw)


# ------------------------------------------------------------------------------------------ figures
def test_plot_availability_writes_pngs(tmp_path):
    from bench_reports.availability_plots import plot_availability
    init, rec = reversible_cycle(n_cycles=1, phi_start=0.0)
    an = AvailabilityAnalyser(initial=init)
    _, cyc = an.feed(rec)
    paths = plot_availability(cyc[0], tmp_path)
    assert len(paths) >= 4
    for p in paths:
        assert p.exists() and p.stat().st_size > 10_000
    run = analyse_run([rec], initial=init)
    assert [p.name for p in plot_availability(run, tmp_path / "run")] == [p.name for p in paths]


# ------------------------------------------------------------------------------------------ integration
_HAS_CYLINDER = importlib.util.find_spec("sim_core.cylinder.cylinder") is not None
needs_cylinder = pytest.mark.skipif(not _HAS_CYLINDER, reason="sim_core.cylinder.cylinder is absent: no real records")


@pytest.fixture(scope="module")
def real_run():
    from cylinder_standalone import run_fixed

    from sim_core.cylinder.cylinder import Cylinder
    rec, cyl = run_fixed(n_cycles=3, fuel_mass_kg=1.5e-4, block_deg=60)
    return Cylinder(cyl.params, 1).initial_output(), rec


@pytest.mark.validation
@needs_cylinder
def test_real_cylinder_records_pass_the_second_law_checks(real_run):
    init, rec = real_run
    run = analyse_run([rec], initial=init)
    assert [c.cycle for c in run.cycles[1]] == [1, 2, 3]
    s = run.cycles[1][-1].summary
    assert validate_summary(s) == [], validate_summary(s)
    # loose physical bounds (the cylinder calibration is not this module's business)
    assert 10.0 < s["work_pct"] < 60.0
    assert 5.0 < s["heat_loss_pct"] < 40.0
    assert 5.0 < s["irreversibility_pct"] < 45.0
    assert 0.0 < s["exhaust_pct"] < 50.0
    assert s["main_irreversibility_share_pct"] + s["prechamber_irreversibility_share_pct"] == pytest.approx(100.0)
    # the raw routes differ by the reference terms (combustion > 0 here, mixing < 0), the rest is E = 0
    assert s["reference_combustion_j"] > 0.0 and s["reference_mixing_j"] < 0.0
    assert abs(s["entropy_route_raw_difference_pct"] - s["entropy_route_expected_difference_pct"]) < 0.01
    assert s["entropy_route_mismatch_pct"] < 1e-3
    # energy bookkeeping of the whole cycle: fuel in = work + heat loss + exhaust - intake + I + dA
    lhs = s["fuel_availability_burned_j"] + s["intake_flow_availability_j"]
    rhs = s["work_j"] + s["heat_loss_j"] + s["exhaust_j"] + s["irreversibility_j"] + s["cycle_closure_j"]
    assert lhs == pytest.approx(rhs, rel=1e-9)


@needs_cylinder
def test_real_records_block_by_block_equal_batch(real_run):
    init, rec = real_run
    an = AvailabilityAnalyser(initial=init)
    got = []
    n = len(rec.crank_angle_deg)
    for k in range(0, n, 37):
        got.extend(an.feed(_slice(rec, slice(k, min(k + 37, n))))[1])
    batch = analyse_run([rec], initial=init).cycles[1]
    assert [c.cycle for c in got] == [c.cycle for c in batch]
    assert got[-1].summary == pytest.approx(batch[-1].summary, nan_ok=True)


@needs_cylinder
def test_a_corrupted_real_record_fails_the_check(real_run):
    """10 % of the main-chamber heat missing from the record (an energy-equation error) must be caught."""
    init, rec = real_run
    bad = _slice(rec, slice(None))
    bad.main_heat_j = 0.9 * rec.main_heat_j
    s = analyse_run([bad], initial=init).cycles[1][-1].summary
    assert any("mismatch" in f for f in validate_summary(s))


@needs_cylinder
def test_interleaved_cylinders_with_firing_offsets():
    """Blocks of cylinders 1 and 5 (offset 120 deg) interleaved as the plant emits them: each cylinder's
    cycles are its own phi 0 -> 720, the partial first cycle of cylinder 5 is not reported."""
    from sim_core.cylinder.cylinder import AIR_Y, Cylinder, CylinderParams
    from sim_core.records import BlockWindow, InjectionCommand
    params = CylinderParams.load()
    cyls = {c: Cylinder(params, c) for c in (1, 5)}
    init = [c.initial_output() for c in cyls.values()]
    omega = 1180 * math.pi / 30
    blocks = []
    for k, start in enumerate(range(0, 1560, 60)):
        for c, cyl in cyls.items():
            cmds = [InjectionCommand(c, n, 157.0, 20.0, 1.5e-4, 2e7, 0.0, 1180.0) for n in (1, 2, 3)]
            blocks.append(cyl.advance(BlockWindow(k, start, 60), omega, (1.45e5, 320.0, AIR_Y),
                                      (1.35e5, 750.0, AIR_Y), cmds))
    run = analyse_run(blocks, initial=init)
    assert [c.cycle for c in run.cycles[1]] == [1, 2]
    assert [c.cycle for c in run.cycles[5]] == [1, 2]  # theta 120-840, 840-1560; 0-120 (cycle 0) is partial
    assert len(run.rates[5]) == 1560
    assert run.rates[5].crank_angle_deg[0] == 601.0
    s = run.summary()
    assert set(s["cylinders"]) == {1, 5}
    assert s["engine"]["work_j"] == pytest.approx(0.5 * (run.cycles[1][-1].summary["work_j"]
                                                         + run.cycles[5][-1].summary["work_j"]))
    for c in (1, 5):
        assert run.cycles[c][-1].summary["entropy_route_mismatch_pct"] < 1e-3


@pytest.mark.validation
@needs_cylinder
@pytest.mark.parametrize("diameter_m", [0.043578, 0.060])
def test_the_throat_exchange_leaves_no_negative_irreversibility_in_either_chamber(diameter_m):
    """The turbulent throat exchange swaps equal masses at the throat: both streams carry their entropy at one
    pressure, so each chamber books only the mixing of what it receives. Taken at its own chamber's pressure,
    the stream going against the pressure difference made the entropy generation of the chamber it entered
    negative for ~70 degrees: 6.8 % of I with the prechamber study's 60 mm (0.1 % at Table 1's 43.6 mm)."""
    from cylinder_standalone import run_fixed

    from sim_core.config import CONFIG_DIR
    from sim_core.cylinder.cylinder import Cylinder, CylinderParams
    from sim_core.run.scenario_config import load_scenario

    loaded = load_scenario(CONFIG_DIR / "scenarios" / "steady.yaml", [f"engine.prechamber_diameter_m={diameter_m}"])
    params = CylinderParams.from_engine_config(loaded.engine)
    rec, _ = run_fixed(params, n_cycles=3, fuel_mass_kg=1.5e-4, block_deg=60)
    s = analyse_run([rec], initial=Cylinder(params, 1).initial_output()).cycles[1][-1].summary
    assert validate_summary(s) == [], validate_summary(s)
    for key in ("negative_irreversibility_j", "negative_irreversibility_entropy_route_j"):
        assert s[key] < 5e-4 * s["irreversibility_j"], (key, s[key], s["irreversibility_j"])   # < 0.05 % of I
