"""Second-law (availability) terms of one cylinder per degree crank angle (SAE 2005-01-1131, Eqs. 7-20).

This module turns the per-degree states and sub-step-integrated increments of ``CylinderOutput`` records
into availability increments per chamber (main m, prechamber p), in J per degree:

* control-volume availability  A = U + p0 V - T0 S - G0,  G0 = sum_i m_i mu_i0,
  mu_i0 = g_i(T0, x_i p0)  [Eqs. 14-20].  A is evaluated as a *state function* at each degree sample, so
  Delta A per degree is exact (Gibbs-Duhem at fixed T0, p0 gives dG0 = sum_i mu_i0 dm_i, Eq. 19);
* work            A_w = -(W - p0 dV),  W = int p dV of the main chamber          [Eq. 8]
* heat            A_L = -(Q - T0 int dQ/T_gas), Q to the walls positive          [Eq. 9]
* fuel            A_f = a_fch dm_fb, a_fch = LHV (1.0422 + 0.011925 n/k - 0.042/k) [Eqs. 10-11]
* flow            B = Delta H - Delta H0 - T0 (Delta S - Delta S0) of a carried flow [Eq. 12]
* irreversibility I = A_w + A_L + A_f + sum B_in - Delta A (balance residual)  [Eqs. 7a, 7b, 13]

and an independent entropy route (Gouy-Stodola)

    S_gen = Delta S - sum S_flows,in + int dQ/T - s_f dm_fb,   I_S = T0 S_gen

with the exact per-degree relation between the two routes (derivation in docs/second_law.md)

    I - I_S = E + D,   D = dm_fb (a_fch - g_f) + Delta G0 - sum_k G0(dm_k)

where E = -W - Q + sum H_k + h_f dm_fb - Delta U is the first-law residual of the record and G0(dm_k) is the
dead-state Gibbs function of the carried species of flow k (the same one used in its B).  D is split,
with the chemical potentials mu_bar at the degree's mid-point composition, into a combustion
chemical-reference term dm_fb [a_fch - (g_f - sum nu_i mu_bar_i)], a mixing term
sum_k sum_i dm_k,i [mu_bar_i - mu_i0(x_k)] and a (second-order) discretisation remainder.
``mismatch = I - I_S - D`` is computed from the two routes; it must vanish up to E.

Sign conventions are the record's (docs/components.md): intake = manifold -> main, exhaust = main ->
manifold, throat = prechamber -> main; heat positive when the gas loses it.  Properties come from
``sim_core.properties.thermo`` only.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np
from numba import njit

from sim_core.properties import thermo
from sim_core.records import N_SPECIES, CylinderOutput

__all__ = [
    "DeadState", "fuel_chemical_availability", "ChamberTerms", "CylinderTerms",
    "state_functions", "stream_dead_gibbs", "dead_chemical_potentials", "flow_availability",
    "chamber_availability", "cylinder_terms", "FUEL_G_J_PER_KG",
]

FUEL_G_J_PER_KG = thermo.FUEL_H_J_PER_KG - thermo.T_REF_K * thermo.FUEL_S_J_PER_KG_K
"""Gibbs function of the liquid fuel at 298.15 K, g_f = h_f - T0 s_f [J/kg] (h_f, s_f from thermo)."""


@dataclass(frozen=True)
class DeadState:
    """The environment (restricted dead state) of the paper: p0 = 1 bar, T0 = 298.15 K."""

    p0_pa: float = 1.0e5
    t0_k: float = 298.15


def fuel_chemical_availability(lhv_j_per_kg: float = thermo.LHV_J_PER_KG, k: int = 12, n: int = 26) -> float:
    """Chemical availability of a liquid hydrocarbon CkHn [J/kg], Eq. 11 (Moran's correlation).

    a_fch = LHV (1.0422 + 0.011925 n/k - 0.042/k); = 1.0645 LHV for dodecane (k = 12, n = 26).
    """
    return lhv_j_per_kg * (1.0422 + 0.011925 * n / k - 0.042 / k)


# ------------------------------------------------------------------------------------ numba kernels
_MW = np.array(thermo.MW_KG_PER_MOL, dtype=np.float64)
_R = np.array(thermo.R_SPECIES_J_PER_KG_K, dtype=np.float64)
_PREF = float(thermo.P_REF_PA)


@njit(cache=True)
def _mu0_into(w, t0, p0, out):
    """mu_i0 = g_i(T0, x_i p0) [J/kg] (Eq. 20) at the mole fractions of |w|; 0 where x_i = 0."""
    nt = 0.0
    for i in range(4):
        nt += abs(w[i]) / _MW[i]
    for i in range(4):
        xi = abs(w[i]) / _MW[i] / nt if nt > 0.0 else 0.0
        if xi > 0.0:
            out[i] = thermo.species_h(i, t0) - t0 * (
                thermo.species_s0(i, t0) - _R[i] * math.log(xi * p0 / _PREF))
        else:
            out[i] = 0.0


@njit(cache=True)
def _dead_chemical_potentials(m, t0, p0):
    n = m.shape[0]
    out = np.empty((n, 4))
    for k in range(n):
        _mu0_into(m[k], t0, p0, out[k])
    return out


@njit(cache=True)
def _stream_dead_gibbs(dm, t0, p0):
    n = dm.shape[0]
    out = np.empty(n)
    mu = np.empty(4)
    for k in range(n):
        _mu0_into(dm[k], t0, p0, mu)
        g = 0.0
        for i in range(4):
            g += dm[k, i] * mu[i]
        out[k] = g
    return out


@njit(cache=True)
def _state_functions(t, p, m, t0, p0):
    n = t.shape[0]
    u = np.empty(n)
    s = np.empty(n)
    g0 = np.empty(n)
    mu = np.empty(4)
    for k in range(n):
        u[k] = thermo.mix_u(t[k], m[k])
        s[k] = thermo.mix_s(t[k], p[k], m[k])
        _mu0_into(m[k], t0, p0, mu)
        g = 0.0
        for i in range(4):
            g += m[k, i] * mu[i]
        g0[k] = g
    return u, s, g0


def _f(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)


def dead_chemical_potentials(m, dead: DeadState = DeadState()) -> np.ndarray:
    """mu_i0 = g_i(T0, x_i p0) [J/kg], shape (n, 4), at the composition of each row of m (kg or fractions)."""
    return _dead_chemical_potentials(_f(np.atleast_2d(m)), dead.t0_k, dead.p0_pa)


def stream_dead_gibbs(dm, dead: DeadState = DeadState()) -> np.ndarray:
    """G0 = sum_i dm_i mu_i0(x_stream) [J] of carried species masses dm (n, 4), H0 - T0 S0 of Eq. 12.

    The stream's mole fractions are those of |dm| (a degree whose flow reverses carries a net vector
    whose entries may differ in sign; its composition is then an approximation, see docs/second_law.md).
    """
    return _stream_dead_gibbs(_f(np.atleast_2d(dm)), dead.t0_k, dead.p0_pa)


def state_functions(t, p, m, dead: DeadState = DeadState()) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(U, S, G0) of gas states [J, J/K, J]: U = sum m_i u_i(T), S = sum m_i s_i(T, x_i p), G0 = sum m_i mu_i0."""
    return _state_functions(_f(np.atleast_1d(t)), _f(np.atleast_1d(p)), _f(np.atleast_2d(m)),
                            dead.t0_k, dead.p0_pa)


