"""Burn-shape figures of one cylinder cycle, as an engine engineer reads them off the heat-release analysis.

From the per-degree record of one cylinder (``CylinderOutput`` fields, φ on the paper's axis, firing TDC at
180 °CA) over one complete cylinder cycle:

* ``soi_deg``: start of injection, the first degree in which more than ``SOI_FRACTION`` of the cycle's fuel
  enters the prechamber (the injection line's sac decompresses into it when its window opens: ~1e-6 of the
  fuel, not a start of injection; the map's half-sine puts ~0.3 % into its first degree);
* ``burn_01/10/50/90_deg``: angles at which the cumulative fuel burned (both chambers) reaches 1/10/50/90 %
  of the fuel injected in the cycle (linear interpolation inside the degree); ``burn_10_90_deg`` their span;
* ``pre_soc_deg`` / ``main_soc_deg``: start of combustion of each chamber, where its own cumulative burn
  reaches ``SOC_FRACTION`` of the injected fuel;
* ``pmax_main_atdc_deg``: angle of the main chamber's peak pressure after firing TDC;
* ``pre_peak_t_k`` / ``main_peak_t_k``: peak gas temperatures of the two chambers;
* ``fuel_availability_rate_peak_j_per_deg``: peak of a_fch · dm_burned/dθ (paper Eq. 10, Figs. 4–5);
* ``pre_fuel_share_pct``: share of the burned fuel that burned in the prechamber;
* ``unburned_at_evo_pct``: fuel unburned at EVO (``fuel_unburned_exhausted_kg``) in % of the injected.

Also the breathing figures (cylinder pressure at exhaust BDC against the exhaust manifold, pmep) and the
warm-up figures of a run from the initial state (highest cycle pmax against the converged one, misfires).
"""
from __future__ import annotations

import numpy as np

SOC_FRACTION = 0.005
SOI_FRACTION = 1e-4
TDC_DEG = 180.0


def _crossing(phi_end: np.ndarray, cum: np.ndarray, level: float) -> float:
    """Angle at which the non-decreasing per-degree cumulative ``cum`` (value at the end of each degree
    ending at ``phi_end``) first reaches ``level``, interpolated linearly inside the degree (nan if never)."""
    idx = np.flatnonzero(cum >= level)
    if not len(idx):
        return float("nan")
    j = int(idx[0])
    before = cum[j - 1] if j > 0 else 0.0
    inc = cum[j] - before
    frac = (level - before) / inc if inc > 0 else 1.0
    return float(phi_end[j] - 1.0 + frac)


def burn_figures(rec, a_fch_j_per_kg: float) -> dict[str, float]:
    """Figures (module docstring) of one cylinder cycle; ``rec`` holds the 720 degrees of that cycle in any
    order with ``crank_angle_deg`` the cylinder angle at the end of each degree (1 … 720 → 0 … 719)."""
    phi = np.asarray(rec.crank_angle_deg, dtype=np.float64)
    phi_end = np.where(phi == 0.0, 720.0, phi)
    order = np.argsort(phi_end)
    phi_end = phi_end[order]

    def col(name):
        return np.asarray(getattr(rec, name), dtype=np.float64)[order]

    inj = col("fuel_injected_kg")
    fb_m = col("main_fuel_burned_kg")
    fb_p = col("pre_fuel_burned_kg")
    fuel = float(inj.sum())
    burned = fb_m + fb_p
    cum = np.cumsum(burned)
    out = {"fuel_injected_mg": fuel * 1e6, "fuel_burned_mg": float(burned.sum()) * 1e6}
    j_soi = np.flatnonzero(inj > SOI_FRACTION * fuel)
    out["soi_deg"] = float(phi_end[j_soi[0]] - 1.0) if len(j_soi) else float("nan")
    for pct in (1, 10, 50, 90):
        out[f"burn_{pct:02d}_deg"] = _crossing(phi_end, cum, pct / 100.0 * fuel)
    out["soi_to_burn_01_deg"] = out["burn_01_deg"] - out["soi_deg"]
    out["burn_10_90_deg"] = out["burn_90_deg"] - out["burn_10_deg"]
    out["pre_soc_deg"] = _crossing(phi_end, np.cumsum(fb_p), SOC_FRACTION * fuel)
    out["main_soc_deg"] = _crossing(phi_end, np.cumsum(fb_m), SOC_FRACTION * fuel)
    pm = col("main_p_pa")
    out["pmax_main_bar"] = float(pm.max()) * 1e-5
    out["pmax_main_atdc_deg"] = float(phi_end[int(np.argmax(pm))] - TDC_DEG)
    out["pmax_pre_bar"] = float(col("pre_p_pa").max()) * 1e-5
    out["pre_peak_t_k"] = float(col("pre_t_k").max())
    out["main_peak_t_k"] = float(col("main_t_k").max())
    out["fuel_availability_rate_peak_j_per_deg"] = float(burned.max()) * a_fch_j_per_kg
    out["pre_fuel_share_pct"] = 100.0 * float(fb_p.sum()) / max(float(burned.sum()), 1e-30)
    ub = getattr(rec, "fuel_unburned_exhausted_kg", None)
    out["unburned_at_evo_pct"] = (100.0 * float(np.asarray(ub).sum()) / fuel if ub is not None and fuel > 0
                                  else float("nan"))
    return out


