"""Alignment of a lab measurement with a bench run: a time shift and, per crank-angle channel, cycles and a
TDC offset.

Time. ``shift_s`` is how much later an event appears in the lab record than in the bench's: the lab time of
a sample is corrected to ``t - shift_s``. Found either at a *trigger* (first crossing of a level, linear
between samples, in both records) or as the shift of best *cross-correlation*: the Pearson correlation of
the lab samples with the bench channel interpolated at their corrected times, maximised first over whole
lab sample periods within ±max_shift_s, then continuously (bounded scalar search) within ±2 periods of
the best. The correlation ignores gain and offset errors; dropped samples only remove terms from it.

Crank angle. Lab cycles are matched to bench cycles by ``cycle_offset``, or else by the offset of best
correlation of the matched traces; as a TDC offset can make a neighbouring cycle of other combustion
phasing look closer, matching and TDC fit are repeated once with the fitted offset. The TDC offset δ (lab angle = true angle + δ) is, as an indicating system fits it against a
reference trace, the δ of best correlation between the lab samples in the window around firing TDC and the
bench trace (cubic spline per cycle) at their angles − δ, over every matched cycle, within ±tdc_fit_max_deg.
"""
from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import minimize_scalar

from bench_labdata.channels import CrankChannel, TimeChannel
from bench_labdata.errors import LabDataError

TDC_DEG = 180.0
FULL_CYCLE = 0.95      # a cycle counts as complete with this fraction of its 720 one-degree samples


def _pearson(a: np.ndarray, b: np.ndarray) -> float:
    a, b = a - a.mean(), b - b.mean()
    den = np.sqrt(np.dot(a, a) * np.dot(b, b))
    return float(np.dot(a, b) / den) if den > 0 else float("nan")


def _corr_at(lab: TimeChannel, bench: TimeChannel, s: float) -> float:
    t = lab.time_s - s
    sel = (t >= bench.time_s[0]) & (t <= bench.time_s[-1])
    if sel.sum() < 10:
        return float("nan")
    return _pearson(lab.values[sel], np.interp(t[sel], bench.time_s, bench.values))


def xcorr_shift(lab: TimeChannel, bench: TimeChannel, max_shift_s: float) -> tuple[float, float]:
    """(shift_s, correlation) of best correlation, |shift| <= max_shift_s."""
    dt = float(np.median(np.diff(lab.time_s)))
    n = int(np.ceil(max_shift_s / dt))
    lags = np.arange(-n, n + 1) * dt
    corr = np.array([_corr_at(lab, bench, s) for s in lags])
    if not np.any(np.isfinite(corr)):
        raise LabDataError(f"time alignment on {lab.name}: the lab and bench records do not overlap within "
                           f"±{max_shift_s} s")
    k = int(np.nanargmax(corr))
    lo, hi = max(-max_shift_s, lags[k] - 2 * dt), min(max_shift_s, lags[k] + 2 * dt)
    res = minimize_scalar(lambda s: -_corr_at(lab, bench, s), bounds=(lo, hi), method="bounded",
                          options={"xatol": dt * 1e-3})
    return (float(res.x), float(-res.fun)) if -res.fun >= corr[k] else (float(lags[k]), float(corr[k]))


def first_crossing_s(ch: TimeChannel, level: float) -> float:
    """Time of the first crossing of ``level`` (either way from the starting side), linear between samples."""
    y, t = ch.values, ch.time_s
    side = np.sign(y - level)
    k = np.nonzero(side != side[0])[0]
    if side[0] == 0:
        return float(t[0])
    if not len(k):
        raise LabDataError(f"trigger on {ch.name}: level {level} never crossed")
    i = int(k[0])
    return float(t[i - 1] + (level - y[i - 1]) / (y[i] - y[i - 1]) * (t[i] - t[i - 1]))


def trigger_shift(lab: TimeChannel, bench: TimeChannel, level: float) -> float:
    return first_crossing_s(lab, level) - first_crossing_s(bench, level)


def complete_cycles(ch: CrankChannel) -> list[int]:
    counts = {int(c): int(n) for c, n in zip(*np.unique(ch.cycle, return_counts=True))}
    return [c for c, n in sorted(counts.items()) if n >= FULL_CYCLE * 720]


def match_cycles(lab: CrankChannel, bench: CrankChannel, cycle_offset: int | None,
                 delta_deg: float = 0.0) -> tuple[list[tuple[int, int]], float]:
    """[(lab cycle, bench cycle)] of the cycles complete in both: bench = lab + cycle_offset, or (None) among
    the offsets matching the most cycles the one whose matched traces correlate best, with the lab angles corrected by ``delta_deg`` (a TDC offset). Also the margin of that correlation over the
    next best offset (nan when there was no choice): in steady running every cycle looks alike and the margin
    is tiny, so a lab file should then give ``cycle_offset``."""
    lc, bc = complete_cycles(lab), complete_cycles(bench)
    if not lc or not bc:
        return [], float("nan")
    have = set(bc)
    if cycle_offset is not None:
        return [(c, c + cycle_offset) for c in lc if c + cycle_offset in have], float("nan")
    best, best_key, keys = [], None, []
    for off in range(bc[0] - lc[-1], bc[-1] - lc[0] + 1):
        pairs = [(c, c + off) for c in lc if c + off in have]
        if 2 * len(pairs) < min(len(lc), len(bc)):
            continue
        a, b = [], []
        for l_c, b_c in pairs:
            phi, v = lab.of_cycle(l_c)
            a.append(v)
            b.append(np.interp(phi - delta_deg, *bench.of_cycle(b_c)))
        key = (len(pairs), _pearson(np.concatenate(a), np.concatenate(b)))
        keys.append(key)
        if best_key is None or key > best_key:
            best, best_key = pairs, key
    rivals = [k[1] for k in keys if k[0] == best_key[0] and k != best_key]
    return best, (best_key[1] - max(rivals) if rivals else float("nan"))


def bench_spline(bench: CrankChannel, cycle: int) -> CubicSpline:
    phi, v = bench.of_cycle(cycle)
    return CubicSpline(phi, v)


def fit_tdc_offset(lab: CrankChannel, bench: CrankChannel, pairs, window_deg, max_deg: float) -> tuple[float, float]:
    """(δ [deg], correlation) of best correlation over ``pairs`` in the window [deg after firing TDC]."""
    lo, hi = TDC_DEG + window_deg[0], TDC_DEG + window_deg[1]
    parts = []
    for lc, bc in pairs:
        phi, v = lab.of_cycle(lc)
        sel = (phi >= lo) & (phi <= hi)
        parts.append((phi[sel], v[sel], bench_spline(bench, bc)))
    if not parts:
        raise LabDataError(f"TDC fit of {lab.name}: no cycle complete in both the lab and the bench records")
    lab_v = np.concatenate([p[1] for p in parts])

    def corr(d):
        return _pearson(lab_v, np.concatenate([s(phi - d) for phi, _, s in parts]))

    grid = np.arange(-max_deg, max_deg + 1e-9, 0.25)
    c = np.array([corr(d) for d in grid])
    k = int(np.nanargmax(c))
    res = minimize_scalar(lambda d: -corr(d), bounds=(max(-max_deg, grid[k] - 0.5), min(max_deg, grid[k] + 0.5)),
                          method="bounded", options={"xatol": 1e-4})
    return float(res.x), float(-res.fun)
