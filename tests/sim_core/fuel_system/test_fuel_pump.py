import math

import numpy as np
import pytest
from component_params import section
from hypothesis import given, settings
from hypothesis import strategies as st

from sim_core.fuel_system.fuel_pump import FuelPump, FuelPumpParams, cycle_index, injected_mass, injection_rate
from sim_core.fuel_system.governor import GovernorParams
from sim_core.records import FIRING_ORDER, BlockWindow, cylinder_offset_deg

FP = section("fuel_pump", FuelPumpParams)
GP = section("governor", GovernorParams)
W_RATED = 1500.0 * math.pi / 30.0


def make(block_deg=1, rack=None, speed=W_RATED):
    return FuelPump(FP, GP, block_deg=block_deg, initial_speed_rad_s=speed, rack_mm=rack)


def test_delivery_map_in_closed_form():
    """The delivery map of MODEL.md 5 as config/engine.yaml documents it: linear in the effective rack stroke
    (zero at zero_delivery_rack_mm, the rated delivery at the full-load stop and rated speed) times the speed
    factor 1 + a1 d + a2 d^2, d = N/1500 - 1, which the comments give as 0.9955 at 1250 rpm and 0.936 at 1000
    (a2 = -0.99 from issue 11's multi-point fit)."""
    pump = make()
    z0, zfl = FP.zero_delivery_rack_mm, GP.full_load_stop_mm
    rated = FP.rated_delivery_kg
    assert pump.delivery_kg(zfl, 1500.0) == pytest.approx(rated, rel=1e-12)
    assert pump.delivery_kg(zfl, 1250.0) / rated == pytest.approx(0.9955, abs=5e-4)
    assert pump.delivery_kg(zfl, 1000.0) / rated == pytest.approx(0.936, abs=5e-4)
    for z in (z0 + 0.25 * (zfl - z0), 0.5 * (z0 + zfl), 9.0):
        for n in (1000.0, 1180.0, 1250.0, 1500.0):
            d = n / 1500.0 - 1.0
            expected = rated * (z - z0) / (zfl - z0) * (1.0 - 0.138 * d - 0.99 * d * d)
            assert pump.delivery_kg(z, n) == pytest.approx(expected, rel=1e-12), (z, n)
    assert pump.delivery_kg(z0, 1200.0) == 0.0 and pump.delivery_kg(z0 - 1.0, 1200.0) == 0.0


@given(z1=st.floats(0.0, 12.0), z2=st.floats(0.0, 12.0), n=st.floats(900.0, 1600.0))
@settings(max_examples=200, deadline=None)
def test_delivery_monotone_in_rack(z1, z2, n):
    pump = make()
    lo, hi = sorted((z1, z2))
    assert pump.delivery_kg(lo, n) <= pump.delivery_kg(hi, n)


def test_no_injection_below_zero_delivery_rack():
    pump = make()
    c = pump.command(3, 1, FP.zero_delivery_rack_mm - 0.1, 1200.0)
    assert c.mass_kg == 0.0 and c.duration_deg == 0.0
    assert injection_rate(c, np.arange(0, 720.0)).sum() == 0.0


def test_governor_never_passes_full_load_stop():
    pump = make(rack=GP.full_load_stop_mm)
    pump.set_speed_lever(1.0)           # demands far more fuel than the stop allows at 1000 rpm
    out = pump.advance(BlockWindow(0, 0, 720), np.full(720, 1000 * math.pi / 30))
    assert out.rack_mm.max() == GP.full_load_stop_mm
    assert pump.delivery_kg(out.rack_mm.max(), 1500.0) <= FP.rated_delivery_kg


def test_dynamic_timing_duration_and_dp_from_the_line_data():
    pump = make()
    n = 1180.0
    c = pump.command(1, 1, 9.0, n)
    vcomp = FP.line_volume_m3 * (FP.opening_pressure_pa - FP.residual_pressure_pa) / FP.fuel_bulk_modulus_pa
    q = math.pi / 4 * FP.plunger_diameter_m ** 2 * FP.plunger_lift_per_deg_mm * 1e-3
    pipe_deg = FP.pipe_length_m / FP.fuel_sound_speed_m_s * n * 6.0
    assert c.start_deg == pytest.approx(154.0 + vcomp / q + pipe_deg, rel=1e-12)
    assert c.duration_deg == pytest.approx(c.mass_kg / FP.fuel_density_kg_m3 / q + FP.needle_closing_deg)
    assert c.start_deg > FP.static_timing_deg
    # the pipe delay is fixed in time, so it grows in degrees with speed; dp grows with speed
    c2 = pump.command(1, 1, 9.0, 1500.0)
    assert c2.start_deg > c.start_deg and c2.mean_dp_pa > c.mean_dp_pa >= FP.min_mean_dp_pa


