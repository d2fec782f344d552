"""Multi-point calibration of the plant constants (issue 11, point 6): one bounded, weighted least-squares fit
(scipy.optimize.least_squares, trust-region reflective) of the constants in FREE to every target in TARGETS.

Each model evaluation runs the three operating points the targets are defined at (full load at 1250 and
1500 rpm, the nominal point 1180 rpm / 75 % with the second-law analysis) through ``calibrate_plant.diagnose``.
A target is a value with a tolerance or a band [lo, hi]; its residual is weight × (distance outside the
inner part of the band) / half-width, zero well inside the band, so the fit only spends effort where a
target is missed or near its edge.  The targets are the paper's figures (Table 1, the nominal second-law
shares, the burn shape and turbocharger scales of MODEL.md §7 and §9); no test's expected value is used.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class Free:
    key: str            # <engine.yaml section>.<key> (nested sections dotted)
    lo: float
    hi: float
    log: bool = True    # fitted in log space (rate constants, areas)


@dataclass(frozen=True)
class Target:
    name: str
    point: str          # "1250:100", "1500:100" or "1180:75"
    lo: float
    hi: float
    weight: float = 1.0
    inner: float = 0.6  # fraction of the half-width around the centre that costs nothing

    def residual(self, x: float) -> float:
        if not math.isfinite(x):
            return 10.0 * self.weight
        c, hw = 0.5 * (self.lo + self.hi), 0.5 * (self.hi - self.lo)
        d = abs(x - c) - self.inner * hw
        return self.weight * max(d, 0.0) / hw * (1.0 if x >= c else -1.0)

    def met(self, x: float) -> bool:
        return math.isfinite(x) and self.lo <= x <= self.hi


FREE = [
    Free("combustion.pre_k1_ref", 2e-3, 5e-2),
    Free("combustion.main_k1_ref", 3e-3, 6e-2),
    Free("heat_transfer.a_main", 0.15, 0.5),
    Free("turbocharger.turbine.effective_area_m2", 1.6e-3, 2.6e-3),
    Free("fuel_pump.rated_delivery_kg", 1.7e-4, 2.2e-4),
    Free("fuel_pump.speed_coeff_2", -3.0, 0.5, log=False),
]

NOMINAL, FULL_1250, FULL_1500 = "1180:75", "1250:100", "1500:100"

TARGETS = [
    Target("torque", FULL_1250, 1475.0, 1565.0, 2.0),                 # Table 1: 1520 +- 45 N m
    Target("power", FULL_1500, 229.0, 243.0, 2.0),                    # Table 1: 236 +- 7 kW
    Target("bsfc", FULL_1250, 195.0, 240.0),
    Target("bsfc", FULL_1500, 195.0, 240.0),
    Target("work_pct", NOMINAL, 40.74, 43.74, 2.0),                      # paper 42.24 +- 1.5
    Target("heat_loss_pct", NOMINAL, 16.4, 19.4, 2.0),                   # paper 17.9 +- 1.5
    Target("soi_to_burn_01_deg", NOMINAL, 5.0, 12.0),
    Target("burn_10_90_deg", NOMINAL, 35.0, 75.0),
    Target("pmax_main_atdc_deg", NOMINAL, 5.0, 15.0),
    Target("fuel_availability_rate_peak_j_per_deg", NOMINAL, 0.0, 150.0, inner=0.8),
    Target("rate_min_deg", NOMINAL, 260.0, 300.0, 0.5),
    Target("unburned_at_evo_pct", NOMINAL, -1.0, 1.0, inner=0.5),
    Target("boost", FULL_1500, 1.5, 1.7),
    Target("tc", FULL_1500, 35000.0, 45000.0),
    Target("boost", NOMINAL, 1.2, 1.35),
    Target("pmax_main_bar", NOMINAL, 40.0, 80.0, 0.5),                   # Fig. 3 axis (main-chamber pmax)
]


def flat(d: dict) -> dict:
    """One level of figures from a ``diagnose`` result (burn and availability dicts merged)."""
    out = {k: v for k, v in d.items() if isinstance(v, (int, float))}
    out.update(d.get("burn", {}))
    out.update(d.get("availability", {}) or {})
    out.update({f"breathing_{k}": v for k, v in d.get("breathing", {}).items()})
    return out


def evaluate(values: dict[str, float], diagnose) -> dict[str, dict]:
    sets = [f"{k}={v!r}" for k, v in values.items()]
    figs = {}
    for pt in (FULL_1250, FULL_1500, NOMINAL):
        rpm, load = (float(x) for x in pt.split(":"))
        figs[pt] = flat(diagnose(rpm, load, sets, with_availability=(pt == NOMINAL)))
    return figs


def residuals(figs: dict[str, dict]) -> np.ndarray:
    return np.array([t.residual(float(figs[t.point].get(t.name, math.nan))) for t in TARGETS])


def fit(start: dict[str, float], diagnose, max_evals: int = 40, log=print):
    """Least-squares fit from ``start`` within ``max_evals`` model evaluations (Jacobian ones included);
    returns (best values, their figures, message, evaluations)."""
    from scipy.optimize import least_squares

    # scaled coordinates: one unit = 5 % of a log-fitted constant, 0.1 of a linear one, offset by X0 (scipy's
    # finite-difference step is diff_step x |x|: 0.04 x 10 = 0.4 units, 2 % or 0.04)
    X0 = 10.0

    def u(f, v):
        return X0 + ((math.log(v) - math.log(start[f.key])) / 0.05 if f.log else (v - start[f.key]) / 0.1)

    def to_x(vals):
        return np.array([u(f, vals[f.key]) for f in FREE])

    def to_vals(x):
        return {f.key: float(start[f.key] * math.exp(0.05 * (xi - X0)) if f.log else start[f.key] + 0.1 * (xi - X0))
                for f, xi in zip(FREE, x)}

    lo = np.array([u(f, f.lo) for f in FREE])
    hi = np.array([u(f, f.hi) for f in FREE])
    cache: dict[tuple, tuple] = {}

    class Budget(Exception):
        pass

    def fun(x):
        key = tuple(np.round(x, 12))
        if key not in cache and len(cache) >= max_evals:
            raise Budget
        if key not in cache:
            figs = evaluate(to_vals(x), diagnose)
            r = residuals(figs)
            cache[key] = (r, figs)
            log(f"  eval {len(cache):3d}: cost {0.5 * float(r @ r):8.4f}  " + "  ".join(
                f"{f.key.split('.')[-1]}={v:.4g}" for f, v in zip(FREE, to_vals(x).values())))
        return cache[key][0]

    x0 = np.clip(to_x(start), lo, hi)
    try:
        res = least_squares(fun, x0, bounds=(lo, hi), diff_step=0.04, x_scale=1.0, xtol=1e-2, ftol=1e-3)
        message, nfev = res.message, len(cache)
    except Budget:
        message, nfev = f"stopped at the budget of {max_evals} model evaluations", len(cache)
    best = min(cache.values(), key=lambda rf: float(rf[0] @ rf[0]))
    best_x = [k for k, v in cache.items() if v is best][0]
    return to_vals(np.array(best_x)), best[1], message, nfev


def table(figs: dict[str, dict]) -> str:
    """Markdown table: every target with the model's value and met / missed."""
    rows = ["| point | figure | target | model | |", "|---|---|---|---|---|"]
    for t in TARGETS:
        x = float(figs[t.point].get(t.name, math.nan))
        band = f"≤ {t.hi:g}" if t.lo <= 0.0 and t.name != "pmax_main_atdc_deg" else f"{t.lo:g}–{t.hi:g}"
        rows.append(f"| {t.point.replace(':', ' rpm, ')} % | {t.name} | {band} | {x:.4g} | "
                    f"{'met' if t.met(x) else '**missed**'} |")
    return "\n".join(rows)