def chamber_availability(t, p, v, m, dead: DeadState = DeadState()) -> np.ndarray:
    """Thermo-mechanical availability A = U + p0 V - T0 S - G0 of gas states [J] (Eq. 14 as a state function)."""
    u, s, g0 = state_functions(t, p, m, dead)
    return u + dead.p0_pa * np.asarray(v, dtype=np.float64) - dead.t0_k * s - g0


def flow_availability(dm, h, s, dead: DeadState = DeadState()) -> np.ndarray:
    """Flow availability B = H - T0 S - G0(dm) [J] of carried masses dm (n, 4), enthalpy H, entropy S (Eq. 12).

    Equal to Delta H - Delta H0 - T0 (Delta S - Delta S0) with H0, S0 those of the carried species at the
    restricted dead state (T0, x_i p0); signed like dm.
    """
    return np.asarray(h, dtype=np.float64) - dead.t0_k * np.asarray(s, dtype=np.float64) \
        - stream_dead_gibbs(dm, dead)


# ------------------------------------------------------------------------------------ per-degree terms
@dataclass
class ChamberTerms:
    """Availability increments of one chamber per degree [J/deg unless stated], signs as in Eqs. 7a/7b.

    Transfers are *into* the chamber: ``work`` = -(W - p0 dV) (Eq. 8), ``heat`` = -(Q - T0 int dQ/T) (Eq. 9,
    negative when heat is lost), ``fuel`` = a_fch dm_fb (Eq. 10), ``flows`` = net flow availability in (Eq. 12).
    ``irreversibility`` is the balance residual (Eq. 7a/7b); ``entropy_generation_j_per_k`` and
    ``irreversibility_entropy`` = T0 S_gen the entropy route; ``reference_*`` split D; ``energy_residual``
    is E; ``mismatch`` = irreversibility - irreversibility_entropy - D.
    """

    control_volume: np.ndarray
    work: np.ndarray
    heat: np.ndarray
    fuel: np.ndarray
    flows: np.ndarray
    irreversibility: np.ndarray
    entropy_generation_j_per_k: np.ndarray
    irreversibility_entropy: np.ndarray
    reference_combustion: np.ndarray
    reference_mixing: np.ndarray
    reference_remainder: np.ndarray
    energy_residual: np.ndarray
    mismatch: np.ndarray
    combustion_estimate: np.ndarray   # dm_fb [a_fch - LHV (1 - T0/T)]: combustion irreversibility estimate
    heat_j: np.ndarray          # Q to the walls (first-law value, for reference)
    fuel_burned_kg: np.ndarray
    availability_j: np.ndarray  # A at the end of each degree (state function)

    @property
    def reference_total(self) -> np.ndarray:
        return self.reference_combustion + self.reference_mixing + self.reference_remainder


