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


@pytest.mark.parametrize("dp0, x, dp_lin", [(5e5, 1e-9, 1e4), (5e5, 1e-4, 1e4), (-3e7, 5e-5, 1e4), (2e4, 3e-5, 1e4),
                                            (8e3, 1e-3, 1e4), (-1.5e4, 2e-4, 1e4), (2e7, 10.0, 1e4)])
def test_the_orifice_flow_is_the_backward_euler_solution_and_keeps_its_sign(dp0, x, dp_lin):
    """ṁ from Δp₀ over dt through C_d A between compliances c_a + c_b (x = dt (c_a + c_b), here dt = 1):
    the end-of-step difference Δp₁ = Δp₀ − x ṁ satisfies ṁ = orifice_flow(Δp₁), in both laws (linear below
    dp_lin, square root above), and lies between 0 and Δp₀ however stiff the link."""
    cda, rho = 2e-6, 830.0
    f = fp.implicit_orifice_flow(cda, 1e7 + dp0, 1e7, rho, rho, dp_lin, 1.0, x, 0.0)
    dp1 = dp0 - x * f
    f_end, _ = fp.orifice_flow(cda, 1e7 + dp1, 1e7, rho, rho, dp_lin)
    assert f == pytest.approx(f_end, rel=1e-9, abs=1e-18)
    assert 0.0 <= dp1 / dp0 < 1.0


@pytest.mark.parametrize("rpm, rack", [(1250.0, 12.0), (1500.0, 8.0), (1000.0, 5.0)])
def test_with_the_port_open_the_pump_chamber_holds_the_quasi_steady_port_drop_and_the_valve_seats(rpm, rack):
    """While the plunger rises with its port wide open (≥ 10 mm², before closure and after the spill) the pump
    chamber is at the gallery pressure plus the port's quasi-steady drop, Δp = (ρ A_pl ḣ / C_d A)² / (2ρ)
    (a chamber of ≈ 1 cm³ behind a port of mm² settles in µs). The delivery valve is back on its seat when the
    window ends, so the frozen part of the cycle holds a sealed line. Until 2026-12-25 the tangent-linearised
    port flux left the chamber at the vapour pressure, and the compression of each step (~20 bar before the
    port relieved it) held the valve 0.3-0.5 mm open for ~70 °CA after the injection."""
    from sim_core.fuel_system.pump_chamber import plunger_lift
    line = FuelLine(LINE)
    for _ in range(4):
        inj = line.cycle(rack, rpm, 6.0e6)
    s = line.state
    LP = LINE.packed()
    rho = fp.density(LP, LINE.gallery_pressure_pa)
    omega_deg = rpm * 6.0
    checked = 0
    y = inj.valve_lift_m
    for j in range(1, len(inj.phi_deg)):
        phi, area, p = inj.phi_deg[j] + 1.0, inj.port_area_m2[j], inj.pump_p_pa[j]
        dh = plunger_lift(phi, LINE.cam_rise_start_deg, LINE.cam_rise_deg, LINE.cam_lift_m)[1]
        if area >= 1e-5 and dh > 0.0 and y[j] == y[j - 1] == 0.0:     # (the valve's own seating pumps too)
            q = LP[fl.LP_APL] * dh * omega_deg
            expected = LINE.gallery_pressure_pa + (rho * q / (LINE.port_cd * area)) ** 2 / (2.0 * rho)
            assert p == pytest.approx(expected, rel=0.05), (phi, p, expected)
            checked += 1
    assert checked >= 10
    assert s[fl.LS_Y] == 0.0 and s[fl.LS_X] == 0.0


def test_the_settled_line_repeats_at_a_low_rack_and_does_not_depend_on_the_window_end():
    """Between injections the sealed line settles at one pressure holding its mass (waves in a 2 mm bore damp
    in ~10 ms, the frozen part lasts ≥ 40 ms): so the next injection does not depend on where the window
    ends, and at a rack whose port never closes fully the line repeats cycle after cycle. With the waves
    frozen mid-flight (before 2026-12-25; 1180 rpm, 40 bar) the delivery moved by +0.45 % at 12 mm and
    −2.8 % at 3.19 mm between window ends of 250° and 400°, and scattered from cycle to cycle by ±0.1 % at
    12 mm and ±1 % at 3.2-3.6 mm."""
    masses = {}
    for end in (250.0, 400.0):
        line = FuelLine(dataclasses.replace(LINE, window_end_deg=end))
        masses[end] = [line.cycle(12.0, 1250.0, 6.0e6).mass_kg for _ in range(4)][-1]
    assert masses[250.0] == pytest.approx(masses[400.0], rel=1e-12)
    for rack in (LINE.zero_delivery_rack_mm - 0.3, LINE.zero_delivery_rack_mm + 0.15):
        line = FuelLine(LINE)
        ms = [line.cycle(rack, 1180.0, 4.0e6).mass_kg for _ in range(30)]
        assert ms[-1] > 0.0
        assert max(ms[25:]) - min(ms[25:]) <= 1e-9 * ms[-1], (rack, ms)


def test_a_secondary_needle_lift_adds_its_mass_but_not_its_time():
    """Against 90 bar the wave reflected after the needle has closed lifts it again (a secondary injection, a
    known fault of pump-line-nozzle systems). The injection's mass includes that fuel; its duration and mean
    Δp are the main injection's, up to the first closing (the spray's SMD is set then)."""
    line = FuelLine(LINE)
    for _ in range(3):
        inj = line.cycle(12.0, 1250.0, 9.0e6)
    idx = np.nonzero(inj.rate_kg_per_deg > 0.0)[0]
    gap = np.nonzero(np.diff(idx) > 1)[0]
    assert len(gap) >= 1
    main_end = inj.phi_deg[idx[gap[0]]] + 1.0
    secondary = inj.rate_kg_per_deg[idx[gap[0] + 1]:].sum()
    assert secondary > 0.0
    assert inj.start_deg + inj.duration_deg <= main_end
    assert inj.start_deg + inj.duration_deg > main_end - 1.0
    assert inj.rate_kg_per_deg.sum() == pytest.approx(inj.mass_kg, rel=1e-12)


def test_the_needle_opens_a_wave_transit_after_the_start_of_delivery_and_delivery_leads_port_closure():
    """The dynamic timing = the start of delivery (first flow past the delivery valve) + the wave's transit
    L/a + the needle's opening. No injection can start sooner after delivery than L/a at the line's highest
    sound speed (the peak pressure's). The start of delivery itself leads the geometric port closure (the
    static timing), by more at higher speed: the throttled ports raise the chamber's pressure as ḣ²
    (docs/validation.md: that lead is why the lag to the static timing is about half the pipe delay)."""
    static = section("fuel_pump", FuelPumpParams).static_timing_deg     # the cam puts port closure there
    leads = []
    for rpm in (1000.0, 1250.0, 1500.0):
        line = FuelLine(LINE)
        for _ in range(4):
            inj = line.cycle(12.0, rpm, 6.0e6)
        transit_deg = LINE.pipe_length_m / fp.sound_speed(LINE.fuel_vector(), inj.peak_pressure_pa) * 6.0 * rpm
        print(f"{rpm:.0f} rpm: delivery {inj.delivery_start_deg:.2f}, needle {inj.start_deg:.2f}, "
              f"transit {transit_deg:.2f} degCA")
        assert inj.start_deg - inj.delivery_start_deg >= transit_deg, rpm
        leads.append(static - inj.delivery_start_deg)
    assert 0.0 < leads[0] < leads[1] < leads[2], leads
