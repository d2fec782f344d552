"""Plant-wide second law per engine cycle: cylinders, manifolds, compressor, aftercooler, turbine, T/C shaft
and engine shaft (the paper's Fig. 13 "total irreversibilities incl. manifolds, T/C"; MODEL.md 7-8).

Dead state: the ambient of the air path (p0, T0), the same restricted dead state as the cylinder analysis
(``sim_core.second_law.terms``): every stream and volume is measured from (T0, p0) at its own composition, so
only thermo-mechanical availability is counted, plus the fuel's chemical availability a_fch (Eqs. 10-12).

Per crank degree, with flows B = H - H0 - T0 (S - S0) of the stream (Eq. 12) and A = U + p0 V - T0 S - G0 of
a volume (Eq. 14 as a state function), every component's balance (transfers in minus out = stored change +
irreversibility) is, in J per degree:

* cylinders (``terms.cylinder_terms``, Eqs. 7a/7b/13):  A_f = W - p0 dV + A_L + I_cyl + dA_cyl + B_ex - B_in;
* compressor (adiabatic, ambient air in at the dead state):  W_c = B_2 + I_c,
  W_c = dm (h_2 - h_0),  I_c = T0 dm (s_2 - s_0)  (Gouy-Stodola);
* aftercooler (heat Q_ac to the coolant at T_w):  B_2 = B_ac + Q_ac (1 - T0/T_w) + I_ac,
  I_ac = T0 [dm (s_ac - s_2) + Q_ac / T_w]; the availability Q_ac (1 - T0/T_w) given to the coolant is lost;
* intake manifold (rigid):  B_ac = B_in,cyl + dA_im + I_im  (I_im the balance residual: mixing of back-flows,
  and the lag of the Jacobi schedule); B_in,cyl is what the manifold took in the block: the cylinders' block
  k-1 flows, and with the air path's flow prediction (sim_core.airpath.flow_predictor) less the prediction
  taken in block k-1 plus that of block k, the flows of one engine cycle earlier (the same for the exhaust);
* exhaust manifold (heat q = h_A (T_e - T0) to ambient):  B_ex,cyl = B_t,in + q (1 - T0/T_e) + dA_em + I_em;
* turbine (adiabatic, to p0):  B_t,in = B_amb + W_t + I_t,  W_t = dm eta_t dh_is,  h_out = h_e - eta_t dh_is,
  I_t = T0 dm (s_out - s_e);  B_amb is the **exhaust to ambient**;
* T/C shaft:  eta_m W_t = W_c + d(1/2 G_tc w^2);  the bearing loss (1 - eta_m) W_t is an irreversibility;
* engine shaft:  W' + W_i' = W_b + W_f + d(1/2 G w^2),  W' = sum of the cylinders' p dV work and W_i' the
  reciprocating inertia work of block k-1 (what the shaft receives in block k; with the dyno's torque prediction
  less the prediction taken in block k-1 plus that of block k, as for the manifolds), W_b = sum T_L dtheta the
  brake, W_f = sum T_fr dtheta the friction (as the shaft applied it); with the speed held (steady runs) the
  dyno's hold work is part of W_b.

Adding them gives the plant balance of an engine cycle (720 deg of engine angle),

    a_fch m_inj = W_b + W_f + A_L + q_em (1 - T0/T_e) + Q_ac (1 - T0/T_w) + B_amb + a_fch m_f,exh
                  + (I_cyl + I_im + I_em + I_c + I_ac + I_t + (1 - eta_m) W_t) + dA_stored,

dA_stored = dA_cyl + dA_im + dA_em + d(KE_tc) + d(KE_shaft) - W_i' - p0 dV_cyl + a_fch dm_fuel,stored
+ the change of the flows "in flight" (cylinder work and manifold flows of the last block, applied by the
shaft and the air path one block later, less what the air path took ahead), zero at steady state.  With the
flow prediction a cycle is reported only if the records of one engine cycle and one block before it were fed
(or are the block ``prev``: ``Plant.record_lead``).  m_f,exh is the fuel neither burned nor left in
the cylinders (fuel that leaves with the exhaust, 0 when the cylinder keeps it); its chemical availability
leaves with the exhaust.  ``closure`` = left side - right side: it checks that the terms, computed from
different records (cylinder, air path, shaft), are consistent; the entropy-route I of the compressor,
aftercooler and turbine make it check their first law too.  Reported in % of a_fch m_inj.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from sim_core.cycle_predictor import CYCLE_DEG, predicted
from sim_core.airpath.turbine import isentropic_drop
from sim_core.properties.thermo import mix_cp, mix_h, mix_r, mix_s, temperature_from_h
from sim_core.records import N_CYLINDERS
from sim_core.second_law.availability import AvailabilityAnalyser
from sim_core.second_law.terms import (DeadState, flow_availability, fuel_chemical_availability, state_functions,
                                       stream_dead_gibbs)

DEG = math.pi / 180.0
# dry air by mass as the air path takes it in (sim_core.airpath.turbocharger.AIR_Y)
AIR_Y = np.array([0.2314, 0.7686, 0.0, 0.0])

# the J terms of one engine cycle; each gives <name>_pct (% of the injected fuel availability)
LOSS_TERMS = ("brake_work", "friction", "heat_loss", "exhaust_manifold_heat_loss", "aftercooler_heat",
              "exhaust_to_ambient", "exhaust_fuel_chemical")
IRREVERSIBILITY_TERMS = ("cylinder_irreversibility", "intake_manifold_irreversibility",
                         "exhaust_manifold_irreversibility", "compressor_irreversibility",
                         "aftercooler_irreversibility", "turbine_irreversibility", "turbocharger_friction")
STORED_TERMS = ("cylinder_stored_change", "intake_manifold_stored_change", "exhaust_manifold_stored_change",
                "turbocharger_kinetic_change", "shaft_kinetic_change", "fuel_stored_change", "in_flight_change")
OTHER_TERMS = ("fuel_availability_burned", "indicated_work", "exhaust", "intake_flow_availability",
               "compressor_work", "turbine_work", "dyno_hold_work", "compressor_irreversibility_balance",
               "aftercooler_irreversibility_balance", "turbine_irreversibility_balance",
               "intake_manifold_energy_residual", "exhaust_manifold_energy_residual")
PCT_TERMS = LOSS_TERMS + IRREVERSIBILITY_TERMS + STORED_TERMS + OTHER_TERMS + (
    "plant_irreversibility", "stored_change", "closure")


@dataclass(frozen=True)
class PlantBalanceParams:
    """What the plant balance needs of the configuration: the ambient (dead state), manifold volumes, the
    exhaust manifold's heat-loss coefficient, the coolant temperature, the T/C mechanical efficiency and
    inertia, and the engine shaft inertia."""

    ambient_p_pa: float
    ambient_t_k: float
    intake_volume_m3: float
    exhaust_volume_m3: float
    exhaust_heat_loss_w_per_k: float
    coolant_t_k: float
    mechanical_efficiency: float
    tc_inertia_kg_m2: float
    shaft_inertia_kg_m2: float
    flow_prediction: bool = False       # the air path's (sim_core.airpath.flow_predictor)
    torque_prediction: bool = False     # the engine shaft's (sim_core.drivetrain.dyno)

    @classmethod
    def from_engine(cls, engine) -> "PlantBalanceParams":
        tc, dyno = engine["turbocharger"], engine["dyno"]
        return cls(tc.ambient_p_pa, tc.ambient_t_k, tc.intake_volume_m3, tc.exhaust_volume_m3,
                   tc.exhaust_heat_loss_w_per_k, tc.aftercooler.coolant_t_k, tc.mechanical_efficiency,
                   tc.tc_inertia_kg_m2, dyno.inertia_kg_m2, tc.flow_prediction, dyno.torque_prediction)

    @property
    def dead(self) -> DeadState:
        return DeadState(p0_pa=self.ambient_p_pa, t0_k=self.ambient_t_k)


@njit(cache=True)
def _airpath_terms(dts, te0, pe0, ye0, o_t2, o_tac, o_pr, o_mc, pi0, o_mt, o_etat, p0, t0, y_air, tw, hae, out):
    """Per degree: out[:, k] = W_c, B_2, I_c, Q_ac, B_ac, I_ac, W_t, B_t,in (thermal part, without G0),
    B_amb (same), I_t, q_em, dm_t, H into the intake manifold, H out of the exhaust manifold."""
    h0 = mix_h(t0, y_air)
    s0 = mix_s(t0, p0, y_air)
    for j in range(dts.shape[0]):
        dt = dts[j]
        # compressor and aftercooler (air)
        dmc = o_mc[j] * dt
        h2 = mix_h(o_t2[j], y_air)
        s2 = mix_s(o_t2[j], o_pr[j] * p0, y_air)
        hac = mix_h(o_tac[j], y_air)
        sac = mix_s(o_tac[j], pi0[j], y_air)
        q_ac = dmc * (h2 - hac)
        out[j, 0] = dmc * (h2 - h0)
        out[j, 1] = dmc * (h2 - h0 - t0 * (s2 - s0))
        out[j, 2] = t0 * dmc * (s2 - s0)
        out[j, 3] = q_ac
        out[j, 4] = dmc * (hac - h0 - t0 * (sac - s0))
        out[j, 5] = t0 * (dmc * (sac - s2) + q_ac / tw)
        # turbine (exhaust gas at the manifold state at the start of the degree)
        ye = ye0[j]
        dmt = o_mt[j] * dt
        re = mix_r(ye)
        cpe = mix_cp(te0[j], ye)
        gam = cpe / (cpe - re)
        dh_t = isentropic_drop(te0[j], cpe, gam, pe0[j], p0)
        he = mix_h(te0[j], ye)
        se = mix_s(te0[j], pe0[j], ye)
        hout = he - o_etat[j] * dh_t
        tout = temperature_from_h(hout, ye, te0[j] - o_etat[j] * dh_t / cpe)
        sout = mix_s(tout, p0, ye)
        out[j, 6] = dmt * o_etat[j] * dh_t
        out[j, 7] = dmt * (he - t0 * se)
        out[j, 8] = dmt * (hout - t0 * sout)
        out[j, 9] = t0 * dmt * (sout - se)
        out[j, 10] = hae * (te0[j] - t0) * dt
        out[j, 11] = dmt
        out[j, 12] = dmc * hac
        out[j, 13] = dmt * he


def _start_rows(prev_last: np.ndarray, cur: np.ndarray) -> np.ndarray:
    """The value at the start of each degree: the previous block's last sample, then the block's own."""
    return np.concatenate([np.atleast_1d(prev_last)[-1:] if prev_last.ndim == cur.ndim else prev_last[None],
                           cur[:-1]])


class PlantBalance:
    """Plant-wide availability balance per engine cycle (module docstring), fed the block outputs in order.

    ``start(prev, t_before, initial)``: ``prev`` (an object with ``.cylinders``, ``.air``, ``.shaft``: the block
    before the first one fed; its last samples are the start states), ``t_before``, the shaft time at the end
    of the block before ``prev`` (None if unknown), and ``initial``: ``prev`` is the components'
    ``initial_output()`` (no increments; the air path then times its first block by 1 deg / omega, as
    ``AirPath`` does, and the first cycle is reported).  Otherwise the cycle in progress at the start only
    leads in.
    ``feed(block, rates=None)`` returns the balances (dicts) of the engine cycles completed by the block;
    ``rates`` may give the cylinders' per-degree ``CylinderTerms`` of the block if already computed (the
    analyser node does), else the balance's own cylinder analysers compute them.  Only cycles fed whole
    (from a 720-deg boundary, every degree's duration known) are reported.
    """

    def __init__(self, params: PlantBalanceParams, a_fch: float | None = None):
        self.p = params
        self.dead = params.dead
        self.a_fch = fuel_chemical_availability() if a_fch is None else float(a_fch)
        self._g0_air = float(stream_dead_gibbs(AIR_Y, self.dead)[0])
        self.analysers = {}
        self.prev = None

    def start(self, prev, t_before: float | None = None, initial: bool = False) -> None:
        self.prev = prev
        self._t_before = t_before
        self._initial = bool(initial)
        self.analysers = {int(c.cylinder): AvailabilityAnalyser(self.dead, self.a_fch, initial=c)
                          for c in prev.cylinders}
        # (W, W_i, B_in, B_ex, H_in, H_ex) of the cylinders per block start [deg], for the shaft's and the air
        # path's predictions (which take them one engine cycle later); prev's from its own records
        n = len(prev.shaft.time_s)
        self._cyl_terms = {_block_start(prev.shaft, n): (0.0,) * 6 if self._initial else _record_terms(
            prev.cylinders, self.dead)}
        # (W, W_i, B_in, B_ex, H_in, H_ex) of the last block fed: zero for the initial outputs (they carry no
        # increments), unknown for a block of a run (the cycle it ends in is then not reported)
        self._prev_cyl = (0.0,) * 6 if self._initial else None
        self._acc = None
        self._begin_if_boundary(prev)

    def _begin_if_boundary(self, block) -> None:
        theta = float(block.shaft.crank_angle_deg[-1])
        durations_known = self._t_before is not None or self._initial
        if int(round(theta)) % 720 == 0 and durations_known and self._prev_cyl is not None:
            self._acc = dict.fromkeys(LOSS_TERMS + IRREVERSIBILITY_TERMS + STORED_TERMS + OTHER_TERMS, 0.0)
            self._acc.update(fuel_availability_injected=0.0, start_deg=theta, start_time_s=float(
                block.shaft.time_s[-1]))

    def _durations(self, shaft_prev) -> np.ndarray:
        t = np.asarray(shaft_prev.time_s, dtype=np.float64)
        if self._initial:
            return np.full(self._n, DEG / float(shaft_prev.speed_rad_s[-1]))
        if self._t_before is None:
            return np.full(t.shape[0], math.nan)
        return np.diff(t, prepend=self._t_before)

    def feed(self, block, rates=None) -> list[dict]:
        if self.prev is None:
            raise ValueError("PlantBalance.feed before start()")
        prev, p, dead = self.prev, self.p, self.dead
        t0, p0 = dead.t0_k, dead.p0_pa
        self._n = n = len(block.shaft.time_s)
        # --- cylinders (this block's own increments)
        if rates is None:
            rates = [self.analysers[int(c.cylinder)].feed(c)[0] for c in block.cylinders]
        fuel_inj = burned = work_avail = w_ind = heat = irr = d_a = b_in = b_ex = w_inert = h_in = h_ex = 0.0
        d_fuel_store = 0.0
        for c, r, cp in zip(block.cylinders, rates, prev.cylinders):
            fuel_inj += float(np.sum(c.fuel_injected_kg))
            burned += float(np.sum(c.main_fuel_burned_kg) + np.sum(c.pre_fuel_burned_kg))
            work_avail += -float(r.main.work.sum())
            w_ind += float(np.sum(c.work_j))
            heat += -float(r.total("heat").sum())
            irr += float(r.total("irreversibility").sum())
            d_a += float(r.total("control_volume").sum())
            b_in += float(r.intake_flow.sum())
            b_ex += float(r.exhaust_flow.sum())
            h_in += float(np.sum(c.intake_enthalpy_j))
            h_ex += float(np.sum(c.exhaust_enthalpy_j))
            w_inert += float(np.sum(c.inertia_torque_nm)) * DEG
            d_fuel_store += _stored_fuel(c) - _stored_fuel(cp)
        fuel_exh = fuel_inj - burned - d_fuel_store       # neither burned nor kept: left with the exhaust
        cur_cyl = (w_ind, w_inert, b_in, b_ex, h_in, h_ex)
        start = _block_start(block.shaft, n)
        applied = self._applied(start, n)
        self._cyl_terms[start] = cur_cyl
        for key in [k for k in self._cyl_terms if k < start - CYCLE_DEG]:
            del self._cyl_terms[key]
        # --- air path of this block (it applied the cylinders' increments of the previous block)
        air, ap = block.air, prev.air
        dts = self._durations(prev.shaft)
        te0 = _start_rows(np.asarray(ap.exhaust_t_k), np.asarray(air.exhaust_t_k))
        pe0 = np.asarray(air.turbine_inlet_p_pa, dtype=np.float64)
        ye0 = np.ascontiguousarray(_start_rows(np.asarray(ap.exhaust_y)[-1], np.asarray(air.exhaust_y)))
        pi0 = _start_rows(np.asarray(ap.intake_p_pa), np.asarray(air.intake_p_pa))
        out = np.zeros((n, 14))
        f = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
        _airpath_terms(f(dts), f(te0), f(pe0), ye0, f(air.compressor_outlet_t_k), f(air.aftercooler_outlet_t_k),
                       f(air.compressor_pressure_ratio), f(air.compressor_mass_flow_kg_s), f(pi0),
                       f(air.turbine_mass_flow_kg_s), f(air.turbine_efficiency), p0, t0, AIR_Y, p.coolant_t_k,
                       p.exhaust_heat_loss_w_per_k, out)
        g0e = stream_dead_gibbs(ye0, dead)           # per kg of the exhaust gas
        w_c, b_2, i_c, q_ac, b_ac, i_ac = (float(out[:, k].sum()) for k in range(6))
        w_t, i_t, q_em = float(out[:, 6].sum()), float(out[:, 9].sum()), out[:, 10]
        b_tin = float((out[:, 7] - out[:, 11] * g0e).sum())
        b_amb = float((out[:, 8] - out[:, 11] * g0e).sum())
        a_q_em = float((q_em * (1.0 - t0 / te0)).sum())
        a_q_ac = q_ac * (1.0 - t0 / p.coolant_t_k)
        a_im, u_im = self._manifold_a(ap, air, "intake", p.intake_volume_m3)
        a_em, u_em = self._manifold_a(ap, air, "exhaust", p.exhaust_volume_m3)
        # what the manifolds took of the cylinders' flows in this block (unknown: the cycle is not reported)
        recv_w, recv_wi, prev_b_in, prev_b_ex, prev_h_in, prev_h_ex = (0.0,) * 6 if applied is None else applied
        # first law of the manifolds (rigid): dU = H in - H out - Q; its residual checks the flows and the heat
        e_im = float(out[:, 12].sum()) - prev_h_in - u_im
        e_em = prev_h_ex - float(out[:, 13].sum()) - float(q_em.sum()) - u_em
        i_im = b_ac - prev_b_in - a_im
        i_em = prev_b_ex - b_tin - a_q_em - a_em
        w_tc = np.concatenate([np.asarray(ap.tc_speed_rad_s)[-1:], np.asarray(air.tc_speed_rad_s)])
        d_ke_tc = 0.5 * p.tc_inertia_kg_m2 * float(w_tc[-1] ** 2 - w_tc[0] ** 2)
        f_tc = (1.0 - p.mechanical_efficiency) * w_t
        # --- engine shaft (it received the cylinders' torques of the previous block, with the torque prediction
        # less what it took ahead then, plus this block's prediction: recv_w, recv_wi)
        sh = block.shaft
        w = np.concatenate([np.asarray(prev.shaft.speed_rad_s)[-1:], np.asarray(sh.speed_rad_s)])
        d_ke = 0.5 * p.shaft_inertia_kg_m2 * float(w[-1] ** 2 - w[0] ** 2)
        w_load = float(np.sum(sh.load_torque_nm)) * DEG
        w_fric = float(np.sum(sh.friction_torque_nm)) * DEG
        w_hold = float(np.sum(sh.engine_torque_nm) - np.sum(sh.friction_torque_nm) - np.sum(sh.load_torque_nm)) \
            * DEG - d_ke
        in_flight = ((w_ind - recv_w) + (b_ex - prev_b_ex) - (b_in - prev_b_in)) if applied is not None else math.nan
        # --- accumulate
        done = []
        if self._acc is not None:
            a = self._acc
            if not np.all(np.isfinite(dts)) or applied is None:
                self._acc = None
            else:
                terms = {
                    "fuel_availability_injected": self.a_fch * fuel_inj,
                    "fuel_availability_burned": self.a_fch * burned,
                    "brake_work": w_load + w_hold, "dyno_hold_work": w_hold, "friction": w_fric,
                    "heat_loss": heat, "exhaust_manifold_heat_loss": a_q_em, "aftercooler_heat": a_q_ac,
                    "exhaust_to_ambient": b_amb, "exhaust_fuel_chemical": self.a_fch * fuel_exh,
                    "cylinder_irreversibility": irr, "intake_manifold_irreversibility": i_im,
                    "exhaust_manifold_irreversibility": i_em, "compressor_irreversibility": i_c,
                    "aftercooler_irreversibility": i_ac, "turbine_irreversibility": i_t,
                    "turbocharger_friction": f_tc,
                    "cylinder_stored_change": d_a - (w_ind - work_avail),
                    "intake_manifold_stored_change": a_im, "exhaust_manifold_stored_change": a_em,
                    "turbocharger_kinetic_change": d_ke_tc, "shaft_kinetic_change": d_ke - recv_wi,
                    "fuel_stored_change": self.a_fch * d_fuel_store, "in_flight_change": in_flight,
                    "indicated_work": w_ind, "exhaust": b_ex, "intake_flow_availability": b_in,
                    "compressor_work": w_c, "turbine_work": w_t,
                    "compressor_irreversibility_balance": w_c - b_2,
                    "aftercooler_irreversibility_balance": b_2 - b_ac - a_q_ac,
                    "turbine_irreversibility_balance": b_tin - b_amb - w_t,
                    "intake_manifold_energy_residual": e_im, "exhaust_manifold_energy_residual": e_em,
                }
                for k, v in terms.items():
                    a[k] += v
        self._prev_cyl = cur_cyl
        self._t_before = float(prev.shaft.time_s[-1])
        self._initial = False
        self.prev = block
        theta = float(block.shaft.crank_angle_deg[-1])
        if int(round(theta)) % 720 == 0:
            if self._acc is not None:
                done.append(self._finish(self._acc, theta, float(block.shaft.time_s[-1])))
            self._acc = None
            self._begin_if_boundary(block)
        return done

    def _ahead(self, start: int, n: int):
        """(W, W_i, B_in, B_ex, H_in, H_ex) the shaft and the air path took ahead of the cylinders in the block
        of ``n`` degrees starting at ``start`` (their predictions: the cylinders' of one engine cycle earlier;
        zero where a component or the block size does not predict); None if they were not fed."""
        on = (self.p.torque_prediction,) * 2 + (self.p.flow_prediction,) * 4
        if not (any(on) and predicted(start, n)):
            return (0.0,) * 6
        earlier = self._cyl_terms.get(start - CYCLE_DEG)
        return None if earlier is None else tuple(x if o else 0.0 for x, o in zip(earlier, on))

    def _applied(self, start: int, n: int):
        """(W, W_i, B_in, B_ex, H_in, H_ex) the shaft and the manifolds took in the block starting at ``start``:
        the previous block's, less the prediction they took ahead then, plus this block's
        (sim_core.cycle_predictor); None if a part is unknown."""
        before, ahead_then, ahead_now = self._prev_cyl, self._ahead(start - n, n), self._ahead(start, n)
        if before is None or ahead_then is None or ahead_now is None:
            return None
        return tuple(x - a + b for x, a, b in zip(before, ahead_then, ahead_now))

    def _manifold_a(self, ap, air, which: str, volume: float) -> tuple[float, float]:
        """(A(end) - A(start), U(end) - U(start)) of a rigid manifold over the block, from its (T, p, Y)
        samples (m = Y p V / (R T))."""
        t = np.array([getattr(ap, f"{which}_t_k")[-1], getattr(air, f"{which}_t_k")[-1]], dtype=np.float64)
        pr = np.array([getattr(ap, f"{which}_p_pa")[-1], getattr(air, f"{which}_p_pa")[-1]], dtype=np.float64)
        y = np.array([getattr(ap, f"{which}_y")[-1], getattr(air, f"{which}_y")[-1]], dtype=np.float64)
        r = np.array([mix_r(np.ascontiguousarray(row)) for row in y])
        m = y * (pr * volume / (r * t))[:, None]
        u, s, g0 = state_functions(t, pr, m, self.dead)
        a = u + self.dead.p0_pa * volume - self.dead.t0_k * s - g0
        return float(a[1] - a[0]), float(u[1] - u[0])

    def _finish(self, acc: dict, end_deg: float, end_time_s: float) -> dict:
        out = {"start_deg": acc.pop("start_deg"), "end_deg": end_deg, "start_time_s": acc.pop("start_time_s"),
               "end_time_s": end_time_s}
        out.update({f"{k}_j": v for k, v in acc.items()})
        out["plant_irreversibility_j"] = sum(acc[k] for k in IRREVERSIBILITY_TERMS)
        out["stored_change_j"] = sum(acc[k] for k in STORED_TERMS)
        out["closure_j"] = (acc["fuel_availability_injected"] - sum(acc[k] for k in LOSS_TERMS)
                            - out["plant_irreversibility_j"] - out["stored_change_j"])
        fuel = acc["fuel_availability_injected"]
        for k in PCT_TERMS:
            out[f"{k}_pct"] = 100.0 * out[f"{k}_j"] / fuel if fuel else math.nan
        return out


def _block_start(shaft, n: int) -> int:
    """Engine angle [deg] at which a block of n degrees ending at the shaft record's last sample started."""
    return int(round(float(shaft.crank_angle_deg[-1]))) - n


def _record_terms(cylinders, dead: DeadState) -> tuple[float, ...]:
    """(W, W_i, B_in, B_ex, H_in, H_ex) of one block from the cylinders' records: p dV and reciprocating inertia
    work, and the valve flows' availability (Eq. 12) and enthalpy."""
    w = w_i = b_in = b_ex = h_in = h_ex = 0.0
    for c in cylinders:
        w += float(np.sum(c.work_j))
        w_i += float(np.sum(c.inertia_torque_nm)) * DEG
        n = len(c.intake_enthalpy_j)
        b_in += float(flow_availability(np.reshape(c.intake_mass_kg, (n, -1)), c.intake_enthalpy_j,
                                        c.intake_entropy_j_per_k, dead).sum())
        b_ex += float(flow_availability(np.reshape(c.exhaust_mass_kg, (n, -1)), c.exhaust_enthalpy_j,
                                        c.exhaust_entropy_j_per_k, dead).sum())
        h_in += float(np.sum(c.intake_enthalpy_j))
        h_ex += float(np.sum(c.exhaust_enthalpy_j))
    return w, w_i, b_in, b_ex, h_in, h_ex


def _stored_fuel(c) -> float:
    """Fuel held in a cylinder (liquid + prepared, both chambers) at the end of a record [kg]."""
    return float(c.main_fuel_liquid_kg[-1] + c.main_fuel_prepared_kg[-1] + c.pre_fuel_liquid_kg[-1]
                 + c.pre_fuel_prepared_kg[-1])


def balance_blocks(blocks, params: PlantBalanceParams, prev=None, t_before: float | None = None,
                   a_fch: float | None = None, initial: bool = False) -> list[dict]:
    """Balances of the complete engine cycles of ``blocks`` (in order). Without ``prev`` the first block only
    gives the start state (and the cycle it ends in needs the block before it for its durations);
    ``initial``: ``prev`` is the components' initial outputs (``PlantBalance.start``)."""
    blocks = list(blocks)
    bal = PlantBalance(params, a_fch)
    if prev is None:
        if not blocks:
            return []
        prev, blocks = blocks[0], blocks[1:]
    bal.start(prev, t_before, initial)
    out = []
    for b in blocks:
        out.extend(bal.feed(b))
    return out


class BlockParts:
    """The block outputs a plant balance reads (``cylinders``, ``air``, ``shaft``)."""

    __slots__ = ("cylinders", "air", "shaft")

    def __init__(self, cylinders, air, shaft):
        self.cylinders, self.air, self.shaft = cylinders, air, shaft


def blocks_from_per_degree(pd: dict, block_deg: int) -> list:
    """Split the per-degree arrays of a run directory (``results.npz``: ``shaft.<f>``, ``air.<f>``,
    ``cyl<i>.<f>``) back into blocks of ``block_deg`` degrees."""
    from dataclasses import fields

    from sim_core.records import AirPathOutput, CylinderOutput, ShaftOutput

    n = len(pd["shaft.time_s"])
    if block_deg < 1 or n % block_deg:
        raise ValueError(f"block_deg = {block_deg!r}: the {n} recorded degrees are not whole blocks")

    def rec(cls, prefix, sl, **extra):
        kw = dict(extra)
        for f in fields(cls):
            key = f"{prefix}.{f.name}"
            if key in pd:
                kw[f.name] = pd[key][sl]
        return cls(**kw)

    out = []
    for k in range(n // block_deg):
        sl = slice(k * block_deg, (k + 1) * block_deg)
        cyls = [rec(CylinderOutput, f"cyl{i}", sl, cylinder=i) for i in range(1, N_CYLINDERS + 1)]
        out.append(BlockParts(cyls, rec(AirPathOutput, "air", sl), rec(ShaftOutput, "shaft", sl)))
    return out


def balance_of_plant_records(plant, engine) -> list[dict]:
    """Plant balances of the engine cycles a ``Plant`` recorded (``record_cycles``; the first recorded cycle
    only leads in, so ``record_cycles`` >= 2 gives ``record_cycles`` - 1 balances)."""
    return balance_blocks(plant.recorded_blocks(), PlantBalanceParams.from_engine(engine), prev=plant.record_lead)


def lead_block_from_per_degree(pd: dict, block_deg: int):
    """The block before the recorded cycles from a run's per-degree arrays (``lead.*``, written with
    results.npz by ``Plant.record_lead_per_degree``), or None."""
    lead = {k[len("lead."):]: v for k, v in pd.items() if k.startswith("lead.")}
    return blocks_from_per_degree(lead, block_deg)[0] if lead else None


def balance_of_plant_trace(plant, engine) -> list[dict]:
    """Plant balances of the engine cycles since ``Plant.start_trace()`` (the first one only leads in, as
    on the node graph, whose analyser starts from the same block)."""
    prev, blocks = plant.trace_blocks()
    if prev is None or not blocks:
        return []
    return balance_blocks(blocks, PlantBalanceParams.from_engine(engine), prev=prev)


def balance_from_terms(start_deg: float, end_deg: float, terms_j: dict) -> dict:
    """A balance dict from its J terms (``name`` -> J, e.g. a PlantAvailabilityCycle's names/values_j):
    the ``*_pct`` recomputed from them exactly as ``PlantBalance`` does."""
    out = {"start_deg": float(start_deg), "end_deg": float(end_deg)}
    out.update({f"{k}_j": float(v) for k, v in terms_j.items()})
    fuel = out.get("fuel_availability_injected_j", 0.0)
    for k in PCT_TERMS:
        if f"{k}_j" in out:
            out[f"{k}_pct"] = 100.0 * out[f"{k}_j"] / fuel if fuel else math.nan
    return out


def engine_cycle_rows(balances: list[dict]) -> list[dict]:
    """Balances as table rows: the engine cycle index first (start angle / 720), the angles, every J term and
    its ``*_pct`` -- the same columns and values whether the balance was computed here or carried by a
    PlantAvailabilityCycle message (``balance_from_terms``)."""
    rows = []
    for b in balances:
        canon = balance_from_terms(b["start_deg"], b["end_deg"], {k[:-2]: v for k, v in b.items() if k.endswith("_j")})
        rows.append({"cycle": int(round(b["start_deg"] / 720.0)), **canon})
    return rows


def validate_balance(bal: dict, closure_pct: float = 0.1) -> list[str]:
    """Failed checks of a plant balance: |closure| <= ``closure_pct`` % of the fuel availability; every
    irreversibility >= 0; each of compressor, aftercooler and turbine: its balance and entropy routes agree;
    the manifolds' first-law residuals <= ``closure_pct`` % of the fuel availability."""
    fails = []
    for k in ("intake_manifold_energy_residual", "exhaust_manifold_energy_residual"):
        if not abs(bal[f"{k}_pct"]) <= closure_pct:
            fails.append(f"|{k}_pct| = {abs(bal[f'{k}_pct']):.3g} > {closure_pct}")
    if not abs(bal["closure_pct"]) <= closure_pct:
        fails.append(f"|closure_pct| = {abs(bal['closure_pct']):.3g} > {closure_pct}")
    for k in IRREVERSIBILITY_TERMS:
        if not bal[f"{k}_j"] >= 0.0:
            fails.append(f"{k}_j = {bal[f'{k}_j']:.4g} < 0")
    for k in ("compressor", "aftercooler", "turbine"):
        a, b = bal[f"{k}_irreversibility_j"], bal[f"{k}_irreversibility_balance_j"]
        if not abs(a - b) <= 1e-6 * max(abs(bal["fuel_availability_injected_j"]), 1.0):
            fails.append(f"{k}: entropy route {a:.6g} J vs balance {b:.6g} J")
    return fails


__all__ = ["PlantBalance", "PlantBalanceParams", "balance_blocks", "validate_balance", "blocks_from_per_degree",
           "lead_block_from_per_degree", "balance_of_plant_records", "balance_of_plant_trace", "BlockParts",
           "engine_cycle_rows", "balance_from_terms", "LOSS_TERMS", "IRREVERSIBILITY_TERMS", "STORED_TERMS",
           "PCT_TERMS", "N_CYLINDERS"]
