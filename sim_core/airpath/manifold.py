"""Filling-and-emptying manifold volume: species mass and energy balances with absolute enthalpies."""
from __future__ import annotations

from numba import njit

from sim_core.properties.thermo import mix_r, temperature_from_u


@njit(cache=True)
def manifold_state(m, u_total, volume, t_guess):
    """(T, p) of a lumped volume with species masses m (kg) and absolute internal energy u_total (J):
    U = sum m_i u_i(T) solved for T (Newton), p = m R T / V (ideal gas mixture)."""
    t = temperature_from_u(u_total, m, t_guess)
    return t, mix_r(m) * t / volume


@njit(cache=True)
def apply_flows(m, u_total, dm_in, h_in):
    """One step of the balances dm_i = sum(in) - sum(out), dU = sum(H in) - sum(H out) - Q, written with the
    net signed species masses ``dm_in`` (4,) and net enthalpy ``h_in`` (J) entering; updates m in place and
    returns the new U. (Rigid volume: no work term.)"""
    for s in range(m.shape[0]):
        m[s] += dm_in[s]
    return u_total + h_in


from sim_core.numba_cache import guard as _guard  # noqa: E402
from sim_core.properties import thermo as _thermo  # noqa: E402

_guard("manifold", [manifold_state, apply_flows], [_thermo])
