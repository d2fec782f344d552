"""sim_core.fuel_system.spring_mass: the stop-limited step of the delivery valve and the injector needle."""
import pytest

from sim_core.fuel_system.spring_mass import stop_limited_step


def test_constant_force_without_damping_is_semi_implicit_euler():
    """v_n = n dt F/m, y_n = dt² F/m n(n+1)/2 (velocity first, then position)."""
    y, v, dt, f, m = 0.0, 0.0, 1e-6, 2.0, 1e-3
    for _ in range(10):
        y, v = stop_limited_step(y, v, f, dt, m, 0.0, 1.0)
    assert v == pytest.approx(10 * dt * f / m, rel=1e-12)
    assert y == pytest.approx(dt * dt * f / m * 55, rel=1e-12)


def test_damping_is_implicit_and_bounds_the_velocity():
    """With a large damping the velocity tends to F/c and never overshoots it, whatever the step."""
    y, v = 0.0, 0.0
    for _ in range(200):
        y, v = stop_limited_step(y, v, 3.0, 1e-2, 1e-3, 50.0, 1.0)
        assert 0.0 <= v <= 3.0 / 50.0
    assert v == pytest.approx(3.0 / 50.0, rel=1e-9)


def test_seat_and_stop():
    assert stop_limited_step(0.0, 0.0, -1.0, 1e-6, 1e-3, 0.0, 1e-4) == (0.0, 0.0)     # held on its seat
    assert stop_limited_step(1e-6, -5.0, -1.0, 1e-6, 1e-3, 0.0, 1e-4) == (0.0, 0.0)   # lands on it
    assert stop_limited_step(0.99e-4, 50.0, 1.0, 1e-6, 1e-3, 0.0, 1e-4) == (1e-4, 0.0)  # hits the lift stop
