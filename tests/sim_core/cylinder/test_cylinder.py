"""sim_core.cylinder.cylinder: motored and fired cycles, exact closure from the record, contract, determinism."""
import dataclasses
import math

import numpy as np
import pytest
from cylinder_checks import closure, cycle_summary
from cylinder_standalone import run_fixed

from sim_core.cylinder.cylinder import AIR_Y, Cylinder, CylinderParams
from sim_core.properties import thermo
from sim_core.records import BlockWindow, InjectionCommand

NOMINAL = dict(speed_rpm=1180.0, intake=(1.45e5, 320.0, None), exhaust=(1.35e5, 750.0, None),
               fuel_mass_kg=0.75 * 205e-6, start_deg=158.3, duration_deg=20.2, mean_dp_pa=7.1e6)


@pytest.fixture(scope="module")
def params():
    return CylinderParams.load()


@pytest.fixture(scope="module")
def motored(params):
    return run_fixed(params, n_cycles=3, **{**NOMINAL, "fuel_mass_kg": 0.0}, block_deg=720)[0]


@pytest.fixture(scope="module")
def fired(params):
    return run_fixed(params, n_cycles=3, **NOMINAL, block_deg=90)[0]


LAST = (1439, 2159)   # samples (i0, i1]: the third cycle, phi 1..719, 0


@pytest.mark.validation
def test_motored_cycle(motored, params):
    sl = slice(LAST[0] + 1, LAST[1] + 1)
    assert motored.main_fuel_burned_kg.sum() == 0.0 and motored.pre_fuel_burned_kg.sum() == 0.0
    pmax = motored.main_p_pa[sl].max() / 1e5
    # 1.45 bar * 17.7^n with n ~ 1.3-1.37 -> 60-85 bar
    assert 55.0 < pmax < 90.0
    phi = motored.crank_angle_deg[sl]
    assert 170.0 <= phi[np.argmax(motored.main_p_pa[sl])] <= 181.0
    # polytropic exponent of the compression 100-150 deg from log p - log V of the whole cylinder
    m = (phi >= 100) & (phi <= 150)
    v = motored.main_v_m3[sl][m] + motored.pre_v_m3[sl][m]
    n = -np.polyfit(np.log(v), np.log(motored.main_p_pa[sl][m]), 1)[0]
    assert 1.28 < n < 1.40
    # no heat release: over the cycle the gas loses heat to the walls and the net work is negative
    s = cycle_summary(motored, *LAST, params.geometry.swept_volume_m3)
    assert s["heat_main_j"] + s["heat_pre_j"] > 0.0
    assert s["work_j"] < 0.0
    # the throat lets the prechamber lag the main chamber during compression
    i = np.argmax(motored.main_p_pa[sl])
    assert motored.pre_p_pa[sl][i] < motored.main_p_pa[sl][i]


@pytest.mark.validation
@pytest.mark.parametrize("which", ["motored", "fired"])
def test_cycle_mass_and_first_law_closure(which, request):
    rec = request.getfixturevalue(which)
    c = closure(rec, *LAST)
    assert abs(c["mass_residual_kg"]) < 1e-13 * c["mass_throughput_kg"]     # measured <= 8.4e-16
    # docs/validation.md: the first law of each chamber closes to round-off of the energies it sums: the fuel's
    # and the flows', heat's and work's per degree (measured: fired 2.3e-16 of them main, 6e-18 prechamber;
    # motored 2.5e-16): asserted 3e-15 of them (>10x margin). Until 2026-12-25 the bound was 1e-14 of the fuel
    # energy + 1e-12 J, which left the motored cycle (no fuel) a fixed 1e-12 J: 4x its 2.6e-13 J then, and
    # 1.6e-12 J once the valve overlap took 40 % more sub-steps
    bound = 3e-15 * (c["fuel_energy_j"] + c["energy_throughput_j"])
    assert abs(c["main_energy_residual_j"]) < bound
    assert abs(c["pre_energy_residual_j"]) < bound
    assert abs(c["fuel_residual_kg"]) < 1e-15


def test_fired_cycle_burns_the_fuel(fired, params):
    s = cycle_summary(fired, *LAST, params.geometry.swept_volume_m3)
    assert s["fuel_injected_kg"] == pytest.approx(NOMINAL["fuel_mass_kg"], rel=1e-12)
    burned = s["fuel_burned_main_kg"] + s["fuel_burned_pre_kg"]
    assert burned == pytest.approx(s["fuel_injected_kg"], rel=0.02)
    assert s["fuel_burned_pre_kg"] > 0.0 and s["fuel_burned_main_kg"] > 0.0
    assert 0.30 < s["eta_indicated"] < 0.52
    assert s["pmax_main_bar"] > 80.0
    # the prechamber burns first
    sl = slice(LAST[0] + 1, LAST[1] + 1)
    phi = fired.crank_angle_deg[sl]
    first_pre = phi[np.argmax(fired.pre_fuel_burned_kg[sl] > 1e-8)]
    first_main = phi[np.argmax(fired.main_fuel_burned_kg[sl] > 1e-7)]
    assert first_pre <= first_main