@dataclass
class CylinderTerms:
    """Per-degree availability terms of one cylinder for consecutive degrees (a block or a cycle).

    ``crank_angle_deg`` is the cylinder angle at the end of each degree on the paper's axis (1..720, the
    degree ending at phi = 0 is 720); ``cycle`` the record's cycle index at the *start* of the degree (so
    the degree ending at phi = 0 belongs to the cycle it closes).  Flow availabilities of the record flows keep the record's direction: ``intake_flow`` manifold -> main, ``exhaust_flow``
    main -> manifold (the exhaust gas to ambient availability), ``throat_flow`` prechamber -> main.
    """

    cylinder: int
    crank_angle_deg: np.ndarray
    cycle: np.ndarray
    main: ChamberTerms
    pre: ChamberTerms
    intake_flow: np.ndarray
    exhaust_flow: np.ndarray
    throat_flow: np.ndarray
    throat_mass_kg: np.ndarray   # net mass prechamber -> main per degree
    fuel_injected_kg: np.ndarray

    def __len__(self) -> int:
        return int(self.crank_angle_deg.shape[0])

    def total(self, name: str) -> np.ndarray:
        """Cylinder value of a chamber term: main + prechamber (Eq. 13; the throat flows cancel in ``flows``)."""
        return getattr(self.main, name) + getattr(self.pre, name)

    def as_arrays(self) -> dict[str, np.ndarray]:
        """Flat name -> per-degree array view (``main_<term>``, ``pre_<term>``, ``cylinder_<term>`` and the
        cylinder-level fields), e.g. for messages or CSV."""
        out = {name: getattr(self, name) for name in ("crank_angle_deg", "cycle", "intake_flow", "exhaust_flow",
                                                       "throat_flow", "throat_mass_kg", "fuel_injected_kg")}
        for f in fields(ChamberTerms):
            out["main_" + f.name] = getattr(self.main, f.name)
            out["pre_" + f.name] = getattr(self.pre, f.name)
            out["cylinder_" + f.name] = self.total(f.name)
        return out

    def slice(self, sl: slice) -> "CylinderTerms":
        def cut(obj):
            return type(obj)(**{f.name: (getattr(obj, f.name)[sl] if isinstance(getattr(obj, f.name), np.ndarray)
                                         else getattr(obj, f.name)) for f in fields(obj)})
        out = cut(self)
        out.main, out.pre = cut(self.main), cut(self.pre)
        return out

    @staticmethod
    def concatenate(parts: list["CylinderTerms"]) -> "CylinderTerms":
        if not parts:
            raise ValueError("concatenate: no parts")

        def join(objs):
            first = objs[0]
            kw = {}
            for f in fields(first):
                v = getattr(first, f.name)
                kw[f.name] = np.concatenate([getattr(o, f.name) for o in objs]) if isinstance(v, np.ndarray) else v
            return type(first)(**kw)
        out = join(parts)
        out.main = join([p.main for p in parts])
        out.pre = join([p.pre for p in parts])
        return out


