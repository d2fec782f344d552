import math

import numpy as np
import pytest
from airpath_helpers import AP
from hypothesis import given, settings
from hypothesis import strategies as st

from sim_core.airpath.turbine import isentropic_drop, nozzle_flow, turbine_efficiency

T = AP.turbine


def test_efficiency_maximum_at_bsr_opt():
    assert turbine_efficiency(T.bsr_opt, T.eta_max, T.bsr_opt, 0.0) == pytest.approx(T.eta_max, rel=1e-15)
    x = np.linspace(0.05, 1.5, 2901)
    eta = np.array([turbine_efficiency(b, T.eta_max, T.bsr_opt, 0.0) for b in x])
    assert x[np.argmax(eta)] == pytest.approx(T.bsr_opt, abs=1e-3)
    h = 1e-5
    deriv = (turbine_efficiency(T.bsr_opt + h, T.eta_max, T.bsr_opt, 0.0)
             - turbine_efficiency(T.bsr_opt - h, T.eta_max, T.bsr_opt, 0.0)) / (2 * h)
    assert abs(deriv) < 1e-8


@given(st.floats(0.01, 1.39))
@settings(deadline=None)   # the first example may compile the njit function (cold numba cache)
def test_efficiency_formula(bsr):
    x = bsr / T.bsr_opt
    expect = max(T.eta_max * (2 * x - x * x), T.eta_min)
    assert turbine_efficiency(bsr, T.eta_max, T.bsr_opt, T.eta_min) == pytest.approx(expect, rel=1e-14)
    assert turbine_efficiency(bsr, T.eta_max, T.bsr_opt, T.eta_min) <= T.eta_max


@pytest.mark.validation
def test_nozzle_choked_and_subsonic_closed_forms():
    g, r, a = 1.35, 289.0, 1e-3
    p1, t1 = 3e5, 800.0
    choked = a * p1 / math.sqrt(r * t1) * math.sqrt(g) * (2 / (g + 1)) ** ((g + 1) / (2 * (g - 1)))
    assert nozzle_flow(p1, t1, r, g, 1e5, a) == pytest.approx(choked, rel=1e-12)
    assert nozzle_flow(p1, t1, r, g, 0.5e5, a) == pytest.approx(choked, rel=1e-12)
    # subsonic: from the energy equation, v = sqrt(2 cp T1 (1 - x^k)), rho = rho1 x^(1/g)
    x = 1.0 / 1.3
    cp = g * r / (g - 1)
    v = math.sqrt(2 * cp * t1 * (1 - x ** ((g - 1) / g)))
    rho = 1.3e5 / (r * t1) * x ** (1 / g)
    assert nozzle_flow(1.3e5, t1, r, g, 1e5, a) == pytest.approx(a * rho * v, rel=1e-12)
    assert nozzle_flow(1e5, t1, r, g, 1e5, a) == 0.0 and nozzle_flow(0.9e5, t1, r, g, 1e5, a) == 0.0
    assert isentropic_drop(t1, cp, g, 1.3e5, 1e5) == pytest.approx(0.5 * v * v, rel=1e-12)
