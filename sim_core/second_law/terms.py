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


_CHAMBER_ROWS = tuple(f.name for f in fields(ChamberTerms))
"""Row order of ``_chamber_kernel``'s output: the fields of ChamberTerms."""
_STOICH = np.ascontiguousarray(thermo.FUEL_STOICH_KG_PER_KG, dtype=np.float64)
_FUEL_S, _FUEL_H, _LHV = thermo.FUEL_S_J_PER_KG_K, thermo.FUEL_H_J_PER_KG, thermo.LHV_J_PER_KG


@njit(cache=True)
def _chamber_kernel(t, p, v, m, work, heat, heat_over_t, fuel, f_dm, f_h, f_s, f_b, f_g0, t0, p0, a_fch, out):
    """Every ChamberTerms array of one chamber into the rows of ``out`` (len(_CHAMBER_ROWS), n) in one pass.

    States at n+1 samples (t, p, v, m (n+1, 4)); per-degree inputs of length n (``work`` empty: a rigid
    chamber, no work); the chamber's flows stacked (nf, n[, 4]), signed into the chamber.  The arithmetic,
    term by term and in the same order of the sums, is the one stated in the module docstring (Eqs. 7-20).
    """
    n = heat.shape[0]
    nf = f_h.shape[0]
    u, s, g0 = _state_functions(t, p, m, t0, p0)
    mu = np.empty(4)
    mid = np.empty(4)
    g_ref = a_fch - FUEL_G_J_PER_KG
    for k in range(n):
        a_start = u[k] + p0 * v[k] - t0 * s[k] - g0[k]
        a_end = u[k + 1] + p0 * v[k + 1] - t0 * s[k + 1] - g0[k + 1]
        d_a = a_end - a_start
        d_u = u[k + 1] - u[k]
        d_s = s[k + 1] - s[k]
        d_g0 = g0[k + 1] - g0[k]
        d_v = v[k + 1] - v[k]
        w = work[k] if work.shape[0] > 0 else 0.0
        a_w = -(w - p0 * d_v)
        a_l = -(heat[k] - t0 * heat_over_t[k])
        a_f = a_fch * fuel[k]
        b_in = 0.0
        s_in = 0.0
        h_in = 0.0
        g0_in = 0.0
        for j in range(nf):
            b_in += f_b[j, k]
            s_in += f_s[j, k]
            h_in += f_h[j, k]
            g0_in += f_g0[j, k]
        irr = a_w + a_l + a_f + b_in - d_a
        s_gen = d_s - s_in + heat_over_t[k] - _FUEL_S * fuel[k]
        irr_s = t0 * s_gen
        d_total = fuel[k] * g_ref + d_g0 - g0_in
        for i in range(4):
            mid[i] = 0.5 * (m[k + 1, i] + m[k, i])
        _mu0_into(mid, t0, p0, mu)
        stoich = 0.0
        for i in range(4):
            stoich += mu[i] * _STOICH[i]
        ref_comb = fuel[k] * (g_ref + stoich)
        ref_mix = 0.0
        for j in range(nf):
            carried = 0.0
            for i in range(4):
                carried += f_dm[j, k, i] * mu[i]
            ref_mix += carried - f_g0[j, k]
        t_mid = 0.5 * (t[k + 1] + t[k])
        out[0, k] = d_a                                   # control_volume
        out[1, k] = a_w                                   # work
        out[2, k] = a_l                                   # heat
        out[3, k] = a_f                                   # fuel
        out[4, k] = b_in                                  # flows
        out[5, k] = irr                                   # irreversibility
        out[6, k] = s_gen                                 # entropy_generation_j_per_k
        out[7, k] = irr_s                                 # irreversibility_entropy
        out[8, k] = ref_comb                              # reference_combustion
        out[9, k] = ref_mix                               # reference_mixing
        out[10, k] = d_total - ref_comb - ref_mix         # reference_remainder
        out[11, k] = -w - heat[k] + h_in + _FUEL_H * fuel[k] - d_u   # energy_residual
        out[12, k] = irr - irr_s - d_total                # mismatch
        out[13, k] = fuel[k] * (a_fch - _LHV * (1.0 - t0 / t_mid))   # combustion_estimate
        out[14, k] = heat[k]                              # heat_j
        out[15, k] = fuel[k]                              # fuel_burned_kg
        out[16, k] = a_end                                # availability_j


_FLOW_SIGN_MAIN = np.array([1.0, -1.0, 1.0])
"""Record flows (intake, exhaust, throat) signed into the main chamber: intake in, exhaust out, throat in."""