@dataclass
class ChamberStates:
    """States of one chamber at n+1 samples (the degree start plus the n degree ends)."""

    t: np.ndarray
    p: np.ndarray
    v: np.ndarray
    m: np.ndarray  # (n+1, 4)


def _chamber(states: ChamberStates, work_j, heat_j, heat_over_t, fuel_kg, flows, dead: DeadState,
             a_fch: float) -> ChamberTerms:
    """Per-degree terms of one chamber.  ``flows`` = list of (dm, H, S, B, G0) signed *into* the chamber."""
    t0, p0 = dead.t0_k, dead.p0_pa
    u, s, g0 = state_functions(states.t, states.p, states.m, dead)
    a = u + p0 * states.v - t0 * s - g0
    d_a, d_u, d_s, d_g0, d_v = (np.diff(x) for x in (a, u, s, g0, states.v))
    n = d_a.shape[0]

    w = np.zeros(n) if work_j is None else work_j   # the prechamber is rigid and does no work (Eq. 7b)
    a_w = -(w - p0 * d_v)
    a_l = -(heat_j - t0 * heat_over_t)
    a_f = a_fch * fuel_kg
    b_in = sum((f[3] for f in flows), np.zeros(n))
    irr = a_w + a_l + a_f + b_in - d_a

    s_in = sum((f[2] for f in flows), np.zeros(n))
    h_in = sum((f[1] for f in flows), np.zeros(n))
    s_gen = d_s - s_in + heat_over_t - thermo.FUEL_S_J_PER_KG_K * fuel_kg
    irr_s = t0 * s_gen

    energy_residual = -w - heat_j + h_in + thermo.FUEL_H_J_PER_KG * fuel_kg - d_u
    g0_in = sum((f[4] for f in flows), np.zeros(n))
    d_total = fuel_kg * (a_fch - FUEL_G_J_PER_KG) + d_g0 - g0_in

    mu_mid = dead_chemical_potentials(0.5 * (states.m[1:] + states.m[:-1]), dead)
    ref_comb = fuel_kg * (a_fch - FUEL_G_J_PER_KG + mu_mid @ thermo.FUEL_STOICH_KG_PER_KG)
    ref_mix = np.zeros(n)
    for dm, _h, _s, _b, g0k in flows:
        ref_mix += np.einsum("ki,ki->k", dm, mu_mid) - g0k
    return ChamberTerms(
        control_volume=d_a, work=a_w, heat=a_l, fuel=a_f, flows=b_in, irreversibility=irr,
        entropy_generation_j_per_k=s_gen, irreversibility_entropy=irr_s,
        reference_combustion=ref_comb, reference_mixing=ref_mix,
        reference_remainder=d_total - ref_comb - ref_mix, energy_residual=energy_residual,
        mismatch=irr - irr_s - d_total,
        combustion_estimate=combustion_irreversibility_estimate(fuel_kg, 0.5 * (states.t[1:] + states.t[:-1]),
                                                                dead, a_fch),
        heat_j=np.asarray(heat_j, dtype=np.float64).copy(),
        fuel_burned_kg=np.asarray(fuel_kg, dtype=np.float64).copy(), availability_j=a[1:])


