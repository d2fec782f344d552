"""Closure checks and cycle summaries computed from CylinderOutput records only (no model internals).

Mass:  Σ intake − Σ exhaust − Δ(m_main + m_pre) + Σ fuel burned = 0  (burned fuel joins the gas phase).
First law per chamber (absolute enthalpies and internal energies, thermo.mix_u at the recorded T):
    main:  ΔU_m = H_in − H_ex + H_th − Q_m − W + h_f m_fb,m
    pre:   ΔU_p = −H_th − Q_p + h_f m_fb,p
Residuals are reported relative to the throughput (mass) and to the fuel energy LHV · m_injected.
"""
from __future__ import annotations

import numpy as np

from sim_core.properties import thermo
from sim_core.records import CylinderOutput


def chamber_u(t_k: np.ndarray, m_kg: np.ndarray) -> np.ndarray:
    """Absolute internal energy [J] of each sample from T and the species masses (K,4)."""
    return np.array([thermo.mix_u(float(t), np.ascontiguousarray(m)) for t, m in zip(t_k, m_kg)])


def closure(rec: CylinderOutput, i0: int, i1: int) -> dict:
    """Mass and first-law residuals over samples (i0, i1] (increments of samples i0+1 … i1)."""
    sl = slice(i0 + 1, i1 + 1)
    m0 = rec.main_mass_kg[i0].sum() + rec.pre_mass_kg[i0].sum()
    m1 = rec.main_mass_kg[i1].sum() + rec.pre_mass_kg[i1].sum()
    m_in = rec.intake_mass_kg[sl].sum()
    m_out = rec.exhaust_mass_kg[sl].sum()
    fb_m = rec.main_fuel_burned_kg[sl].sum()
    fb_p = rec.pre_fuel_burned_kg[sl].sum()
    mass_res = m_in - m_out + fb_m + fb_p - (m1 - m0)
    u_m = chamber_u(rec.main_t_k[[i0, i1]], rec.main_mass_kg[[i0, i1]])
    u_p = chamber_u(rec.pre_t_k[[i0, i1]], rec.pre_mass_kg[[i0, i1]])
    hf = thermo.FUEL_H_J_PER_KG
    h_in, h_ex, h_th = rec.intake_enthalpy_j[sl].sum(), rec.exhaust_enthalpy_j[sl].sum(), rec.throat_enthalpy_j[sl].sum()
    q_m, q_p, w = rec.main_heat_j[sl].sum(), rec.pre_heat_j[sl].sum(), rec.work_j[sl].sum()
    res_m = h_in - h_ex + h_th - q_m - w + hf * fb_m - (u_m[1] - u_m[0])
    res_p = -h_th - q_p + hf * fb_p - (u_p[1] - u_p[0])
    inj = rec.fuel_injected_kg[sl].sum()
    fuel_pool0 = (rec.main_fuel_liquid_kg[i0] + rec.main_fuel_prepared_kg[i0] + rec.pre_fuel_liquid_kg[i0]
                  + rec.pre_fuel_prepared_kg[i0])
    fuel_pool1 = (rec.main_fuel_liquid_kg[i1] + rec.main_fuel_prepared_kg[i1] + rec.pre_fuel_liquid_kg[i1]
                  + rec.pre_fuel_prepared_kg[i1])
    exhausted = rec.fuel_unburned_exhausted_kg[sl].sum()     # unburned at EVO, gone with the exhaust
    fuel_res = inj - fb_m - fb_p - exhausted - (fuel_pool1 - fuel_pool0)
    return {"fuel_unburned_exhausted_kg": exhausted,"mass_residual_kg": mass_res, "mass_throughput_kg": m_in + max(m1, m0),
            "main_energy_residual_j": res_m, "pre_energy_residual_j": res_p,
            "energy_throughput_j": float(sum(np.abs(a[sl]).sum() for a in (
                rec.intake_enthalpy_j, rec.exhaust_enthalpy_j, rec.throat_enthalpy_j, rec.main_heat_j,
                rec.pre_heat_j, rec.work_j))),
            "fuel_energy_j": thermo.LHV_J_PER_KG * inj, "fuel_residual_kg": fuel_res,
            "work_j": w, "heat_main_j": q_m, "heat_pre_j": q_p, "fuel_injected_kg": inj,
            "fuel_burned_main_kg": fb_m, "fuel_burned_pre_kg": fb_p}


def _phi_at(phi, cum, level):
    i = int(np.searchsorted(cum, level))
    return float(phi[i]) if i < len(phi) else float("nan")


def cycle_summary(rec: CylinderOutput, i0: int, i1: int, swept_m3: float) -> dict:
    """Performance figures of the cycle (i0, i1]: imep, indicated efficiency, heat-loss share, peaks."""
    c = closure(rec, i0, i1)
    sl = slice(i0 + 1, i1 + 1)
    phi = rec.crank_angle_deg[sl].copy()
    # unwrap: a cycle record runs phi 1 ... 719, 0 (the final sample closes the cycle at 720)
    wrap = np.flatnonzero(np.diff(phi) < 0.0)
    if wrap.size:
        phi[wrap[0] + 1:] += 720.0
    fb = rec.main_fuel_burned_kg[sl] + rec.pre_fuel_burned_kg[sl]
    cum = np.cumsum(fb)
    tot = cum[-1] if cum[-1] > 0 else 1.0
    fe = c["fuel_energy_j"] if c["fuel_energy_j"] > 0 else np.nan
    out = dict(c)
    out.update({
        "imep_bar": c["work_j"] / swept_m3 * 1e-5,
        "eta_indicated": c["work_j"] / fe,
        "heat_loss_fraction": (c["heat_main_j"] + c["heat_pre_j"]) / fe,
        "pre_heat_share": c["heat_pre_j"] / max(c["heat_main_j"] + c["heat_pre_j"], 1e-30),
        "pmax_main_bar": rec.main_p_pa[sl].max() * 1e-5,
        "pmax_main_phi": float(phi[np.argmax(rec.main_p_pa[sl])]),
        "pmax_pre_bar": rec.pre_p_pa[sl].max() * 1e-5,
        "tmax_main_k": rec.main_t_k[sl].max(), "tmax_pre_k": rec.pre_t_k[sl].max(),
        "burned_fraction_by_260": float(cum[phi <= 260.0][-1] / tot) if np.any(phi <= 260.0) else np.nan,
        "phi_burn_10": _phi_at(phi, cum, 0.1 * tot),
        "phi_burn_50": _phi_at(phi, cum, 0.5 * tot),
        "phi_burn_90": _phi_at(phi, cum, 0.9 * tot),
        "pre_burn_share": c["fuel_burned_pre_kg"] / max(c["fuel_burned_pre_kg"] + c["fuel_burned_main_kg"], 1e-30),
        "air_in_kg": rec.intake_mass_kg[sl].sum(),
        "fmep_bar": (rec.friction_torque_nm[sl].sum() * np.pi / 180.0) / swept_m3 * 1e-5,
    })
    return out
