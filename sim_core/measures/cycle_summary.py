"""Per engine cycle (720 degrees of engine angle) test-bed summary from the block outputs.

The quantities a test-bed engineer logs per cycle: cycle-mean speed, imep (net indicated, from the cylinders'
pdV work), torque = cycle mean of engine (gas + inertia) - friction torque of the cylinders (Eq. 5 terms; the
brake torque at steady state), bmep, power, bsfc,
boost (absolute intake manifold pressure), T/C speed, rack, brake load, per-cylinder imep, fuel and peak
pressures. Used by the in-process plant and by the daq node, so both report the same numbers.
"""
from __future__ import annotations

import math

import numpy as np

from sim_core.records import N_CYLINDERS
from sim_core.units import RPM_PER_RAD_S


def summarize_cycle(blocks, start_time_s: float, swept_volume_m3: float, full_load_fraction=None) -> dict:
    """Summary of one engine cycle from its block outputs (objects with .shaft, .air, .pump, .cylinders),
    the cycle having started at ``start_time_s`` (shaft time at the end of the previous cycle).

    ``swept_volume_m3`` is per cylinder; ``full_load_fraction(k_l, speed)`` (optional) gives the brake
    load as a fraction of full-load torque for ``load_pct``.
    """
    cat = np.concatenate
    sh = [b.shaft for b in blocks]
    ai = [b.air for b in blocks]
    spd = cat([x.speed_rad_s for x in sh])
    n = spd.shape[0]

    def mean(recs, name):
        return float(cat([getattr(x, name) for x in recs]).sum()) / n

    def mean_or_nan(recs, name):     # fields a record may lack (a record from before the brake had a fill)
        return math.nan if any(getattr(x, name, None) is None for x in recs) else mean(recs, name)

    tl = mean(sh, "load_torque_nm")
    t_end = float(sh[-1].time_s[-1])
    t_start = float(start_time_s)
    work, fuel, pmax_m, pmax_p, unburned = (np.zeros(N_CYLINDERS) for _ in range(5))
    # engine and friction torque of the cycle from the cylinders' own outputs (the shaft sees them one block
    # later); the load torque is what the brake absorbed in the cycle
    te = tf = 0.0
    for i in range(N_CYLINDERS):
        recs = [b.cylinders[i] for b in blocks]
        work[i] = float(cat([r.work_j for r in recs]).sum())
        fuel[i] = float(cat([r.fuel_injected_kg for r in recs]).sum())
        ub = [u for u in (getattr(r, "fuel_unburned_exhausted_kg", None) for r in recs) if u is not None]
        unburned[i] = float(cat(ub).sum()) if ub else 0.0
        pmax_m[i] = float(cat([r.main_p_pa for r in recs]).max())
        pmax_p[i] = float(cat([r.pre_p_pa for r in recs]).max())
        te += float(cat([r.gas_torque_nm + r.inertia_torque_nm for r in recs]).sum()) / n
        tf += float(cat([r.friction_torque_nm for r in recs]).sum()) / n
    dur = t_end - t_start
    torque = te - tf
    vd_tot = swept_volume_m3 * N_CYLINDERS
    brake_work = torque * 4.0 * math.pi
    fuel_tot = float(fuel.sum())
    speed = float(spd.sum()) / n
    kl = mean(sh, "load_coefficient_nm_s2")
    out = {
        "time_s": t_end, "duration_s": dur,
        "speed_rpm": speed * RPM_PER_RAD_S,
        "speed_min_rpm": float(spd.min()) * RPM_PER_RAD_S, "speed_max_rpm": float(spd.max()) * RPM_PER_RAD_S,
        "imep_bar": work.sum() / vd_tot * 1e-5,
        "bmep_bar": brake_work / vd_tot * 1e-5,
        "fmep_bar": tf * 4.0 * math.pi / vd_tot * 1e-5,
        "torque_nm": torque, "load_torque_nm": tl, "friction_torque_nm": tf,
        "power_kw": brake_work / dur * 1e-3 if dur > 0 else math.nan,
        "fuel_kg": fuel_tot, "fuel_mg_per_cyl": fuel_tot / N_CYLINDERS * 1e6,
        # fuel unburned at EVO in this cycle (all cylinders): it leaves with the exhaust gas, carrying its
        # chemical energy (LHV) and availability (a_fch) out of the cylinders
        "fuel_unburned_at_evo_kg": float(unburned.sum()),
        "fuel_unburned_at_evo_pct": 100.0 * float(unburned.sum()) / fuel_tot if fuel_tot > 0 else math.nan,
        "bsfc_g_per_kwh": fuel_tot * 1e3 / (brake_work / 3.6e6) if brake_work > 0 else math.nan,
        "boost_bar": mean(ai, "intake_p_pa") * 1e-5, "exhaust_bar": mean(ai, "exhaust_p_pa") * 1e-5,
        "tc_speed_rpm": mean(ai, "tc_speed_rad_s") * RPM_PER_RAD_S,
        "compressor_pressure_ratio": mean(ai, "compressor_pressure_ratio"),
        "rack_mm": mean([b.pump for b in blocks], "rack_mm"),
        "load_coefficient_nm_s2": kl, "brake_lever": mean(sh, "brake_lever"),
        "brake_fill": mean_or_nan(sh, "brake_fill"), "measured_torque_nm": mean_or_nan(sh, "measured_torque_nm"),
        "load_pct": 100.0 * full_load_fraction(kl, speed) if full_load_fraction else math.nan,
        "pmax_main_bar": float(pmax_m.max()) * 1e-5, "pmax_pre_bar": float(pmax_p.max()) * 1e-5,
    }
    for i in range(N_CYLINDERS):
        out[f"imep_bar_{i + 1}"] = work[i] / swept_volume_m3 * 1e-5
        out[f"fuel_mg_{i + 1}"] = fuel[i] * 1e6
        out[f"pmax_main_bar_{i + 1}"] = pmax_m[i] * 1e-5
        out[f"pmax_pre_bar_{i + 1}"] = pmax_p[i] * 1e-5
    return out