def combustion_irreversibility_estimate(fuel_kg, t_k, dead: DeadState, a_fch: float) -> np.ndarray:
    """Irreversibility of burning ``fuel_kg`` at gas temperature ``t_k`` if the release were heat LHV added
    at T: dm_fb [a_fch - LHV (1 - T0/T)] [J].  Not part of the balance: a yardstick for how much of I is
    combustion (the paper: non-combustion irreversibilities ~3 % of the total), and the floor that the burn
    temperatures impose on it (docs/second_law.md, section 8)."""
    fuel_kg = np.asarray(fuel_kg, dtype=np.float64)
    return fuel_kg * (a_fch - thermo.LHV_J_PER_KG * (1.0 - dead.t0_k / np.asarray(t_k, dtype=np.float64)))


def _states(prev: CylinderOutput, rec: CylinderOutput, prefix: str) -> ChamberStates:
    def cat(name):
        return np.concatenate([getattr(prev, prefix + name)[-1:], getattr(rec, prefix + name)])
    return ChamberStates(t=cat("t_k"), p=cat("p_pa"), v=cat("v_m3"), m=cat("mass_kg"))


def paper_axis_deg(phi) -> np.ndarray:
    """Cylinder angle of a degree end on the paper's 0-720 axis: the degree that ends at phi = 0 is 720."""
    phi = np.mod(np.rint(np.asarray(phi, dtype=np.float64)), 720.0)
    return np.where(phi == 0.0, 720.0, phi)


def cylinder_terms(prev: CylinderOutput, rec: CylinderOutput, dead: DeadState = DeadState(),
                   a_fch: float | None = None) -> CylinderTerms:
    """Availability terms per degree for the K degrees of ``rec``; ``prev``'s last sample is the start state.

    ``prev`` may be the previous block or the cylinder's ``initial_output()``.  Nothing is assumed about
    ``rec`` beyond the record contract; all increments are used as integrated by the cylinder.
    """
    a_fch = fuel_chemical_availability() if a_fch is None else a_fch
    t0 = dead.t0_k

    def flow(name, sign):
        dm = np.asarray(getattr(rec, name + "_mass_kg"), dtype=np.float64).reshape(-1, N_SPECIES)
        h = np.asarray(getattr(rec, name + "_enthalpy_j"), dtype=np.float64)
        s = np.asarray(getattr(rec, name + "_entropy_j_per_k"), dtype=np.float64)
        g0 = stream_dead_gibbs(dm, dead)
        b = h - t0 * s - g0
        return (sign * dm, sign * h, sign * s, sign * b, sign * g0), b

    intake, b_int = flow("intake", +1.0)
    exhaust, b_exh = flow("exhaust", -1.0)
    throat_main, b_thr = flow("throat", +1.0)
    throat_pre = tuple(-x for x in throat_main)

    main = _chamber(_states(prev, rec, "main_"), np.asarray(rec.work_j, dtype=np.float64),
                    rec.main_heat_j, rec.main_heat_over_t_j_per_k, rec.main_fuel_burned_kg,
                    [intake, exhaust, throat_main], dead, a_fch)
    pre = _chamber(_states(prev, rec, "pre_"), None, rec.pre_heat_j, rec.pre_heat_over_t_j_per_k,
                   rec.pre_fuel_burned_kg, [throat_pre], dead, a_fch)
    return CylinderTerms(
        cylinder=int(rec.cylinder), crank_angle_deg=paper_axis_deg(rec.crank_angle_deg),
        cycle=np.concatenate([prev.cycle[-1:], rec.cycle[:-1]]).astype(np.int64), main=main, pre=pre,
        intake_flow=b_int, exhaust_flow=b_exh, throat_flow=b_thr,
        throat_mass_kg=np.asarray(rec.throat_mass_kg, dtype=np.float64).sum(axis=1),
        fuel_injected_kg=np.asarray(rec.fuel_injected_kg, dtype=np.float64).copy())
