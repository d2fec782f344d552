import dataclasses
import math

import numpy as np
import pytest
from airpath_helpers import AP, Clock, toy_engine_flows
from scipy.optimize import fsolve

from sim_core.airpath.compressor import parametric_efficiency, parametric_flow
from sim_core.airpath.flow_predictor import split
from sim_core.airpath.turbine import isentropic_drop, nozzle_flow, turbine_efficiency
from sim_core.airpath.turbocharger import AIR_Y, AirPath
from sim_core.cycle_predictor import MAX_PREDICTED_BLOCK_DEG
from sim_core.properties.thermo import FUEL_STOICH_KG_PER_KG, mix_cp, mix_h, mix_r, mix_u, temperature_from_h
from sim_core.records import BlockWindow, CylinderOutput


def random_flows(rng, K, scale=4e-5):
    """Signed per-degree flows of the six cylinders summed: mostly forward, sometimes reversed."""
    dmi = np.abs(rng.normal(scale, scale, (K, 1))) * AIR_Y + rng.normal(0, 2e-6, (K, 4)) * (rng.random((K, 1)) < 0.2)
    hi = dmi.sum(axis=1) * 3.1e3 + rng.normal(0, 50.0, K)
    burned = np.array([0.15, 0.72, 0.08, 0.05])
    dme = np.abs(rng.normal(scale, scale, (K, 1))) * burned - 3e-6 * (rng.random((K, 1)) < 0.1) * burned
    he = dme.sum(axis=1) * (-1.2e6) + rng.normal(0, 20.0, K)
    return dmi, hi, dme, he