@njit(cache=True)
def _cylinder_kernel(main_t, main_p, main_v, main_m, work, main_heat, main_heat_over_t, main_fuel,
                     pre_t, pre_p, pre_v, pre_m, pre_heat, pre_heat_over_t, pre_fuel, flow_dm, flow_h, flow_s,
                     t0, p0, a_fch, out_main, out_pre, out_flow):
    """Both chambers of one cylinder (``_chamber_kernel``) and the flow availabilities of the record flows
    (intake, exhaust, throat: ``flow_dm`` (3, n, 4), ``flow_h``, ``flow_s`` (3, n), the record's directions)
    into ``out_flow`` (3, n): B = H - T0 S - G0(dm) (Eq. 12)."""
    nf, n = flow_h.shape
    g0 = np.empty((nf, n))
    for j in range(nf):
        g0[j] = _stream_dead_gibbs(flow_dm[j], t0, p0)
        for k in range(n):
            out_flow[j, k] = flow_h[j, k] - t0 * flow_s[j, k] - g0[j, k]
    sign = _FLOW_SIGN_MAIN.reshape(nf, 1)
    _chamber_kernel(main_t, main_p, main_v, main_m, work, main_heat, main_heat_over_t, main_fuel,
                    flow_dm * sign.reshape(nf, 1, 1), flow_h * sign, flow_s * sign, out_flow * sign, g0 * sign,
                    t0, p0, a_fch, out_main)
    _chamber_kernel(pre_t, pre_p, pre_v, pre_m, np.zeros(0), pre_heat, pre_heat_over_t, pre_fuel,
                    -flow_dm[2:], -flow_h[2:], -flow_s[2:], -out_flow[2:], -g0[2:], t0, p0, a_fch, out_pre)


def combustion_irreversibility_estimate(fuel_kg, t_k, dead: DeadState, a_fch: float) -> np.ndarray:
    """Irreversibility of burning ``fuel_kg`` at gas temperature ``t_k`` if the release were heat LHV added
    at T: dm_fb [a_fch - LHV (1 - T0/T)] [J].  Not part of the balance: a yardstick for how much of I is
    combustion (the paper: non-combustion irreversibilities ~3 % of the total), and the floor that the burn
    temperatures impose on it (docs/second_law.md, section 8)."""
    fuel_kg = np.asarray(fuel_kg, dtype=np.float64)
    return fuel_kg * (a_fch - thermo.LHV_J_PER_KG * (1.0 - dead.t0_k / np.asarray(t_k, dtype=np.float64)))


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
    n = int(np.asarray(rec.crank_angle_deg).shape[0])

    def states(prefix):   # the start state (prev's last sample) and the n degree ends
        return tuple(_f(np.concatenate([getattr(prev, prefix + name)[-1:], getattr(rec, prefix + name)]))
                     for name in ("t_k", "p_pa", "v_m3", "mass_kg"))

    def chamber_inputs(prefix):
        return tuple(_f(getattr(rec, prefix + name)) for name in ("heat_j", "heat_over_t_j_per_k", "fuel_burned_kg"))

    flows = ("intake", "exhaust", "throat")
    flow_dm = np.ascontiguousarray(np.stack([np.asarray(getattr(rec, f + "_mass_kg"), dtype=np.float64)
                                             .reshape(n, N_SPECIES) for f in flows]))
    flow_h, flow_s = (_f(np.stack([getattr(rec, f + suffix) for f in flows])) for suffix in ("_enthalpy_j",
                                                                                            "_entropy_j_per_k"))
    out_main, out_pre = np.empty((len(_CHAMBER_ROWS), n)), np.empty((len(_CHAMBER_ROWS), n))
    out_flow = np.empty((3, n))
    _cylinder_kernel(*states("main_"), _f(rec.work_j), *chamber_inputs("main_"), *states("pre_"),
                     *chamber_inputs("pre_"), flow_dm, flow_h, flow_s, dead.t0_k, dead.p0_pa, float(a_fch),
                     out_main, out_pre, out_flow)
    return CylinderTerms(
        cylinder=int(rec.cylinder), crank_angle_deg=paper_axis_deg(rec.crank_angle_deg),
        cycle=np.concatenate([prev.cycle[-1:], rec.cycle[:-1]]).astype(np.int64), main=ChamberTerms(*out_main),
        pre=ChamberTerms(*out_pre), intake_flow=out_flow[0], exhaust_flow=out_flow[1], throat_flow=out_flow[2],
        throat_mass_kg=np.asarray(rec.throat_mass_kg, dtype=np.float64).sum(axis=1),
        fuel_injected_kg=np.asarray(rec.fuel_injected_kg, dtype=np.float64).copy())
