"""Closed checks of the injection line (fuel_pump.model: moc): pipe waves, mass, needle, retraction, map."""
import dataclasses
import math

import numpy as np
import pytest
from component_params import section

from sim_core.fuel_system import fuel_line as fl
from sim_core.fuel_system import fuel_properties as fp
from sim_core.fuel_system.fuel_pump import FuelPump, FuelPumpParams
from sim_core.fuel_system.governor import GovernorParams
from sim_core.fuel_system.hp_pipe_moc import cell_pressures, pipe_step
from sim_core.fuel_system.line_params import FuelLine, FuelLineParams

LINE = section("fuel_line", FuelLineParams)


def test_equation_of_state_round_trip_and_sound_speed():
    F = LINE.fuel_vector()
    for p in (1e5, 1e7, 5e7, 1.2e8):
        assert fp.pressure(F, fp.density(F, p)) == pytest.approx(p, rel=1e-10)
        # dρ/dp = ρ/K (tangent bulk modulus), numerically
        h = 1e3
        drho = (fp.density(F, p + h) - fp.density(F, p - h)) / (2 * h)
        assert drho == pytest.approx(fp.density(F, p) / fp.bulk_modulus(F, p), rel=1e-6)
    a0 = math.sqrt(LINE.fuel_bulk_modulus_pa / LINE.fuel_density_kg_m3)
    assert fp.sound_speed(F, 0.0) == pytest.approx(a0, rel=1e-5)       # (p clamped at p_vap = 10 mbar)
    assert fp.sound_speed(F, 1e8) > fp.sound_speed(F, 1e7) > a0      # rises with pressure
    assert fp.pressure(F, 0.5 * LINE.fuel_density_kg_m3) == LINE.fuel_vapour_pressure_pa   # no tension


def _pipe(n=40, length=0.6, d=0.002, p0=2.0e7, u0=2.0, nu=1e-12):
    F = dataclasses.replace(LINE, fuel_viscosity_m2_s=nu, fuel_viscosity_pressure_coeff_per_pa=0.0).fuel_vector()
    area = math.pi / 4 * d * d
    dx = length / n
    rho0 = fp.density(F, p0)
    m = np.full(n, rho0 * area * dx)
    q = m * u0
    return F, m, q, area, dx, rho0


def test_joukowsky_rise_and_travel_time_of_a_suddenly_closed_end():
    """Flow u0 from a reservoir into a pipe whose far end closes at t = 0: the pressure behind the wave rises
    by ρ a u0 (Joukowsky); the wave runs to the reservoir, reflects as a relief wave and is back at the closed
    end after 2 L/a (the travel time L/a is half of that)."""
    n, length, p0, u0 = 40, 0.6, 2.0e7, 2.0
    F, m, q, area, dx, rho0 = _pipe(n, length, p0=p0, u0=u0)
    a = fp.sound_speed(F, p0)
    rise_expected = rho0 * a * u0
    dt = 0.9 * dx / fp.sound_speed(F, p0 + 2 * rise_expected)
    p, u, b = np.zeros(n), np.zeros(n), np.zeros(n)
    fm, fq = np.zeros(n + 1), np.zeros(n + 1)
    t, t_back, plateau = 0.0, None, []
    while t < 2.5 * length / a:
        cell_pressures(F, m, q, area * dx, p, u, b)
        if 0.5 * length / a < t < 1.5 * length / a:           # closed end, before the relief wave is back
            plateau.append(p[n - 1])
        if t > length / a and t_back is None and p[n - 1] < p0 + 0.5 * rise_expected:
            t_back = t
        pipe_step(F, m, q, p, u, b, fm, fq, area, 0.002, dx, dt, p0, 0.0, 0.0, 0.0, True)
        t += dt
    rise = np.mean(plateau) - p0
    travel = 0.5 * t_back
    print(f"Joukowsky: rise {rise / 1e5:.3f} bar, rho a u0 {rise_expected / 1e5:.3f} bar "
          f"({100 * (rise / rise_expected - 1):+.3f} %); travel {travel * 1e3:.4f} ms, "
          f"L/a {length / a * 1e3:.4f} ms, grid step dx/a {dx / a * 1e3:.4f} ms")
    assert rise == pytest.approx(rise_expected, rel=0.02)
    assert abs(travel - length / a) <= dx / a


def test_mass_conserved_per_injection():
    """Pump chamber + delivery chamber + pipe + nozzle + sac + spilled + injected is constant to round-off."""
    for rack, rpm in ((12.0, 1500.0), (8.0, 1250.0), (5.0, 1000.0)):
        line = FuelLine(LINE)
        for _ in range(3):
            m0 = line.mass()
            inj = line.cycle(rack, rpm, 6.0e6)
            rel = abs(line.mass() - m0) / m0
            assert inj.mass_kg > 0.0
            assert rel < 1e-9, (rack, rpm, rel)
            assert abs(line.mass() - m0) / inj.mass_kg < 1e-9
            assert inj.rate_kg_per_deg.sum() == pytest.approx(inj.mass_kg, rel=1e-12)


def _line_at(p_line, y=0.0, x=0.0):
    """A line at rest at p_line (pump chamber at the gallery), valve at lift y, needle at x."""
    s = dataclasses.replace(LINE, initial_pressure_pa=p_line).initial_state()
    s[fl.LS_Y] = y
    s[fl.LS_X] = x
    return s


