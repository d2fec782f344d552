import dataclasses

import numpy as np
import pytest
from airpath_helpers import AP, Clock
from scipy.optimize import brentq

from sim_core.airpath.manifold import apply_flows, manifold_state
from sim_core.airpath.turbocharger import AIR_Y, AirPath
from sim_core.properties.thermo import mix_cp, mix_h, mix_r, mix_s, mix_u, temperature_from_h
from sim_core.records import BlockWindow

V = 0.025


def test_adiabatic_filling_from_near_vacuum():
    """Rigid volume filled from a reservoir at T_s: U_end = m h(T_s), i.e. u(T_end) = h(T_s); for constant
    properties T_end = gamma T_s."""
    ts = 300.0
    m = AIR_Y * 1e-9
    u = mix_u(ts, m)
    n = 2000
    dm = AIR_Y * (0.05 / n)
    for _ in range(n):
        u = apply_flows(m, u, dm, dm.sum() * mix_h(ts, AIR_Y))
    t, p = manifold_state(m, u, V, 350.0)
    assert mix_u(t, AIR_Y) == pytest.approx(mix_h(ts, AIR_Y), rel=1e-6)
    gam = lambda T: mix_cp(T, AIR_Y) / (mix_cp(T, AIR_Y) - mix_r(AIR_Y))  # noqa: E731
    assert gam(t) * ts * 0.999 <= t <= gam(ts) * ts * 1.001
    assert p == pytest.approx(m.sum() * mix_r(AIR_Y) * t / V, rel=1e-14)


def test_adiabatic_emptying_through_the_turbine_follows_the_isentrope():
    """Exhaust manifold discharging through the turbine nozzle with no inflow and no heat loss: the gas left
    inside expands isentropically, s(T, p) = s(T0, p0); the error falls with the step (first order)."""
    errs = []
    for rpm in (750.0, 3000.0):           # higher speed = shorter degree = smaller time step
        p = dataclasses.replace(AP, exhaust_heat_loss_w_per_k=0.0)
        ap = AirPath(p)
        ap.set_state(1.2e5, 300.0, 3.0e5, 850.0, 3000.0)
        y = AIR_Y
        s0 = mix_s(850.0, 3.0e5, y)
        clock = Clock(rpm)
        shaft = clock.initial()
        t_end = 0.02
        k = 0
        z4 = np.zeros((10, 4))
        while clock.t < t_end:
            out = ap.advance_flows(BlockWindow(k, 10 * k, 10), shaft, z4, np.zeros(10), z4, np.zeros(10))
            shaft = clock.block(10)
            k += 1
        pe, te = out.exhaust_p_pa[-1], out.exhaust_t_k[-1]
        assert pe < 2.0e5                    # it really emptied
        t_isen = brentq(lambda T: mix_s(T, pe, y) - s0, 300.0, 900.0)
        errs.append(abs(te - t_isen) / t_isen)
    assert errs[0] < 2e-3
    assert errs[1] < errs[0] / 2.5


def test_temperature_from_h_inverts_mix_h():
    y = np.array([0.15, 0.72, 0.08, 0.05])
    for t in (250.0, 300.0, 900.0, 1000.0, 1500.0):
        assert temperature_from_h(mix_h(t, y), y, 600.0) == pytest.approx(t, rel=1e-12)