def cylinder_cycle(per_degree: dict, cylinder: int, cycle: int | None = None):
    """A simple record (attribute access) of one complete cycle of ``cylinder`` from ``Plant.per_degree()``
    arrays (the last complete cycle if ``cycle`` is None)."""
    from types import SimpleNamespace

    pre = f"cyl{cylinder}."
    cyc = per_degree[pre + "cycle"]
    ids, counts = np.unique(cyc, return_counts=True)
    full = ids[counts == 720]
    if not len(full):
        raise ValueError(f"cylinder {cylinder}: no complete cycle in the record")
    c = full[-1] if cycle is None else cycle
    sel = cyc == c
    names = [k[len(pre):] for k in per_degree if k.startswith(pre)]
    return SimpleNamespace(**{n: per_degree[pre + n][sel] for n in names})


def warmup_figures(plant) -> dict:
    """Warm-up of a run from the config's initial state: the highest cycle pmax of any cylinder against the
    last cycle's, and the cylinder cycles that misfired (fuel injected, less than half of it burned)."""
    pm = [c["pmax_main_bar"] for c in plant.cycles]
    cyl = [c for c in plant.cylinder_cycles if c["complete"] and c["fuel_mg"] > 1.0]
    misfires = [(c["cylinder"], c["cycle"]) for c in cyl if c["fuel_burned_mg"] < 0.5 * c["fuel_mg"]]
    return {"pmax_max_bar": max(pm), "pmax_converged_bar": pm[-1], "pmax_ratio": max(pm) / pm[-1],
            "misfires": len(misfires), "first_misfire": misfires[0] if misfires else None}


def breathing_figures(pd: dict, i: int, swept_volume_m3: float) -> dict:
    """Cylinder i's pressure at exhaust BDC (phi 360) against the exhaust manifold there, and its pmep
    (net pumping work of the gas-exchange stroke pair 360-720, bar) from the last recorded cycle."""
    ph = pd[f"cyl{i}.crank_angle_deg"]
    pm = pd[f"cyl{i}.main_p_pa"]
    w = pd[f"cyl{i}.work_j"]
    cyc = pd[f"cyl{i}.cycle"]
    last = cyc == cyc.max() - 1 if (cyc == cyc.max()).sum() < 720 else cyc == cyc.max()
    sel = last & (ph == 360.0)
    p_bdc = float(pm[sel][0]) if sel.any() else float("nan")
    p_exh = float(pd["air.exhaust_p_pa"][np.flatnonzero(sel)[0]]) if sel.any() else float("nan")
    gx = last & ((ph > 360.0) | (ph == 0.0))
    vd = swept_volume_m3
    return {"p_bdc_bar": p_bdc * 1e-5, "p_exh_bdc_bar": p_exh * 1e-5,
            "pmep_bar": float(w[gx].sum()) / vd * 1e-5}
