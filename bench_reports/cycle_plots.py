"""Cycle-by-cycle figure of a run, laid out like the transient of SAE 2005-01-1131 Fig. 3 (matplotlib, Agg).

Panels against the engine cycle: speed; rack position; brake torque (the engine's, and the brake's load
cell), load, brake lever and water fill; boost pressure (with Fig. 3's axis range) and turbocharger speed; fuel injected per cylinder; main-chamber peak pressure per cylinder. Rows are plain
dicts (``bench run``'s cycles.csv rows, or the DAQ node's CycleSummary messages turned into dicts), with
per-cylinder values either as lists (``fuel_mg``, ``pmax_main_bar``) or as ``fuel_mg_1`` ... ``fuel_mg_6``.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

__all__ = ["plot_cycles", "per_cylinder"]


def per_cylinder(row: Mapping, key: str, n: int = 6) -> list[float]:
    """The per-cylinder values of ``key`` in ``row`` (a list under ``key`` or ``key_1`` ... ``key_n``)."""
    if key in row and isinstance(row[key], (list, tuple)):
        return [float(v) for v in row[key]]
    return [float(row.get(f"{key}_{i}", math.nan)) for i in range(1, n + 1)]


FIG3_BOOST_AXIS_BAR = (1.0, 1.4)     # the paper's Fig. 3 boost axis


def _has(rows, key) -> bool:
    return any(not math.isnan(v) for v in _series(rows, key))


def _series(rows, key):
    return [float(r.get(key, math.nan)) for r in rows]


def plot_cycles(rows: Sequence[Mapping], path, title: str = "") -> Path:
    """Write the six-panel cycle-by-cycle PNG of ``rows`` to ``path``; returns the path."""
    if not rows:
        raise ValueError("plot_cycles: no cycles to plot")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    x = [int(r["cycle"]) for r in rows]
    fig, axes = plt.subplots(3, 2, figsize=(12, 10), sharex=True)
    (a_speed, a_rack), (a_torque, a_boost), (a_fuel, a_pmax) = axes

    a_speed.plot(x, _series(rows, "speed_rpm"), "k.-")
    a_speed.set_ylabel("Engine speed (rpm)")
    a_rack.plot(x, _series(rows, "rack_mm"), "b.-")
    a_rack.set_ylabel("Fuel pump rack (mm)")
    a_torque.plot(x, _series(rows, "torque_nm"), "r.-", label="brake torque (engine)")
    if _has(rows, "measured_torque_nm"):
        a_torque.plot(x, _series(rows, "measured_torque_nm"), "-", color="orange", lw=1,
                      label="load cell (brake)")
    a_torque.set_ylabel("Brake torque (N m)")
    a_torque.legend(fontsize=7, loc="upper left")
    load = a_torque.twinx()
    load.plot(x, _series(rows, "load_pct"), "g--", label="load %")
    if _has(rows, "brake_fill"):     # the lever moves in 0.2 s, the water fill (and the load) follows slowly
        load.plot(x, [100.0 * v for v in _series(rows, "brake_lever")], ":", color="0.4", label="lever x 100")
        load.plot(x, [100.0 * v for v in _series(rows, "brake_fill")], "-.", color="tab:blue", lw=1,
                  label="water fill x 100")
        load.legend(fontsize=7, loc="lower right")
    load.set_ylabel("Load (% of full-load torque)", color="g")
    a_boost.plot(x, _series(rows, "boost_bar"), "m.-")
    for b in FIG3_BOOST_AXIS_BAR:
        a_boost.axhline(b, color="m", lw=0.6, ls=":")
    a_boost.set_ylabel("Boost pressure, absolute (bar); dotted: Fig. 3 axis", color="m")
    tc = a_boost.twinx()
    tc.plot(x, [v / 1000.0 for v in _series(rows, "tc_speed_rpm")], "c--")
    tc.set_ylabel("T/C speed (1000 rpm)", color="c")
    for key, ax, label in (("fuel_mg", a_fuel, "Fuel injected (mg/cycle)"),
                           ("pmax_main_bar", a_pmax, "Main-chamber peak pressure (bar)")):
        per = [per_cylinder(r, key) for r in rows]
        for i in range(len(per[0])):
            ax.plot(x, [p[i] for p in per], ".-", ms=3, lw=0.8, label=f"cyl {i + 1}")
        ax.set_ylabel(label)
        ax.legend(fontsize=7, ncol=3)
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("Engine cycle")
    fig.suptitle(title or "Cycle by cycle")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