@pytest.mark.validation
@pytest.mark.parametrize("K", [1, 7, 40, 90])
def test_mass_and_energy_balances_close_exactly(K):
    """Two engine cycles of random flows: the manifolds' mass, species and energy change by what came in and
    went out, exactly, the flow prediction's corrections included (its predictions of random flows are
    wrong, and every kg of them must still be taken back)."""
    ap = AirPath(AP)
    clock = Clock(1180)
    rng = np.random.default_rng(K)
    shaft = clock.initial()
    ap.initial_output()
    mi0, me0 = ap.manifold_masses()
    ui0, ue0 = ap.energy
    s_in = np.zeros(4)
    s_ex = np.zeros(4)
    h_in = h_ex = 0.0
    for k in range(1440 // K):
        dmi, hi, dme, he = random_flows(rng, K)
        out = ap.advance_flows(BlockWindow(k, k * K, K), shaft, dmi, hi, dme, he)
        shaft = clock.block(K)
        s_in += dmi.sum(axis=0)
        s_ex += dme.sum(axis=0)
        h_in += hi.sum()
        h_ex += he.sum()
    # with the flow prediction the manifolds also took the last block's prediction ahead (flow_predictor);
    # blocks longer than MAX_PREDICTED_BLOCK_DEG are not predicted and take their flows one block late
    assert ap.predictor is not None and (ap.predictor.ahead is not None) == (K <= MAX_PREDICTED_BLOCK_DEG)
    if ap.predictor.ahead is not None:
        ahead_in_m, ahead_in_h, ahead_ex_m, ahead_ex_h = split(ap.predictor.ahead)
        s_in += ahead_in_m.sum(axis=0)
        h_in += ahead_in_h.sum()
        s_ex += ahead_ex_m.sum(axis=0)
        h_ex += ahead_ex_h.sum()
    mi, me = ap.manifold_masses()
    c = ap.counters
    assert out.air_in_kg[-1] == c["air_in_kg"] and out.exhaust_out_kg[-1] == c["exhaust_out_kg"]
    assert mi - mi0 == pytest.approx(c["air_in_kg"] - s_in.sum(), abs=1e-15 * mi0 * 1440)
    assert me - me0 == pytest.approx(s_ex.sum() - c["exhaust_out_kg"], abs=1e-15 * me0 * 1440)
    # species balances too (intake: only air enters from the compressor)
    assert np.allclose(ap.mi - (mi0 * AIR_Y), c["air_in_kg"] * AIR_Y - s_in, rtol=0, atol=1e-16 * 1440)
    ui, ue = ap.energy
    assert ui - ui0 == pytest.approx(c["intake_enthalpy_in_j"] - h_in, rel=1e-12, abs=1e-9 * abs(ui0))
    assert ue - ue0 == pytest.approx(h_ex - c["exhaust_enthalpy_out_j"] - c["exhaust_heat_loss_j"],
                                     rel=1e-12, abs=1e-9 * abs(ue0))
    # the reported state is the state of the balances: U = sum m_i u_i(T), p = m R T / V
    assert mix_u(out.intake_t_k[-1], ap.mi) == pytest.approx(ui, rel=1e-12)
    assert mix_u(out.exhaust_t_k[-1], ap.me) == pytest.approx(ue, rel=1e-12)
    assert np.allclose(out.intake_y[-1], ap.mi / mi, rtol=1e-14)


def test_compressor_work_goes_into_the_air_and_the_cooler_removes_its_share():
    ap = AirPath(AP)
    clock = Clock(1500)
    shaft = clock.initial()
    out = ap.initial_output()
    for k in range(720 // 10):
        flows = toy_engine_flows(out, 10, 205e-6, 840.0)
        out = ap.advance_flows(BlockWindow(k, 10 * k, 10), shaft, *flows)
        shaft = clock.block(10)
    c = ap.counters
    h0 = mix_h(AP.ambient_t_k, AIR_Y)
    assert c["intake_enthalpy_in_j"] == pytest.approx(c["air_in_kg"] * h0 + c["compressor_work_j"]
                                                      - c["aftercooler_heat_j"], rel=1e-10)
    t2, tac = out.compressor_outlet_t_k[-1], out.aftercooler_outlet_t_k[-1]
    assert tac == pytest.approx(t2 - AP.aftercooler.effectiveness * (t2 - AP.aftercooler.coolant_t_k))


@pytest.mark.validation
def test_tc_shaft_energy():
    p = dataclasses.replace(AP, min_tc_speed_rpm=1.0)
    ap = AirPath(p)
    clock = Clock(1250)
    shaft = clock.initial()
    out = ap.initial_output()
    w0 = out.tc_speed_rad_s[0]
    for k in range(144):
        flows = toy_engine_flows(out, 5, 150e-6, 760.0)
        out = ap.advance_flows(BlockWindow(k, 5 * k, 5), shaft, *flows)
        shaft = clock.block(5)
    c = ap.counters
    e_kin = 0.5 * p.tc_inertia_kg_m2 * (out.tc_speed_rad_s[-1] ** 2 - w0 ** 2)
    assert e_kin == pytest.approx(p.mechanical_efficiency * c["turbine_work_j"] - c["compressor_work_j"],
                                  rel=1e-9, abs=1e-9)


def quasi_steady_match(p, rpm, fuel_kg, t_in_k, guess, vol_eff=0.92, swept=2.7709e-3):
    """Independent steady solution of the same component equations (no manifold or shaft dynamics):
    compressor flow = engine air flow, turbine flow = air + fuel, eta_m P_t = P_c, exhaust manifold energy."""
    c, t, a = p.compressor, p.turbine, p.aftercooler
    p0, t0 = p.ambient_p_pa, p.ambient_t_k
    r0, cp0 = mix_r(AIR_Y), mix_cp(t0, AIR_Y)
    kap, rho0, h0 = r0 / cp0, p0 / (r0 * t0), mix_h(t0, AIR_Y)
    n_cyl_s = 6 * rpm / 120.0

    def solve(x):
        pim, w, pem, tem, tim = x[0] * 1e5, x[1] * 1e3, x[2] * 1e5, x[3] * 1e3, x[4] * 1e2
        ma = vol_eff * pim / (r0 * tim) * swept * n_cyl_s
        pr = (pim + a.pressure_drop_ref_pa * (ma / a.mass_flow_ref_kg_s) ** 2) / p0
        dh = cp0 * t0 * (pr ** kap - 1)
        u = 0.5 * w * c.impeller_diameter_m
        mc = parametric_flow(dh, u, rho0, c.impeller_diameter_m, c.head_coeff_zero_flow, c.flow_coeff_max)
        eta = parametric_efficiency(mc, u, rho0, c.impeller_diameter_m, c.eta_max, c.flow_coeff_opt,
                                    c.tip_speed_opt_m_s, c.eta_flow_curvature, c.eta_speed_curvature, c.eta_min)
        t2 = temperature_from_h(h0 + dh / eta, AIR_Y, 350.0)
        ye = AIR_Y * ma + FUEL_STOICH_KG_PER_KG * fuel_kg * n_cyl_s
        mt_need = ye.sum()
        ye = ye / ye.sum()
        re, cpe = mix_r(ye), mix_cp(tem, ye)
        g = cpe / (cpe - re)
        mt = nozzle_flow(pem, tem, re, g, p0, t.effective_area_m2)
        dht = isentropic_drop(tem, cpe, g, pem, p0)
        et = turbine_efficiency(0.5 * w * t.wheel_diameter_m / math.sqrt(2 * dht), t.eta_max, t.bsr_opt, t.eta_min)
        e_bal = mt_need * (mix_h(t_in_k, ye) - mix_h(tem, ye)) - p.exhaust_heat_loss_w_per_k * (tem - t0)
        return [(mc - ma) / 0.1, (p.mechanical_efficiency * mt * et * dht - mc * dh / eta) / 1e4,
                (mt - mt_need) / 0.1, e_bal / 1e4, (t2 - a.effectiveness * (t2 - a.coolant_t_k) - tim) / 100]

    x0 = np.array(guess) / [1e5, 1e3, 1e5, 1e3, 1e2]
    x, info, ier, msg = fsolve(solve, x0, xtol=1e-13, full_output=True)
    assert ier == 1 and np.max(np.abs(info["fvec"])) < 1e-9, msg
    return x[0] * 1e5, x[1] * 1e3, x[2] * 1e5, x[3] * 1e3, x[4] * 1e2


@pytest.mark.parametrize("rpm, fuel_mg, t_in", [(1500.0, 205.0, 840.0), (1500.0, 30.0, 480.0),
                                                (1180.0, 150.0, 760.0)])
@pytest.mark.validation
def test_dynamic_air_path_settles_on_the_quasi_steady_match(rpm, fuel_mg, t_in):
    """Smooth toy engine flows (vol. eff. 0.92, gas entering the exhaust manifold at t_in): the per-degree
    filling-and-emptying model with the T/C shaft must converge to the independently solved steady match."""
    ap = AirPath(AP)
    clock = Clock(rpm)
    shaft = clock.initial()
    out = ap.initial_output()
    K = 10
    # 200 cycles: with the issue-11 turbine area (1.915e-3 m2) the 205 mg point runs at ~1.8 bar boost and its
    # T/C speed settles more slowly (80 cycles left it 8e-4 short of the match)
    for k in range(200 * 72):
        out = ap.advance_flows(BlockWindow(k, K * k, K), shaft, *toy_engine_flows(out, K, fuel_mg * 1e-6, t_in))
        shaft = clock.block(K)
    # start the solver 3 % off the dynamic end state (it must find the equations' root, not stay put)
    guess = 1.03 * np.array([out.intake_p_pa[-1], out.tc_speed_rad_s[-1], out.exhaust_p_pa[-1],
                             out.exhaust_t_k[-1], out.intake_t_k[-1]])
    pim, w, pem, tem, tim = quasi_steady_match(AP, rpm, fuel_mg * 1e-6, t_in, guess)
    assert out.intake_p_pa[-1] == pytest.approx(pim, rel=1e-4)
    assert out.tc_speed_rad_s[-1] == pytest.approx(w, rel=2e-4)
    assert out.exhaust_p_pa[-1] == pytest.approx(pem, rel=1e-4)
    assert out.exhaust_t_k[-1] == pytest.approx(tem, rel=1e-4)
    assert out.intake_t_k[-1] == pytest.approx(tim, rel=1e-4)


def test_advance_sums_the_six_cylinders_and_needs_the_shaft():
    rng = np.random.default_rng(5)
    K = 4
    cyls, tot = [], [np.zeros((K, 4)), np.zeros(K), np.zeros((K, 4)), np.zeros(K)]
    for i in range(6):
        c = CylinderOutput.zeros(K, cylinder=i + 1)
        f = random_flows(rng, K, 7e-6)
        c.intake_mass_kg, c.intake_enthalpy_j, c.exhaust_mass_kg, c.exhaust_enthalpy_j = f
        for j in range(4):
            tot[j] = tot[j] + f[j]
        cyls.append(c)
    a, b = AirPath(AP), AirPath(AP)
    ca, cb = Clock(1180), Clock(1180)
    oa = a.advance(BlockWindow(0, 0, K), cyls, ca.initial())
    ob = b.advance_flows(BlockWindow(0, 0, K), cb.initial(), *tot)
    for f in ("intake_p_pa", "exhaust_p_pa", "exhaust_y", "tc_speed_rad_s"):
        assert np.allclose(getattr(oa, f), getattr(ob, f), rtol=1e-14)
    with pytest.raises(TypeError, match="ShaftOutput"):
        a.advance(BlockWindow(1, K, K), cyls, None)
    bad = [dataclasses.replace(c) for c in cyls]
    bad[2].exhaust_enthalpy_j = np.full(K, np.nan)
    with pytest.raises(ValueError, match="exhaust_enthalpy_j"):
        a.advance(BlockWindow(1, K, K), bad, ca.block(K))


def test_deterministic():
    res = []
    for _ in range(2):
        ap = AirPath(AP)
        clock = Clock(1380)
        rng = np.random.default_rng(11)
        shaft = clock.initial()
        outs = []
        for k in range(200):
            out = ap.advance_flows(BlockWindow(k, 3 * k, 3), shaft, *random_flows(rng, 3))
            shaft = clock.block(3)
            outs.append(np.concatenate([v.ravel() for v in out.arrays().values()]))
        res.append(np.concatenate(outs))
    assert np.array_equal(res[0], res[1])


def test_set_state_validates():
    ap = AirPath(AP)
    with pytest.raises(ValueError, match="intake_p_pa"):
        ap.set_state(-1.0, 300.0, 1.2e5, 700.0, 3000.0)
    with pytest.raises(ValueError, match="exhaust_y"):
        ap.set_state(1.2e5, 300.0, 1.2e5, 700.0, 3000.0, exhaust_y=[0.5, 0.6, 0.0, 0.0])
    ap.set_state(1.5e5, 310.0, 1.4e5, 800.0, 4000.0)
    o = ap.initial_output()
    assert o.intake_p_pa[0] == pytest.approx(1.5e5, rel=1e-12) and o.exhaust_t_k[0] == pytest.approx(800.0)
    assert o.air_in_kg[0] == 0.0 and ap.counters["air_in_kg"] == 0.0