def write_config(values: dict[str, float], path: Path, note: str) -> None:
    """Replace the values of the fitted keys in config/engine.yaml in place (comments kept); the line above
    each gets ``note`` (its provenance) unless it already carries it."""
    lines = path.read_text().splitlines()
    for key, val in values.items():
        parts = key.split(".")
        depth, start = 0, 0
        for j, part in enumerate(parts):
            pat = re.compile(r"^" + " " * (2 * j) + re.escape(part) + r":(\s|$)")
            for i in range(start, len(lines)):
                if pat.match(lines[i]):
                    start, depth = i + 1, j
                    break
            else:
                raise KeyError(f"{key}: not found in {path}")
        i = start - 1
        m = re.match(r"^(\s*\S+:\s*)(\S+)(\s*#.*)?$", lines[i])
        comment = m.group(3) or ""
        lines[i] = f"{m.group(1)}{val:.4g}{comment}"
        indent = " " * (2 * depth)
        tag = f"{indent}# {note}"
        if i == 0 or lines[i - 1].strip() != tag.strip():
            lines.insert(i, tag)
    path.write_text("\n".join(lines) + "\n")


def write_doc(text: str, path: Path, marker: str = "calibration-fit") -> None:
    """Put ``text`` between <!-- marker:start --> and <!-- marker:end --> in ``path`` (appended if absent)."""
    doc = path.read_text()
    a, b = f"<!-- {marker}:start -->", f"<!-- {marker}:end -->"
    block = f"{a}\n{text}\n{b}"
    if a in doc and b in doc:
        doc = doc[:doc.index(a)] + block + doc[doc.index(b) + len(b):]
    else:
        doc = doc.rstrip("\n") + "\n\n" + block + "\n"
    path.write_text(doc)
