"""Figures of a study (matplotlib, Agg), from the gathered points.

* ``irreversibility.png`` -- like the paper's Figs. 8-10: cumulative main-chamber and prechamber
  irreversibilities of cylinder 1 over its last complete cycle, one curve per variant, with the pressure and
  temperature sub-diagrams of both chambers that explain them (x: crank angle, 180 = firing TDC);
* ``trends.png`` -- the headline figures against the first swept key (one line per value of the others):
  prechamber share of the irreversibilities, total irreversibility and prechamber share of the burned fuel,
  bsfc, main and prechamber peak pressures, and from the plant-wide balance (summary.json
  ``plant_second_law``) the plant's total irreversibility incl. manifolds and T/C and the exhaust to ambient;
* ``map.png`` -- like Fig. 2: bsfc, boost, T/C speed and irreversibility over engine speed x bmep.

Failed points are left out of every figure (they are listed in study.csv).
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from bench_studies.point import headline  # noqa: E402


def _ok(outcome):
    return [(p, r) for p, r in outcome.points if r.ok]


def plot_irreversibility(outcome, path: Path) -> Path | None:
    pts = [(p, r) for p, r in _ok(outcome) if r.curves]
    if not pts:
        return None
    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5))
    (a_m, a_p), (a_pr, a_t) = axes
    colors = plt.cm.viridis(np.linspace(0.0, 0.9, len(pts)))
    for (p, r), col in zip(pts, colors):
        c = r.curves
        phi = c["phi_deg"]
        a_m.plot(phi, c["main_irreversibility_cum_j"] / 1e3, color=col, label=p.label)
        a_p.plot(phi, c["pre_irreversibility_cum_j"] / 1e3, color=col, label=p.label)
        a_pr.plot(phi, c["main_p_bar"], color=col, label=f"{p.label} main")
        a_pr.plot(phi, c["pre_p_bar"], color=col, ls="--")
        a_t.plot(phi, c["main_t_k"], color=col)
        a_t.plot(phi, c["pre_t_k"], color=col, ls="--")
    for ax, ylabel in ((a_m, "Main chamber, cumulative irreversibility (kJ)"),
                       (a_p, "Prechamber, cumulative irreversibility (kJ)")):
        ax.set_xlim(0, 720)
        ax.set_xticks(np.arange(0, 721, 90))
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    for ax, ylabel in ((a_pr, "Pressure (bar): main solid, prechamber dashed"),
                       (a_t, "Temperature (K): main solid, prechamber dashed")):
        ax.set_xlim(120, 420)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    for ax in axes.flat:
        ax.set_xlabel("Crank angle (deg, 180 = firing TDC)")
    a_m.legend(fontsize=8)
    fig.suptitle(f"{outcome.spec.title}: cylinder 1, last complete cycle")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


_TRENDS = (("prechamber_irreversibility_share_pct", "Prechamber share of irreversibility (%)"),
           ("irreversibility_pct", "Irreversibility (% of fuel availability)"),
           ("prechamber_fuel_share_pct", "Fuel burned in the prechamber (% of burned)"),
           ("bsfc_g_per_kwh", "bsfc (g/kWh)"), ("pmax_main_bar", "Peak pressure, main (bar)"),
           ("pmax_pre_bar", "Peak pressure, prechamber (bar)"),
           ("plant_second_law.plant_irreversibility_pct", "Plant irreversibility incl. manifolds, T/C (% of fuel)"),
           ("plant_second_law.exhaust_to_ambient_pct", "Exhaust to ambient after the turbine (% of fuel)"))


def _value(r, key):
    """A headline figure, a summary.json key, or ``plant_second_law.<key>`` of the plant-wide balance."""
    h = headline(r)
    if key in h:
        v = h[key]
    elif key.startswith("plant_second_law."):
        v = (r.summary.get("plant_second_law") or {}).get(key.split(".", 1)[1])
    else:
        v = r.summary.get(key)
    return np.nan if v is None else float(v)


def plot_trends(outcome, path: Path) -> Path | None:
    pts = _ok(outcome)
    keys = outcome.spec.keys
    if not pts or not isinstance(pts[0][0].values[keys[0]], (int, float)):
        return None
    x_key, others = keys[0], keys[1:]
    groups: dict[tuple, list] = {}
    for p, r in pts:
        groups.setdefault(tuple(p.values[k] for k in others), []).append((p, r))
    fig, axes = plt.subplots(2, 4, figsize=(18, 7.5))
    for (key, label), ax in zip(_TRENDS, axes.flat):
        for g, members in groups.items():
            members = sorted(members, key=lambda m: m[0].values[x_key])
            xs = [m[0].values[x_key] for m in members]
            ys = [_value(m[1], key) for m in members]
            name = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in zip(others, g))
            ax.plot(xs, ys, "o-", label=name or None)
        ax.set_xlabel(x_key)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    if others:
        axes.flat[0].legend(fontsize=7)
    fig.suptitle(f"{outcome.spec.title}: engine mean, last complete cycle")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


_MAP = (("bsfc_g_per_kwh", "bsfc (g/kWh)"), ("boost_bar", "Boost, absolute (bar)"),
        ("tc_speed_rpm", "T/C speed (rpm)"), ("irreversibility_pct", "Irreversibility (% of fuel availability)"))


def plot_map(outcome, path: Path) -> Path | None:
    pts = _ok(outcome)
    if len(pts) < 3:
        return None
    speed = np.array([_value(r, "speed_rpm") for _, r in pts])
    bmep = np.array([_value(r, "bmep_bar") for _, r in pts])
    fig, axes = plt.subplots(2, 2, figsize=(12, 9))
    for (key, label), ax in zip(_MAP, axes.flat):
        z = np.array([_value(r, key) for _, r in pts])
        good = np.isfinite(z)
        try:
            cs = ax.tricontourf(speed[good], bmep[good], z[good], levels=12, cmap="viridis")
            ax.tricontour(speed[good], bmep[good], z[good], levels=12, colors="k", linewidths=0.4)
            fig.colorbar(cs, ax=ax, label=label)
        except (ValueError, RuntimeError):          # too few or collinear points for a triangulation
            sc = ax.scatter(speed[good], bmep[good], c=z[good], cmap="viridis")
            fig.colorbar(sc, ax=ax, label=label)
        ax.plot(speed, bmep, "k.", ms=4)
        ax.set_xlabel("Engine speed (rpm)")
        ax.set_ylabel("bmep (bar)")
        ax.set_title(label)
    fig.suptitle(f"{outcome.spec.title}: steady-state map")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_study(outcome, out_dir) -> list[Path]:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    makers = {"irreversibility": plot_irreversibility, "trends": plot_trends, "map": plot_map}
    paths = []
    for name in outcome.spec.figures:
        p = makers[name](outcome, out / f"{name}.png")
        if p is not None:
            paths.append(p)
    return paths


__all__ = ["plot_study", "plot_irreversibility", "plot_trends", "plot_map"]
