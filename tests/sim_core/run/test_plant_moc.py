"""The plant with the injection line (fuel_pump.model: moc): what the lines inject is what the cylinders
receive, mass closes, every cylinder logs its injections, and a run is deterministic."""
import math

import numpy as np
import pytest

from sim_core.config import CONFIG_DIR
from sim_core.fuel_system import fuel_line as fl
from sim_core.run.plant import RPM_PER_RAD_S
from sim_core.run.scenario_config import load_scenario
from sim_core.run.scenarios import build_plant, run_scenario

STEADY = CONFIG_DIR / "scenarios" / "steady.yaml"


def _run(K=60, cycles=3, rpm=1250.0):
    ls = load_scenario(STEADY, [f"speed_rpm={rpm}", "load_pct=75", f"block_deg={K}", "record_cycles=1",
                                "fuel_pump.model=moc"])
    plant = build_plant(ls.engine, ls.scenario)
    plant.c.dyno.hold_speed(rpm / RPM_PER_RAD_S)
    injected = np.zeros(6)
    for _ in range(cycles * 720 // K):
        b = plant.step()
        injected += [float(c.fuel_injected_kg.sum()) for c in b.cylinders]
    return plant, injected


@pytest.fixture(scope="module")
def moc_run():
    return _run()


def test_cylinders_receive_what_their_lines_inject_and_mass_closes(moc_run):
    plant, injected = moc_run
    for i, cyl in enumerate(plant.c.cylinders):
        line_injected = cyl._ls[fl.LS_INJ]
        assert injected[i] > 0.0
        assert injected[i] == pytest.approx(line_injected, rel=1e-12)
        assert len(cyl.injection_log) >= 2
        last = cyl.injection_log[-1]
        assert last["mass_kg"] > 0.0 and 150.0 < last["start_deg"] < 165.0 and last["duration_deg"] > 5.0
        assert last["mean_dp_pa"] > 3e6 and last["peak_pressure_pa"] > last["mean_dp_pa"]
    for c in plant.cycles:
        assert abs(c["mass_closure_rel"]) < 1e-13, c
        assert all(math.isfinite(c[f"injection_mg_c{i}"]) for i in range(1, 7))


def test_the_spray_takes_the_prechamber_density_at_the_needles_first_lift(moc_run):
    """Hiroyasu's SMD (MODEL.md 5) uses the gas density at the start of injection: the needle's first lift,
    not the sac's 4e-4 mg dribble when the line's window opens at 135 deg, where the prechamber gas is half
    as dense (it took that density until 2026-12-25, which raised the line's K1 by ~19 %)."""
    plant, _ = moc_run
    blocks = plant.recorded_blocks()
    for i, cyl in enumerate(plant.c.cylinders):
        recs = [b.cylinders[i] for b in blocks]
        phi = np.concatenate([r.crank_angle_deg for r in recs]) % 720.0
        rho = (np.concatenate([r.pre_mass_kg.sum(axis=1) for r in recs])
               / np.concatenate([r.pre_v_m3 for r in recs]))
        start = cyl.injection_log[-1]["start_deg"]
        at_lift = rho[np.flatnonzero(phi == math.floor(start))]     # state at the start of that degree
        at_window = rho[np.flatnonzero(phi == 135.0)]
        assert len(at_lift) == 1 and len(at_window) == 1
        assert cyl._ls[fl.LS_RHOG] == pytest.approx(float(at_lift[0]), rel=1e-12)
        assert cyl._ls[fl.LS_RHOG] > 1.5 * float(at_window[0])


def test_moc_run_is_bit_identical_when_repeated(moc_run):
    plant, injected = moc_run
    plant2, injected2 = _run()
    assert np.array_equal(injected, injected2)
    assert [c["torque_nm"] for c in plant.cycles] == [c["torque_nm"] for c in plant2.cycles]


@pytest.fixture(scope="module")
def moc_full_load():
    return {rpm: run_scenario(load_scenario(STEADY, [f"speed_rpm={rpm}", "load_pct=100", "fuel_pump.model=moc"]))
            for rpm in (1250, 1500)}


@pytest.mark.calibration
def test_table1_and_the_maps_full_load_fuel_with_the_injection_line(moc_full_load):
    """Issue 16: with the line, Table 1 stays met (1520 +- 45 N m at 1250 rpm, 236 +- 7 kW at 1500 rpm) and the
    full-load fuel per stroke matches the delivery map's within 3 % where the map was fitted. Calibration:
    fuel_line.zero_delivery_rack_mm was moved to the map's full-load fuel at these two speeds (docs/validation.md:
    191.36 / 188.63 mg against the map's 189.05 / 189.90 mg; 1522.8 N m, 239.7 kW since the spray's gas density is
    taken at the needle's first lift (2026-12-25, later); 1522.6 N m, 239.5 kW after the line's numerics were mended and
    its two ports replaced the lumped one, 2026-12-25). Nothing checked it before 2026-12-25:
    from the merge of issue 11's engine on, the line delivered 180 mg (1423 N m) while the docs said met."""
    r1250, r1500 = moc_full_load[1250], moc_full_load[1500]
    assert r1250.converged and r1500.converged
    assert r1250.last["torque_nm"] == pytest.approx(1520, abs=45)
    assert r1500.last["power_kw"] == pytest.approx(236, abs=7)
    pump = build_plant(r1250.loaded.engine, r1250.loaded.scenario).c.pump
    stop = r1250.loaded.engine.governor.full_load_stop_mm
    for rpm, r in moc_full_load.items():
        assert r.last["fuel_mg_per_cyl"] == pytest.approx(pump.delivery_kg(stop, rpm) * 1e6, rel=0.03)
    assert r1250.last["torque_nm"] == pytest.approx(1522.8, abs=1.0)
    assert r1500.last["power_kw"] == pytest.approx(239.7, abs=0.2)


@pytest.mark.validation
def test_the_load_ramps_low_load_start_converges_with_the_injection_line():
    """The load ramp starts at 1180 rpm and 10 % load, where the rack (~3.4 mm) is 0.8 mm above the helix's
    zero: the effective stroke (16 mg) is less than half of the fuel (37.6 mg), the rest comes through the
    throttled port closure and spill. Until 2026-12-25 that steady state did not converge in 200 cycles with
    moc (residual ~0.01, each cylinder's fuel scattering by ~1 % from cycle to cycle): the waves of the pipe
    were frozen mid-flight between injections and the delivery valve was held off its seat. It converges
    now, with every cylinder at one fuel."""
    r = run_scenario(load_scenario(CONFIG_DIR / "scenarios" / "load_ramp.yaml",
                                   ["fuel_pump.model=moc", "transient_cycles=1"]))
    assert r.converged, r.steady_residual
    assert r.steady_cycles < 100
    fuel = [r.steady[f"injection_mg_c{i}"] for i in range(1, 7)]
    assert max(fuel) - min(fuel) < 1e-3 * max(fuel), fuel
