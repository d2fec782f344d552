"""Air path: compressor -> aftercooler -> intake manifold -> cylinders -> exhaust manifold -> turbine, and
the turbocharger shaft, advanced per crank degree (MODEL.md 7)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from sim_core.airpath.aftercooler import AftercoolerParams, outlet_temperature, pressure_drop
from sim_core.airpath import flow_predictor
from sim_core.airpath.compressor import (
    CompressorParams,
    load_map_csv,
    parametric_efficiency,
    parametric_flow,
    table_flow,
)
from sim_core.airpath.manifold import apply_flows, manifold_state
from sim_core.airpath.turbine import TurbineParams, isentropic_drop, nozzle_flow, turbine_efficiency
from sim_core.properties.thermo import mix_cp, mix_h, mix_r, mix_u, temperature_from_h
from sim_core.records import N_SPECIES, AirPathOutput, BlockWindow, ShaftOutput
from sim_core.units import RPM_PER_RAD_S

DEG = math.pi / 180.0
# Dry air by mass, argon lumped into N2 (O2 23.14 %): the species set has no Ar.
AIR_Y = np.array([0.2314, 0.7686, 0.0, 0.0])


@dataclass(frozen=True)
class AirPathParams:
    """Ambient, volumes, turbocharger shaft and the component maps; ``initial_*`` is the state at θ = 0."""

    ambient_p_pa: float = field(metadata={"gt": 0.0})
    ambient_t_k: float = field(metadata={"gt": 0.0})
    intake_volume_m3: float = field(metadata={"gt": 0.0})
    exhaust_volume_m3: float = field(metadata={"gt": 0.0})
    exhaust_heat_loss_w_per_k: float = field(metadata={"min": 0.0})
    tc_inertia_kg_m2: float = field(metadata={"gt": 0.0})
    mechanical_efficiency: float = field(metadata={"gt": 0.0, "max": 1.0})
    min_tc_speed_rpm: float = field(metadata={"gt": 0.0})
    initial_intake_p_pa: float = field(metadata={"gt": 0.0})
    initial_intake_t_k: float = field(metadata={"gt": 0.0})
    initial_exhaust_p_pa: float = field(metadata={"gt": 0.0})
    initial_exhaust_t_k: float = field(metadata={"gt": 0.0})
    initial_tc_speed_rpm: float = field(metadata={"gt": 0.0})
    compressor: CompressorParams
    turbine: TurbineParams
    aftercooler: AftercoolerParams
    # the manifolds take block k's cylinder flows predicted from one engine cycle earlier, corrected a block
    # later (sim_core.airpath.flow_predictor); False: the block k-1 flows as they are (one block late)
    flow_prediction: bool = False


# indices into the packed scalar parameter vector of the kernel
(_P0, _T0, _VI, _VE, _HAE, _G, _ETAM, _WMIN, _DC, _PSI0, _PHIM, _ETAC, _PHIO, _UO, _CPHI, _CU, _ETACMIN,
 _AT, _DT, _ETAT, _BSR, _ETATMIN, _EPS, _TW, _DPREF, _MREF, _KIND, _TREF, _PREF, _NPAR) = range(30)


@njit(cache=True)
def _compensated_add(total, carry, x):
    """Kahan summation: (total + x, the new carry) with the rounding of earlier additions carried."""
    y = x - carry
    t = total + y
    return t, (t - total) - y


@njit(cache=True)
def _airpath_kernel(st, mi, me, dts, in_m, in_h, ex_m, ex_h, par, y_air, speeds, m_tab, pr_tab, eta_tab,
                    npts, o_pi, o_ti, o_yi, o_pe, o_te, o_ye, o_pr, o_mc, o_etac, o_t2, o_tac, o_p3, o_mt,
                    o_etat, o_wtc, o_air, o_exh):
    """Explicit per-degree filling and emptying. st = [Ui, Ue, Ti, Te, w_tc, mdot_c, air_in, exh_out,
    q_cooler, q_exh_loss, work_c, work_t, h_compressor_in, h_turbine_out]; mi, me species masses (updated in place). Boundary flows are
    evaluated at the state at the start of each degree; cylinder increments are applied as given."""
    p0 = par[_P0]
    t0 = par[_T0]
    r_air = mix_r(y_air)
    cp0 = mix_cp(t0, y_air)
    kappa = r_air / cp0
    rho0 = p0 / (r_air * t0)
    h0 = mix_h(t0, y_air)
    ye = np.empty(mi.shape[0])
    dm = np.empty(mi.shape[0])
    ui, ue, ti, te, w, mc = st[0], st[1], st[2], st[3], st[4], st[5]
    ti, pi = manifold_state(mi, ui, par[_VI], ti)
    te, pe = manifold_state(me, ue, par[_VE], te)
    for j in range(dts.shape[0]):
        dt = dts[j]
        # --- compressor + aftercooler (pressure drop from the previous degree's flow)
        p2 = pi + pressure_drop(mc, par[_DPREF], par[_MREF])
        pr = p2 / p0
        dh_is = cp0 * t0 * (pr ** kappa - 1.0)
        u_tip = 0.5 * w * par[_DC]
        if par[_KIND] == 0.0:
            mc = parametric_flow(dh_is, u_tip, rho0, par[_DC], par[_PSI0], par[_PHIM])
            eta_c = parametric_efficiency(mc, u_tip, rho0, par[_DC], par[_ETAC], par[_PHIO], par[_UO],
                                          par[_CPHI], par[_CU], par[_ETACMIN])
        else:
            th = math.sqrt(t0 / par[_TREF])
            m_corr, eta_c = table_flow(pr, w * 30.0 / math.pi / th, kappa, speeds, m_tab, pr_tab, eta_tab, npts)
            mc = m_corr * (p0 / par[_PREF]) / th
        dh_c = dh_is / eta_c if dh_is > 0.0 else 0.0       # throttling (pr < 1): adiabatic, no work
        t2 = temperature_from_h(h0 + dh_c, y_air, t0 + dh_c / cp0)
        tac = outlet_temperature(t2, par[_EPS], par[_TW])
        h_ac = mix_h(tac, y_air)
        p_c = mc * dh_c
        # --- turbine (equivalent nozzle to ambient)
        msum = me.sum()
        for s in range(me.shape[0]):
            ye[s] = me[s] / msum
        re = mix_r(ye)
        cpe = mix_cp(te, ye)
        gam = cpe / (cpe - re)
        mt = nozzle_flow(pe, te, re, gam, p0, par[_AT])
        dh_t = isentropic_drop(te, cpe, gam, pe, p0)
        if dh_t > 0.0:
            eta_t = turbine_efficiency(0.5 * w * par[_DT] / math.sqrt(2.0 * dh_t), par[_ETAT], par[_BSR],
                                       par[_ETATMIN])
        else:
            eta_t = par[_ETATMIN]
        p_t = mt * eta_t * dh_t
        h_e = mix_h(te, ye)
        q_loss = par[_HAE] * (te - t0)
        # --- manifold balances
        dmc = mc * dt
        a_in = 0.0
        for s in range(mi.shape[0]):
            dm[s] = dmc * y_air[s]
            a_in += dm[s]
            dm[s] -= in_m[j, s]
        ui = apply_flows(mi, ui, dm, dmc * h_ac - in_h[j])
        dmt = mt * dt
        e_out = 0.0
        for s in range(me.shape[0]):
            dm[s] = dmt * ye[s]
            e_out += dm[s]
            dm[s] = ex_m[j, s] - dm[s]
        ue = apply_flows(me, ue, dm, ex_h[j] - dmt * h_e - q_loss * dt)
        # the mass counters run over a whole test (kg through vs ~0.06 kg held): compensated sums (st[14:16]
        # carry the rounding) keep the plant's mass closure per cycle at ~1e-15 instead of ~ulp(kg through)
        st[6], st[14] = _compensated_add(st[6], st[14], a_in)
        st[7], st[15] = _compensated_add(st[7], st[15], e_out)
        st[8] += dmc * (mix_h(t2, y_air) - h_ac)
        st[9] += q_loss * dt
        st[10] += p_c * dt
        st[11] += p_t * dt
        st[12] += dmc * h_ac
        st[13] += dmt * h_e
        # --- turbocharger shaft, energy form (exact for constant power over the degree)
        u2 = w * w + 2.0 * (par[_ETAM] * p_t - p_c) * dt / par[_G]
        w = math.sqrt(u2) if u2 > par[_WMIN] * par[_WMIN] else par[_WMIN]
        # --- state at the end of the degree
        ti, pi = manifold_state(mi, ui, par[_VI], ti)
        te, pe_new = manifold_state(me, ue, par[_VE], te)
        o_p3[j] = pe
        pe = pe_new
        mis = mi.sum()
        mes = me.sum()
        for s in range(mi.shape[0]):
            o_yi[j, s] = mi[s] / mis
            o_ye[j, s] = me[s] / mes
        o_pi[j] = pi
        o_ti[j] = ti
        o_pe[j] = pe
        o_te[j] = te
        o_pr[j] = pr
        o_mc[j] = mc
        o_etac[j] = eta_c
        o_t2[j] = t2
        o_tac[j] = tac
        o_mt[j] = mt
        o_etat[j] = eta_t
        o_wtc[j] = w
        o_air[j] = st[6]
        o_exh[j] = st[7]
    st[0], st[1], st[2], st[3], st[4], st[5] = ui, ue, ti, te, w, mc


from sim_core.airpath import aftercooler as _ac  # noqa: E402
from sim_core.airpath import compressor as _cmp  # noqa: E402
from sim_core.airpath import manifold as _mf  # noqa: E402
from sim_core.airpath import turbine as _tb  # noqa: E402
from sim_core.numba_cache import guard as _guard  # noqa: E402
from sim_core.properties import thermo as _th  # noqa: E402

_guard("turbocharger", [_airpath_kernel], [_ac, _cmp, _mf, _th, _tb])


class AirPath:
    """Turbocharged, aftercooled air path as filling-and-emptying volumes [P; Benson & Whitehouse 1979,
    Watson & Janota 1982] (MODEL.md 7):

    * compressor (``sim_core.airpath.compressor``): quasi-steady map, parametric or a CSV table, flow and efficiency
      from pressure ratio (p_im + Δp_cooler)/p0 and speed; outlet enthalpy h0 + Δh_is/η_c;
    * aftercooler (``sim_core.airpath.aftercooler``): T_out = T_in − ε (T_in − T_water), Δp ∝ ṁ²;
    * intake manifold (incl. cooler volume) and exhaust manifold (``sim_core.airpath.manifold``): species masses and
      absolute internal energy, dm_i = Σ in − Σ out, dU = Σ H_in − Σ H_out − Q, p = m R T / V;
    * turbine (``sim_core.airpath.turbine``): equivalent nozzle to ambient, η_t = η_max [2 (BSR/BSR_opt) − (BSR/BSR_opt)²];
    * T/C shaft: G_tc dω_tc/dt = (η_m P_t − P_c)/ω_tc, i.e. ω² += 2 (η_m P_t − P_c) Δt / G_tc per degree.

    ``advance(window, cylinders, shaft)``: the six CylinderOutput of block k−1 (their per-degree intake
    flows, manifold → cylinder, and exhaust flows, cylinder → manifold: species kg (K,4) and enthalpy J,
    signed) and the block k−1 ShaftOutput, whose ``time_s`` gives the duration of each degree. Boundary
    flows are explicit (evaluated at the start of each degree); ``air_in_kg`` and ``exhaust_out_kg`` count
    every kg crossing the compressor and turbine since θ = 0, so the mass balance closes to rounding.
    Flow fields of the output (compressor_*, turbine_*) are the values used over the degree; state fields
    (manifold p, T, Y; tc speed) are at the end of the degree.
    """

    def __init__(self, params: AirPathParams):
        self.p = params
        c, t, a = params.compressor, params.turbine, params.aftercooler
        par = np.zeros(_NPAR)
        par[[_P0, _T0, _VI, _VE, _HAE, _G, _ETAM, _WMIN]] = (
            params.ambient_p_pa, params.ambient_t_k, params.intake_volume_m3, params.exhaust_volume_m3,
            params.exhaust_heat_loss_w_per_k, params.tc_inertia_kg_m2, params.mechanical_efficiency,
            params.min_tc_speed_rpm / RPM_PER_RAD_S)
        par[[_DC, _PSI0, _PHIM, _ETAC, _PHIO, _UO, _CPHI, _CU, _ETACMIN]] = (
            c.impeller_diameter_m, c.head_coeff_zero_flow, c.flow_coeff_max, c.eta_max, c.flow_coeff_opt,
            c.tip_speed_opt_m_s, c.eta_flow_curvature, c.eta_speed_curvature, c.eta_min)
        par[[_AT, _DT, _ETAT, _BSR, _ETATMIN]] = (t.effective_area_m2, t.wheel_diameter_m, t.eta_max,
                                                   t.bsr_opt, t.eta_min)
        par[[_EPS, _TW, _DPREF, _MREF]] = (a.effectiveness, a.coolant_t_k, a.pressure_drop_ref_pa,
                                            a.mass_flow_ref_kg_s)
        par[[_TREF, _PREF]] = (c.map_ref_t_k, c.map_ref_p_pa)
        if c.map_kind == "table":
            par[_KIND] = 1.0
            self.map = load_map_csv(c.map_file)
        else:
            self.map = None
        self._par = par
        if self.map is not None:
            self._tab = (self.map.speed_rpm, self.map.mass_flow_kg_s, self.map.pressure_ratio,
                         self.map.efficiency, self.map.n_points)
        else:
            z1, z2 = np.zeros(1), np.zeros((1, 1))
            self._tab = (z1, z2, z2.copy(), z2.copy(), np.ones(1, dtype=np.int64))
        self._st = np.zeros(16)
        self.mi = np.zeros(N_SPECIES)
        self.me = np.zeros(N_SPECIES)
        self._t_last = None
        self.predictor = flow_predictor.CycleFlowPredictor() if params.flow_prediction else None
        self.set_state(params.initial_intake_p_pa, params.initial_intake_t_k, params.initial_exhaust_p_pa,
                       params.initial_exhaust_t_k, params.initial_tc_speed_rpm / RPM_PER_RAD_S)

    @classmethod
    def from_config(cls, engine) -> "AirPath":
        return cls(engine["turbocharger"])

    # --- state ---------------------------------------------------------------------------------------
    def set_state(self, intake_p_pa: float, intake_t_k: float, exhaust_p_pa: float, exhaust_t_k: float,
                  tc_speed_rad_s: float, intake_y=None, exhaust_y=None) -> None:
        """Set both manifolds (p, T, mass fractions; default air) and the T/C speed; resets the counters."""
        for name, v in (("intake_p_pa", intake_p_pa), ("intake_t_k", intake_t_k), ("exhaust_p_pa", exhaust_p_pa),
                        ("exhaust_t_k", exhaust_t_k), ("tc_speed_rad_s", tc_speed_rad_s)):
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"air path: {name} = {v!r}: must be finite and > 0")
        for which, p, t, y, vol in (("intake", intake_p_pa, intake_t_k, intake_y, self.p.intake_volume_m3),
                                    ("exhaust", exhaust_p_pa, exhaust_t_k, exhaust_y, self.p.exhaust_volume_m3)):
            y = AIR_Y.copy() if y is None else np.asarray(y, dtype=np.float64).copy()
            if y.shape != (N_SPECIES,) or np.any(y < 0) or abs(y.sum() - 1.0) > 1e-9:
                raise ValueError(f"air path: {which}_y = {y!r}: need 4 mass fractions >= 0 summing to 1")
            m = y * p * vol / (mix_r(y) * t)
            if which == "intake":
                self.mi[:] = m
                self._st[0], self._st[2] = mix_u(t, m), t
            else:
                self.me[:] = m
                self._st[1], self._st[3] = mix_u(t, m), t
        self._st[4] = tc_speed_rad_s
        self._st[5] = 0.0
        self._st[6:] = 0.0

    def manifold_masses(self) -> tuple[float, float]:
        """(intake, exhaust) manifold gas mass [kg] now."""
        return float(self.mi.sum()), float(self.me.sum())

    def flows_ahead_kg(self) -> tuple[float, float]:
        """(intake, exhaust) cylinder flow the manifolds took ahead of the cylinders in the last block (the
        prediction, sim_core.airpath.flow_predictor) [kg]; zero without it."""
        return (0.0, 0.0) if self.predictor is None else self.predictor.ahead_kg()

    @property
    def energy(self) -> tuple[float, float]:
        """(intake, exhaust) manifold absolute internal energy [J] now."""
        return float(self._st[0]), float(self._st[1])

    @property
    def counters(self) -> dict:
        """Cumulative boundary terms since θ = 0 (or the last set_state)."""
        s = self._st
        return {"air_in_kg": s[6], "exhaust_out_kg": s[7], "aftercooler_heat_j": s[8],
                "exhaust_heat_loss_j": s[9], "compressor_work_j": s[10], "turbine_work_j": s[11],
                "intake_enthalpy_in_j": s[12], "exhaust_enthalpy_out_j": s[13]}

    # --- block interface ---------------------------------------------------------------------------
    def _run(self, dts, in_m, in_h, ex_m, ex_h) -> AirPathOutput:
        n = dts.shape[0]
        o = AirPathOutput.zeros(n)
        _airpath_kernel(self._st, self.mi, self.me, dts, in_m, in_h, ex_m, ex_h, self._par, AIR_Y, *self._tab,
                        o.intake_p_pa, o.intake_t_k, o.intake_y, o.exhaust_p_pa, o.exhaust_t_k, o.exhaust_y,
                        o.compressor_pressure_ratio, o.compressor_mass_flow_kg_s, o.compressor_efficiency,
                        o.compressor_outlet_t_k, o.aftercooler_outlet_t_k, o.turbine_inlet_p_pa,
                        o.turbine_mass_flow_kg_s, o.turbine_efficiency, o.tc_speed_rad_s, o.air_in_kg,
                        o.exhaust_out_kg)
        return o

    def initial_output(self) -> AirPathOutput:
        """State at θ = 0 (one row); the flow fields are those the state gives (a zero-length step)."""
        st, mi, me = self._st.copy(), self.mi.copy(), self.me.copy()
        z4 = np.zeros((1, N_SPECIES))
        o = self._run(np.zeros(1), z4, np.zeros(1), z4.copy(), np.zeros(1))
        self._st[:], self.mi[:], self.me[:] = st, mi, me
        return o

    def advance(self, window: BlockWindow, cylinders, shaft: ShaftOutput) -> AirPathOutput:
        """Block k from the block k−1 cylinder outputs (list of 6 CylinderOutput) and shaft output."""
        n = window.n_deg
        sums = []
        for name, shape in _FLOW_FIELDS:
            acc = np.zeros((n,) + shape)
            for c in cylinders:
                a = getattr(c, name)
                if a.shape[0] == n:
                    acc += a
                elif a.shape[0] != 1:           # one row = an initial output: zero flows by contract
                    raise ValueError(f"air path: cylinder {c.cylinder} {name} has {a.shape[0]} rows, expected {n}")
            sums.append(acc)
        return self.advance_flows(window, shaft, *sums)

    def advance_flows(self, window: BlockWindow, shaft: ShaftOutput, intake_mass_kg, intake_enthalpy_j,
                      exhaust_mass_kg, exhaust_enthalpy_j) -> AirPathOutput:
        """Same as ``advance`` with the cylinder flows already summed: (K,4) kg and (K,) J per degree."""
        n = window.n_deg
        arrays = [np.ascontiguousarray(_rows(a, n, name), dtype=np.float64) for a, (name, _) in zip(
            (intake_mass_kg, intake_enthalpy_j, exhaust_mass_kg, exhaust_enthalpy_j), _FLOW_FIELDS)]
        if self.predictor is not None:
            arrays = flow_predictor.split(self.predictor.applied(int(window.start_deg), flow_predictor.stack(*arrays)))
        return self._run(self._degree_durations(shaft, n), *arrays)

    def _degree_durations(self, shaft: ShaftOutput, n: int) -> np.ndarray:
        """Duration of each degree: the differences of the block k−1 shaft times; a one-row input (the
        initial output) gives 1°/ω for every degree."""
        if not isinstance(shaft, ShaftOutput):
            raise TypeError(f"air path: shaft must be the block k-1 ShaftOutput, got {type(shaft).__name__}")
        t = np.asarray(shaft.time_s, dtype=np.float64)
        if t.shape == (n,) and self._t_last is not None:
            dts = np.diff(t, prepend=self._t_last)
        else:
            w = float(shaft.speed_rad_s[-1])
            dts = np.full(n, DEG / w if w > 0 else math.nan)
        self._t_last = float(t[-1])
        if not np.all(np.isfinite(dts)) or np.any(dts <= 0.0):
            raise ValueError(f"air path: degree durations from shaft time_s must be > 0, got {dts.min()!r}")
        return dts


_FLOW_FIELDS = (("intake_mass_kg", (N_SPECIES,)), ("intake_enthalpy_j", ()), ("exhaust_mass_kg", (N_SPECIES,)),
                ("exhaust_enthalpy_j", ()))


def _rows(a, n: int, name: str) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    if a.shape[0] != n:
        if a.shape[0] == 1:                     # a one-row initial output: zero flows by contract
            return np.zeros((n,) + a.shape[1:])
        raise ValueError(f"air path: {name} has {a.shape[0]} rows, expected {n}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"air path: {name} contains a non-finite value")
    return a
