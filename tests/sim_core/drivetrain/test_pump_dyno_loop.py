"""Closed speed loop of the real pump + governor + dyno with a toy engine (torque proportional to the fuel of
the last six injections): the governor must hold the engine stably and settle after a brake load ramp."""
import math

import numpy as np
import pytest
from component_params import section

from sim_core.drivetrain.dyno import Dyno, DynoParams, LeverRamp
from sim_core.fuel_system.fuel_pump import FuelPump, FuelPumpParams
from sim_core.fuel_system.governor import GovernorParams
from sim_core.records import BlockWindow

FP = section("fuel_pump", FuelPumpParams)
GP = section("governor", GovernorParams)
DP = section("dyno", DynoParams)
RPM = math.pi / 30.0
T_PER_KG = 1600.0 / 205e-6     # toy engine: 1600 N m of gas torque at rated fuel ...
T_FRICTION = 200.0             # ... minus 200 N m of friction


def run_loop(K, cycles, ramp_to=None):
    w0 = 1180 * RPM
    pump = FuelPump(FP, GP, block_deg=K, initial_speed_rad_s=w0)
    dyno = Dyno(DP, w0)
    # steady start: 10 % load at 1180 rpm; the rack that gives that torque, held by the lever
    t_load = 0.1 * dyno.full_load_torque(w0)
    m = (t_load + T_FRICTION) / T_PER_KG
    z = FP.zero_delivery_rack_mm + m / pump.delivery_kg(GP.full_load_stop_mm, 1180.0) * \
        (GP.full_load_stop_mm - FP.zero_delivery_rack_mm)
    pump.set_equilibrium(z, w0)
    dyno.set_load_coefficient(t_load / w0 ** 2)
    if ramp_to is not None:
        dyno.set_lever_ramp(LeverRamp(0.2, 0.2, dyno.lever_for_load(ramp_to, w0)))
    fuel = [m] * 6
    shaft, pump_out = dyno.initial_output(), pump.initial_output()
    speeds, racks = [], []
    for k in range(cycles * 720 // K):
        fuel = (fuel + [c.mass_kg for c in pump_out.commands])[-6:]
        te = T_PER_KG * np.mean(fuel)
        w = BlockWindow(k, k * K, K)
        pump_out = pump.advance(w, shaft.speed_rad_s)
        shaft = dyno.advance(w, np.full(K, te), np.full(K, T_FRICTION))
        speeds.append(shaft.speed_rad_s)
        racks.append(pump_out.rack_mm)
    return np.concatenate(speeds) / RPM, np.concatenate(racks), pump, dyno


@pytest.mark.parametrize("K", [1, 10])
def test_steady_point_is_held(K):
    n, z, _, _ = run_loop(K, 10)
    assert np.max(np.abs(n - 1180.0)) < 0.5 and np.ptp(z[-720:]) < 0.01


@pytest.mark.parametrize("K", [1, 10])
def test_load_ramp_settles_with_governor_droop(K):
    n, z, pump, dyno = run_loop(K, 80, ramp_to=0.75)   # the brake fill settles over ~5 s (tau 0.68 s)
    last = n[-720 * 5:]
    assert np.ptp(last) < 0.01                         # settled, no limit cycle
    assert 1080.0 < last.mean() < 1150.0               # speed fell by the governor's droop (paper Fig. 3: ~1100)
    assert z[-1] > z[0] and z.max() <= GP.full_load_stop_mm and n.min() > 1050.0
    # the end state is the equilibrium of Eq. 6 at the final speed, and the brake absorbs the net torque
    w = n[-1] * RPM
    assert z[-1] == pytest.approx(pump.governor.equilibrium_rack(w), abs=1e-3)
    m = pump.delivery_kg(z[-1], n[-1])
    assert T_PER_KG * m - T_FRICTION == pytest.approx(dyno.load_coefficient(dyno.lever_at(dyno.time)) * w * w,
                                                      rel=1e-3)
