"""Per-cycle metrics of an indicated main-chamber pressure trace (one cylinder cycle, phi in [0, 720)).

* pmax [bar] and its angle [deg after firing TDC] (parabola through the peak sample and its neighbours);
* imep [bar] = ∮ p dV_m / V_d over the cycle, trapezoidal in the samples (the plant's imep is the same
  integral of the main-chamber p dV, sim_core.measures.cycle_summary);
* MFB 10/50/90 [deg aTDC] from the single-zone apparent heat release with a constant ratio of specific
  heats (the quick form indicating systems use): dQ = γ/(γ−1) p dV + 1/(γ−1) V dp between IVC and EVO,
  referred to its minimum before the peak and normalised by its mean over the last 20 degCA before EVO.

Angles are cylinder angles phi (docs/components.md: 180 = firing TDC); results are given after TDC.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

TDC_DEG = 180.0
GAMMA = 1.35
TAIL_DEG = 20.0      # end of the heat release: its mean over the last 20 degCA before EVO


@lru_cache(maxsize=4)
def geometry(engine_file: str | None = None):
    from sim_core.cylinder.geometry import load_geometry

    return load_geometry(engine_file)


def main_volume_m3(phi_deg: np.ndarray, geom) -> np.ndarray:
    """Main-chamber volume at cylinder angles (sim_core.cylinder.geometry.EngineGeometry.main_volume)."""
    return np.array([geom.main_volume(float(p)) for p in np.asarray(phi_deg, dtype=float)])


def crossing_deg(phi: np.ndarray, y: np.ndarray, level: float) -> float:
    """First angle at which ``y`` reaches ``level`` (linear between samples); nan if never."""
    above = np.nonzero(y >= level)[0]
    if not len(above):
        return float("nan")
    k = int(above[0])
    if k == 0:
        return float(phi[0])
    return float(phi[k - 1] + (level - y[k - 1]) / (y[k] - y[k - 1]) * (phi[k] - phi[k - 1]))


def peak(phi: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """(max, angle of max) of the parabola through the largest sample and its neighbours, wherever they lie (a
    dropped sample beside the peak leaves them unevenly spaced; the largest sample itself when it is the first
    or last, or the three are not concave)."""
    k = int(np.argmax(y))
    if 0 < k < len(y) - 1:
        (x0, x1, x2), (y0, y1, y2) = phi[k - 1:k + 2], y[k - 1:k + 2]
        s01, s12 = (y1 - y0) / (x1 - x0), (y2 - y1) / (x2 - x1)
        a = (s12 - s01) / (x2 - x0)                 # y = y0 + (x - x0) (s01 + a (x - x1))
        if a < 0:
            xv = 0.5 * (x0 + x1 - s01 / a)
            return float(y0 + (xv - x0) * (s01 + a * (xv - x1))), float(xv)
    return float(y[k]), float(phi[k])


def apparent_heat_release(phi, p_pa, v_m3, gamma: float = GAMMA) -> np.ndarray:
    """Cumulative single-zone apparent (net) heat release [J] at the samples, constant γ."""
    dv, dp = np.diff(v_m3), np.diff(p_pa)
    pm, vm = 0.5 * (p_pa[1:] + p_pa[:-1]), 0.5 * (v_m3[1:] + v_m3[:-1])
    dq = gamma / (gamma - 1.0) * pm * dv + 1.0 / (gamma - 1.0) * vm * dp
    return np.concatenate(([0.0], np.cumsum(dq)))


def mfb_angles(phi, q, fractions=(0.1, 0.5, 0.9), tail_deg: float = 0.0) -> dict[str, float]:
    """Angles [deg aTDC] where the heat release ``q`` (cumulative) reaches each fraction of its rise from the
    minimum before its peak to its end: its peak, or (``tail_deg`` > 0) its mean over the last ``tail_deg``
    degrees, which a noisy trace's random walk does not lift as it lifts the peak.

    Between that minimum and the peak the crossings are taken on the best non-decreasing fit of ``q`` (isotonic
    least squares), which is ``q`` itself where ``q`` rises monotonically. On a noisy trace it keeps a spike
    of early compression, where the noise of V·dp is largest, from passing for the start of combustion."""
    from scipy.optimize import isotonic_regression

    k_max = int(np.argmax(q))
    k_min = int(np.argmin(q[:k_max + 1]))
    end = q[k_max] if tail_deg <= 0 else float(np.mean(q[phi >= phi[-1] - tail_deg]))
    rising = isotonic_regression(q[k_min:k_max + 1]).x
    rise = end - rising[0]
    out = {}
    for f in fractions:
        a = crossing_deg(phi[k_min:k_max + 1], rising, rising[0] + f * rise) if rise > 0 else float("nan")
        out[f"mfb{int(round(f * 100))}_deg"] = a - TDC_DEG
    return out


def cycle_metrics(phi: np.ndarray, p_bar: np.ndarray, geom=None, ivc_deg=None, evo_deg=None) -> dict[str, float]:
    """pmax_bar, pmax_angle_deg (aTDC), imep_bar, mfb10/50/90_deg (aTDC) of one cycle."""
    geom = geom or geometry()
    phi, p_bar = np.asarray(phi, dtype=float), np.asarray(p_bar, dtype=float)
    v = main_volume_m3(phi, geom)
    p = p_bar * 1e5
    pl, vl = np.append(p, p[0]), np.append(v, v[0])           # close the loop
    imep = float(np.sum(0.5 * (pl[1:] + pl[:-1]) * np.diff(vl)) / geom.swept_volume_m3 * 1e-5)
    pmax, at = peak(phi, p_bar)
    ivc = geom.ivc_deg if ivc_deg is None else ivc_deg
    evo = geom.evo_deg if evo_deg is None else evo_deg
    sel = (phi >= ivc) & (phi <= evo)
    q = apparent_heat_release(phi[sel], p[sel], v[sel])
    return {"pmax_bar": pmax, "pmax_angle_deg": at - TDC_DEG, "imep_bar": imep,
            **mfb_angles(phi[sel], q, tail_deg=TAIL_DEG)}


METRICS = ("pmax_bar", "pmax_angle_deg", "imep_bar", "mfb10_deg", "mfb50_deg", "mfb90_deg")
