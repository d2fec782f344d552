"""Figures of one cylinder cycle in the style of SAE 2005-01-1131 Figs. 4-7 (matplotlib, Agg backend).

Signs follow the paper's figures: fuel = a_fch dm_fb, work = delivered (p - p0) dV, heat loss = availability
leaving with the heat, irreversibility = balance residual, control volume = dA; x axis phi 0-720 (paper axis,
180 = firing TDC).
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sim_core.second_law.availability import CycleResult, RunAnalysis  # noqa: E402

__all__ = ["plot_availability"]

_TERMS = (("control_volume", "Control volume", 1.0), ("fuel", "Fuel", 1.0), ("work", "Work", -1.0),
          ("heat", "Heat loss to the walls", -1.0), ("irreversibility", "Irreversibilities", 1.0))


def _axis(ax, ylabel):
    ax.set_xlim(0, 720)
    ax.set_xticks(np.arange(0, 721, 60))
    ax.set_xlabel("Crank angle (deg, 180 = firing TDC)")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.axhline(0.0, color="k", lw=0.5)


def _cylinder_value(terms, name):
    return terms.main.work if name == "work" else terms.total(name)


def plot_availability(result: CycleResult | RunAnalysis, out_dir) -> list[Path]:
    """Write the Fig. 4-7 style PNGs (plus the entropy-route comparison) of one cycle into ``out_dir``.

    ``result`` is a ``CycleResult`` or a ``RunAnalysis`` (then the last complete cycle of every cylinder).
    """
    if isinstance(result, RunAnalysis):
        return [p for _, r in sorted(result.last_cycles().items()) for p in plot_availability(r, out_dir)]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t = result.terms
    phi = t.crank_angle_deg
    s = result.summary
    title = f"Cylinder {result.cylinder}, cycle {result.cycle}"
    paths = []

    # Fig. 4: in-cylinder rate and cumulative terms
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 8), sharex=True)
    for name, label, sign in _TERMS:
        y = sign * _cylinder_value(t, name)
        a1.plot(phi, y, label=label)
        a2.plot(phi, np.cumsum(y), label=label)
    _axis(a1, "In-cylinder availability rate (J/deg)")
    _axis(a2, "In-cylinder cumulative availability (J)")
    a1.legend(fontsize=8)
    a1.set_title(f"{title}: work {s['work_pct']:.1f} %, heat loss {s['heat_loss_pct']:.1f} %, "
                 f"irreversibility {s['irreversibility_pct']:.1f} % of the fuel availability", fontsize=9)
    paths.append(_save(fig, out / f"cyl{result.cylinder}_fig4_cylinder_terms.png"))

    # Figs. 5 and 6: main chamber vs prechamber, rate and cumulative
    for fig_no, cum in ((5, False), (6, True)):
        fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True)
        for ax, (name, label, sign) in zip(axes.flat, [_TERMS[0], _TERMS[1], _TERMS[3], _TERMS[4]]):
            for ch, lab, ls in ((t.main, "Main chamber", "-"), (t.pre, "Prechamber", "--")):
                y = sign * getattr(ch, name)
                ax.plot(phi, np.cumsum(y) if cum else y, ls, label=lab)
            _axis(ax, f"{label} ({'J' if cum else 'J/deg'})")
        axes[0, 0].legend(fontsize=8)
        fig.suptitle(f"{title}: main- and prechamber {'cumulative' if cum else 'rate'} terms "
                     f"(prechamber: {s['prechamber_irreversibility_share_pct']:.1f} % of I, "
                     f"{s['prechamber_heat_loss_share_pct']:.1f} % of heat loss)", fontsize=9)
        paths.append(_save(fig, out / f"cyl{result.cylinder}_fig{fig_no}_chambers_"
                                      f"{'cumulative' if cum else 'rate'}.png"))

    # Fig. 7: throat mass exchange and flow availability (prechamber -> main positive)
    fig, ax = plt.subplots(figsize=(9, 5))
    ax.plot(phi, t.throat_flow, label="Rate of flow availability (J/deg)")
    _axis(ax, "Prechamber -> main flow availability rate (J/deg)")
    ax2 = ax.twinx()
    ax2.plot(phi, np.cumsum(t.throat_flow), "C1", label="Cumulative flow availability (J)")
    ax2.set_ylabel("Cumulative flow availability (J)")
    ax3 = ax.twinx()
    ax3.spines["right"].set_position(("axes", 1.12))
    ax3.plot(phi, 1e3 * t.throat_mass_kg, "C2", lw=0.8, label="Mass exchange (g/deg)")
    ax3.set_ylabel("Mass exchange prechamber -> main (g/deg)")
    _align_zero(ax, (ax2, ax3))
    lines = ax.get_lines()[:1] + ax2.get_lines() + ax3.get_lines()
    ax.legend(lines, [ln.get_label() for ln in lines], fontsize=8, loc="upper left")
    ax.set_title(f"{title}: net throat flow availability {s['throat_flow_availability_pct']:.1f} % of the "
                 f"injected fuel availability (gross {s['throat_flow_availability_gross_pct']:.1f} %)", fontsize=9)
    fig.subplots_adjust(right=0.78)
    paths.append(_save(fig, out / f"cyl{result.cylinder}_fig7_throat_flow.png"))

    # entropy-route comparison (not in the paper)
    fig, ax = plt.subplots(figsize=(9, 5))
    ax.plot(phi, np.cumsum(t.total("irreversibility")), label="I, availability balance (Eqs. 7a, 7b)")
    ax.plot(phi, np.cumsum(t.total("irreversibility_entropy")), label="T0 S_gen, entropy route")
    ax.plot(phi, np.cumsum(t.total("reference_combustion")), label="combustion chemical-reference term")
    ax.plot(phi, np.cumsum(t.total("reference_mixing")), label="mixing term")
    ax.plot(phi, np.cumsum(t.total("mismatch")), "k", lw=0.8, label="mismatch I - T0 S_gen - D")
    _axis(ax, "Cumulative (J)")
    ax.legend(fontsize=8)
    ax.set_title(f"{title}: routes mismatch {s['entropy_route_mismatch_pct']:.3g} % of I", fontsize=9)
    paths.append(_save(fig, out / f"cyl{result.cylinder}_entropy_route.png"))
    return paths


def _align_zero(ax, twins) -> None:
    """Put y = 0 of every twin axis at the height of y = 0 of ``ax`` (the signs of the curves compare)."""
    lo, hi = ax.get_ylim()
    lo, hi = min(lo, -1e-12), max(hi, 1e-12)
    f = -lo / (hi - lo)                       # height of zero, 0..1
    ax.set_ylim(lo, hi)
    for tw in twins:
        a, b = tw.get_ylim()
        a, b = min(a, 0.0), max(b, 0.0)
        span = max(b / (1.0 - f) if f < 1.0 else 0.0, -a / f if f > 0.0 else 0.0, 1e-12)
        tw.set_ylim(-f * span, (1.0 - f) * span)


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