def test_record_contract(fired, params):
    n = 3 * 720
    assert fired.main_p_pa.shape == (n,) and fired.main_mass_kg.shape == (n, 4)
    theta = np.arange(1, n + 1)
    np.testing.assert_array_equal(fired.crank_angle_deg, theta % 720)
    np.testing.assert_array_equal(fired.cycle, theta // 720 + 1)
    np.testing.assert_allclose(fired.gas_torque_nm, fired.work_j / (math.pi / 180.0), rtol=1e-14)
    # volume from the slider crank at the sample angles
    g = params.geometry
    np.testing.assert_allclose(fired.main_v_m3[:5], [g.main_volume(p) for p in fired.crank_angle_deg[:5]])
    # ideal gas: p V = m R T in each chamber
    r = np.array([thermo.mix_r(m) for m in fired.pre_mass_kg[:50]])
    np.testing.assert_allclose(fired.pre_p_pa[:50] * fired.pre_v_m3[:50], r * fired.pre_t_k[:50], rtol=1e-12)
    # inertia torque integrates to zero over a cycle; friction is positive
    sl = slice(LAST[0] + 1, LAST[1] + 1)
    assert abs(fired.inertia_torque_nm[sl].sum()) < 1e-9 * np.abs(fired.inertia_torque_nm[sl]).sum()
    assert np.all(fired.friction_torque_nm > 0.0)


def test_determinism_and_block_size_independence(params):
    kw = dict(NOMINAL, n_cycles=2)
    a = run_fixed(params, block_deg=720, **kw)[0]
    b = run_fixed(params, block_deg=720, **kw)[0]
    c = run_fixed(params, block_deg=7, **kw)[0]
    for name, arr in a.arrays().items():
        np.testing.assert_array_equal(arr, getattr(b, name), err_msg=name)
        np.testing.assert_array_equal(arr, getattr(c, name), err_msg=name)


def test_firing_offset_and_late_command(params):
    """Cylinder 5 (offset 120): phi = theta - 120 mod 720; a command that arrives after its start is still
    delivered in full."""
    cyl = Cylinder(params, 5)
    init = cyl.initial_output()
    assert init.crank_angle_deg[0] == 600.0 and init.cycle[0] == 0
    om = 1180 * math.pi / 30
    man = (1.45e5, 320.0, AIR_Y)
    exh = (1.35e5, 750.0, AIR_Y)
    out = cyl.advance(BlockWindow(0, 0, 300), om, man, exh, [])
    assert out.crank_angle_deg[0] == 601.0 and out.crank_angle_deg[119] == 0.0
    assert out.cycle[118] == 0 and out.cycle[119] == 1
    # theta 300 -> phi 180: the injection of cycle 1 started at phi 158 (theta 278), already past
    cmd = InjectionCommand(5, 1, 158.0, 20.0, 1.2e-4, 7e6, 0.0, 1180.0)
    out2 = cyl.advance(BlockWindow(1, 300, 100), om, man, exh, [cmd])
    assert out2.fuel_injected_kg.sum() == pytest.approx(1.2e-4, rel=1e-12)
    out3 = cyl.advance(BlockWindow(2, 400, 100), om, man, exh, [cmd])   # re-sent: not injected twice
    assert out3.fuel_injected_kg.sum() == 0.0
    with pytest.raises(ValueError):
        cyl.advance(BlockWindow(3, 999, 10), om, man, exh, [])


def test_burning_only_in_the_closed_cycle(fired, params):
    phi = fired.crank_angle_deg
    g = params.geometry
    open_part = (phi > g.evo_deg) | (phi <= g.ivc_deg)   # samples close the degree ending at phi
    burned = fired.main_fuel_burned_kg + fired.pre_fuel_burned_kg
    assert burned[open_part].sum() == 0.0
    assert burned[~open_part].sum() > 0.0


def test_recovers_from_a_rich_start(params):
    """Cylinder 4 starts mid-compression (phi = 120) with a small charge and receives full-load fuel: the
    first cycle is rich, but the unburned fuel must not choke the breathing of the following cycles."""
    cyl = Cylinder(params, 4)
    om = 1250 * math.pi / 30
    man = (1.9e5, 335.0, AIR_Y)
    exh = (1.7e5, 850.0, np.array([0.15, 0.75, 0.06, 0.04]))
    outs = []
    th = 0
    for k in range(5 * 16):
        cmds = [InjectionCommand(4, c, 158.0, 20.0, 205e-6, 8e6, 0.0, 1250.0) for c in range(0, 6)]
        outs.append(cyl.advance(BlockWindow(k, th, 45), om, man, exh, cmds))
        th += 45
    from cylinder_standalone import concat_outputs
    rec = concat_outputs(outs)
    for c in (3, 4):
        m = rec.cycle == c
        assert rec.intake_mass_kg[m].sum() > 4.5e-3          # ~5.2 g of air at 1.9 bar
        burned = rec.main_fuel_burned_kg[m].sum() + rec.pre_fuel_burned_kg[m].sum()
        assert burned == pytest.approx(205e-6, rel=0.02)
        assert rec.main_p_pa[m].max() > 100e5


@pytest.mark.validation
def test_combustion_substeps_are_converged(fired, params):
    """The configured sub-steps while burning (``cylinder.min_substeps_combustion``) resolve the combustion:
    a 4x finer integration changes the cycle's work, peak pressure and prechamber burn share by little.
    With 2 sub-steps the fuel carried through the throat burned in bursts that reversed the throat flow every
    other degree (here: work +1.2 %, pmax 107 instead of 93 bar, a saw-tooth pressure trace)."""
    st = params.settings
    fine = dataclasses.replace(params, settings=dataclasses.replace(
        st, min_substeps_combustion=4 * st.min_substeps_combustion))
    ref = run_fixed(fine, n_cycles=3, **NOMINAL, block_deg=90)[0]
    v = params.geometry.swept_volume_m3
    a, b = cycle_summary(fired, *LAST, v), cycle_summary(ref, *LAST, v)
    # docs/validation.md: work within 0.02 % (measured 0.012 %), throat flow within 3 % (measured 2.3 %);
    # pmax measured 0.07 %, prechamber burn share 0.017 points
    assert a["work_j"] == pytest.approx(b["work_j"], rel=2e-4)
    assert a["pmax_main_bar"] == pytest.approx(b["pmax_main_bar"], rel=2e-3)
    assert a["pre_burn_share"] == pytest.approx(b["pre_burn_share"], abs=5e-4)
    # and the throat flow while the main chamber burns follows the fine solution degree by degree
    sl = slice(LAST[0] + 1, LAST[1] + 1)
    burning = ref.main_fuel_burned_kg[sl] > 0.01 * ref.main_fuel_burned_kg[sl].max()
    thr_a = fired.throat_mass_kg[sl].sum(axis=1)[burning]
    thr_b = ref.throat_mass_kg[sl].sum(axis=1)[burning]
    assert np.abs(thr_a - thr_b).max() < 0.03 * np.abs(thr_b).max()


LIGHT = dict(speed_rpm=1180.0, intake=(1.07e5, 315.0, None), exhaust=(1.08e5, 650.0, None),
             fuel_mass_kg=85e-6, start_deg=158.0, duration_deg=14.0, mean_dp_pa=5e6)   # ~40 % load


@pytest.mark.validation
def test_overlap_substeps_are_converged(params):
    """In the valve overlap at light load (the main chamber small, both valves open, the manifolds 10 mbar
    apart) the configured sub-steps (``cylinder.overlap_limiter_allowance``) give the through-flow and the
    pressure trace of at least 4 sub-steps per degree everywhere: the flux limiter, which acts only above the
    stability factor, does not throttle the flows there. With the allowance at 4 (until 2026-12-25): 4.1 %
    more intake flow and a saw-tooth of 20 mbar in the cylinder pressure."""
    st = params.settings
    fine = dataclasses.replace(params, settings=dataclasses.replace(st, min_substeps_per_deg=4))
    got, ref = (run_fixed(p, n_cycles=3, **LIGHT, block_deg=90)[0] for p in (params, fine))
    sl = slice(LAST[0] + 1, LAST[1] + 1)
    for flow in ("intake_mass_kg", "exhaust_mass_kg"):
        assert getattr(got, flow)[sl].sum() == pytest.approx(getattr(ref, flow)[sl].sum(), rel=5e-4), flow
    phi = got.crank_angle_deg[sl] % 720.0
    overlap = (phi >= params.geometry.ivo_deg) & (phi <= params.geometry.evc_deg)
    p, p_ref = got.main_p_pa[sl][overlap], ref.main_p_pa[sl][overlap]
    assert np.abs(p - p_ref).max() < 100.0                         # Pa: 1 mbar
    assert np.abs(np.diff(p, 2)).max() < 2.0 * np.abs(np.diff(p_ref, 2)).max() + 10.0