def test_injection_rate_is_a_half_sine_that_integrates_to_the_mass():
    pump = make()
    c = pump.command(2, 4, 12.0, 1500.0)
    phi = np.linspace(c.start_deg - 5, c.start_deg + c.duration_deg + 5, 200001)
    r = injection_rate(c, phi)
    assert np.trapezoid(r, phi) == pytest.approx(c.mass_kg, rel=1e-8)
    assert r.max() == pytest.approx(c.mass_kg * math.pi / (2 * c.duration_deg), rel=1e-6)
    assert injection_rate(c, c.start_deg - 0.5) == 0.0
    degs = np.arange(0.0, 721.0)
    inc = np.diff(injected_mass(c, degs))
    assert inc.sum() == pytest.approx(c.mass_kg, rel=1e-14) and inc.min() >= 0.0


@pytest.mark.parametrize("K", [1, 7, 60, 120, 720])
def test_commands_issued_one_block_ahead(K):
    pump = make(block_deg=K)
    rng = np.random.default_rng(1)
    issued = {-1: pump.initial_output()}
    racks = {-1: pump.governor.z}
    n_blocks = 3 * 720 // K + 1
    for k in range(n_blocks):
        speeds = W_RATED * (1.0 + 0.02 * rng.standard_normal(K))
        out = pump.advance(BlockWindow(k, k * K, K), speeds)
        issued[k] = out
        racks[k] = out.rack_mm[-1]
        for c in out.commands:
            assert c.speed_rpm == pytest.approx(speeds[-1] * 30 / math.pi, rel=1e-12)
    seen = set()
    for k, out in issued.items():
        for c in out.commands:
            theta = (c.cycle - 1) * 720 + cylinder_offset_deg(c.cylinder) + FP.static_timing_deg
            assert (k + 1) * K < theta <= (k + 2) * K, (k, c)
            assert c.rack_mm == racks[k]
            assert cycle_index(c.cylinder, theta) == c.cycle
            assert (c.cylinder, c.cycle) not in seen
            seen.add((c.cylinder, c.cycle))
    # every static timing up to the horizon got exactly one command
    horizon = (n_blocks + 1) * K
    expected = {(cy, cycle_index(cy, th)) for cy in FIRING_ORDER
                for th in np.arange(cylinder_offset_deg(cy) + 154.0 - 720.0, horizon + 1, 720.0) if 0 < th <= horizon}
    assert seen == expected


def test_cycle_index_convention():
    assert cycle_index(1, 0.0) == 1 and cycle_index(1, 719.0) == 1 and cycle_index(1, 720.0) == 2
    assert cycle_index(4, 34.0) == 0 and cycle_index(4, 600.0) == 1


def test_one_row_input_is_held_over_the_block_and_bad_speed_is_named():
    pump = make(block_deg=10, rack=8.0)
    out = pump.advance(BlockWindow(0, 0, 10), np.array([W_RATED]))
    assert out.rack_mm.shape == (10,)
    with pytest.raises(ValueError, match="speed_rad_s"):
        pump.advance(BlockWindow(1, 10, 10), np.full(10, np.nan))


def test_deterministic():
    outs = []
    for _ in range(2):
        pump = make(block_deg=5, rack=6.0)
        pump.set_speed_lever(0.7)
        rr = [pump.advance(BlockWindow(k, 5 * k, 5), np.full(5, 130.0 + k * 0.01)).rack_mm for k in range(300)]
        outs.append(np.concatenate(rr))
    assert np.array_equal(outs[0], outs[1])


def test_cylinder_kernel_shape_matches_the_pump_reference():
    from sim_core.fuel_system.injection_shape import injected_fraction
    c = make().command(5, 2, 10.0, 1250.0)
    for phi in np.linspace(c.start_deg - 3, c.start_deg + c.duration_deg + 3, 301):
        assert injected_fraction(phi - c.start_deg, c.duration_deg) * c.mass_kg == pytest.approx(
            injected_mass(c, phi), rel=1e-13, abs=1e-20)


def test_commands_in_firing_order_of_their_static_timing():
    pump = make(block_deg=720)
    out = pump.advance(BlockWindow(0, 0, 720), np.full(720, W_RATED))
    thetas = [(c.cycle - 1) * 720 + cylinder_offset_deg(c.cylinder) + 154.0 for c in out.commands]
    assert thetas == sorted(thetas) and len(thetas) == 6