def test_no_injection_below_the_nozzle_opening_pressure():
    LP = LINE.packed()
    wk = fl.workspace(LINE.pipe_cells)
    p_op = LINE.opening_pressure_pa
    for frac, opens in ((0.98, False), (1.02, True)):
        s = _line_at(frac * p_op)
        s[fl.LS_MSAC] = fp.density(LP, fp_atm := 1.01325e5) * LINE.sac_volume_m3
        out = 0.0
        for _ in range(2000):                    # 2000 steps of 10 µs, plunger at rest, port open
            out += fl.line_step(LP, s, wk, 0.0, 1e-5, fp_atm, False)
        assert (out > 0.0) == opens, (frac, out)
        assert (s[fl.LS_X] > 0.0 or s[fl.LS_CPEAK] > 0.0) if opens else s[fl.LS_X] == 0.0


def test_every_injection_starts_at_or_above_the_opening_pressure():
    """Through a pump stroke against atmospheric back pressure the needle lifts only in a step that starts
    with p_ch ≥ p_op, and nothing is injected before it lifts."""
    from sim_core.fuel_system.pump_chamber import plunger_lift
    LP = LINE.packed()
    wk = fl.workspace(LINE.pipe_cells)
    s = LINE.initial_state()
    s[fl.LS_RACK] = 10.0
    omega = 1250.0 * math.pi / 30.0
    nstep = 8
    dt = math.pi / 180.0 / omega / nstep
    lifted = False
    for k in range(130 * nstep, 230 * nstep):
        h, _ = plunger_lift(k / nstep, LINE.cam_rise_start_deg, LINE.cam_rise_deg, LINE.cam_lift_m)
        v_ch = LINE.nozzle_chamber_volume_m3 + (LP[fl.LP_AG] - LP[fl.LP_AS]) * s[fl.LS_X]
        p_ch = fp.pressure(LP, s[fl.LS_MCH] / v_ch)
        closed = s[fl.LS_X] == 0.0
        out = fl.line_step(LP, s, wk, h, dt, 1.01325e5, False)
        if closed and not lifted:
            assert out == 0.0
            if s[fl.LS_X] > 0.0:
                assert p_ch >= LINE.opening_pressure_pa
                lifted = True
    assert lifted


def test_delivery_valve_retraction_lowers_the_residual_pressure_by_its_volume_share():
    LP = LINE.packed()
    wk = fl.workspace(LINE.pipe_cells)
    p_line = 8.0e6
    y_r = LINE.valve_retraction_lift_m
    s = _line_at(p_line, y=y_r)
    # the valve sits at the collar's sealing edge with the delivery chamber at that lift
    s[fl.LS_MDC] = fp.density(LP, p_line) * (LINE.delivery_chamber_volume_m3 - LP[fl.LP_AV] * y_r)
    v_line = (LINE.delivery_chamber_volume_m3 + LINE.nozzle_chamber_volume_m3
              + math.pi / 4 * LINE.pipe_inner_diameter_m ** 2 * LINE.pipe_length_m)
    dv = LP[fl.LP_AV] * y_r
    expected = fp.bulk_modulus(LP, p_line) * dv / (v_line - dv)
    ps, dt = [], 1e-5
    for i in range(4000):
        fl.line_step(LP, s, wk, 0.0, dt, 1.01325e5, False)
        if i >= 1000:
            ps.append(fp.pressure(LP, s[fl.LS_MCH] / LINE.nozzle_chamber_volume_m3))
    assert s[fl.LS_Y] == 0.0
    drop = p_line - np.mean(ps)
    print(f"retraction: drop {drop / 1e5:.2f} bar, K dV/V {expected / 1e5:.2f} bar")
    assert drop == pytest.approx(expected, rel=0.03)


def test_the_stand_alone_line_brackets_the_maps_full_load_fuel_between_the_engines_back_pressures():
    """The helix's zero is fitted in the engine (test_plant_moc: the full-load fuel is the map's at 1250 and
    1500 rpm), where the prechamber pressure rises from ~18 to ~117 bar over an injection at full load
    (injection-weighted mean 56.5 bar at 1250 rpm, 2026-12-25). Stand-alone, against a constant back pressure,
    the line's delivery at the full-load stop falls as the back pressure rises, and the map's fuel lies
    between what it delivers against 60 and against 120 bar. (Until 2026-12-25 this test asked the
    stand-alone line at 60 bar for the map's fuel within 3 %: the first step of the calibration, whose zero
    the engine has since moved by -0.46 mm, docs/validation.md.)"""
    pump = FuelPump(section("fuel_pump", FuelPumpParams), section("governor", GovernorParams))
    for rpm in (1250.0, 1500.0):
        masses = []
        for pb in (6.0e6, 9.0e6, 12.0e6):
            line = FuelLine(LINE)
            for _ in range(4):
                inj = line.cycle(12.0, rpm, pb)
            assert inj.start_deg >= 150.0 and inj.duration_deg > 10.0
            masses.append(inj.mass_kg)
        assert masses[0] > masses[1] > masses[2], (rpm, masses)
        assert masses[2] < pump.delivery_kg(12.0, rpm) < masses[0], rpm
