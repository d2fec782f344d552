"""The comparison report: one self-contained HTML file (PNG figures embedded as base64) with the score
tables and model-vs-experiment overlays in the style of the paper's Figs. 2-3: time channels over time
(bench line, lab dots), and per pressure channel the last matched cycle over crank angle."""
from __future__ import annotations

import base64
import html
import io
from pathlib import Path

import numpy as np


def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    return base64.b64encode(buf.getvalue()).decode()


def _figures(overlays) -> list[tuple[str, str]]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = []
    times = overlays["time"]
    if times:
        fig, axes = plt.subplots(len(times), 1, figsize=(8, 2.2 * len(times)), sharex=True, squeeze=False)
        for ax, (name, (t, lab, ref, unit)) in zip(axes[:, 0], times.items()):
            step = max(1, len(t) // 2000)
            ax.plot(t, ref, "k-", lw=1.2, label="bench")
            ax.plot(t[::step], lab[::step], ".", ms=2, color="tab:red", label="lab (aligned)")
            ax.set_ylabel(f"{name} [{unit}]")
            ax.grid(alpha=0.3)
        axes[0, 0].legend(loc="best", fontsize=8)
        axes[-1, 0].set_xlabel("time [s]")
        fig.tight_layout()
        out.append(("Time channels: bench (line) and lab (dots, time-aligned)", _png(fig)))
        plt.close(fig)
    for name, (lphi, lv, bphi, bv, unit, lc, bc) in overlays["crank"].items():
        fig, ax = plt.subplots(figsize=(8, 3.2))
        sel_b, sel_l = (bphi > 60) & (bphi < 330), (lphi > 60) & (lphi < 330)
        ax.plot(bphi[sel_b] - 180.0, bv[sel_b], "k-", lw=1.2, label=f"bench cycle {bc}")
        ax.plot(lphi[sel_l] - 180.0, lv[sel_l], ".", ms=3, color="tab:red", label=f"lab cycle {lc} (TDC-corrected)")
        ax.set_xlabel("crank angle [deg after firing TDC]")
        ax.set_ylabel(f"{name} [{unit}]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        out.append((f"{name}: indicated pressure, last matched cycle", _png(fig)))
        plt.close(fig)
    return out


def _table(header, rows) -> str:
    h = "".join(f"<th>{html.escape(str(x))}</th>" for x in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(_f(x))}</td>" for x in r) + "</tr>" for r in rows)
    return f"<table><tr>{h}</tr>{body}</table>"


def _f(x) -> str:
    if isinstance(x, (float, np.floating)):
        return f"{x:.5g}"
    return str(x)


def write_report(result, overlays, path: Path) -> Path:
    parts = [f"<h1>bench compare</h1><p>lab <code>{html.escape(result.lab)}</code> vs bench "
             f"<code>{html.escape(result.bench)}</code>, map <code>{html.escape(result.map)}</code></p>"]
    if result.shift_s is not None:
        parts.append(f"<p>time shift {result.shift_s * 1e3:.3f} ms</p>")
    rows = [(n, c["unit"], c["n"], c["mean_error"], c["rmse"], c["max_abs_error"], c["gain"])
            for n, c in {**result.channels, **result.pressure}.items()]
    parts.append("<h2>Channel errors (lab − bench)</h2>" + _table(
        ("channel", "unit", "n", "mean error", "RMSE", "max |error|", "gain"), rows))
    for name, p in result.pressure.items():
        parts.append(f"<h2>{html.escape(name)}: per cycle (TDC offset {p['tdc_offset_deg']:+.3f} degCA)</h2>")
        keys = list(p["metric_mean_error"])
        rows = [(c["lab_cycle"], c["bench_cycle"], *[f"{c['lab'][k]:.4g} / {c['bench'][k]:.4g}" for k in keys])
                for c in p["cycles"]]
        parts.append(_table(("lab cycle", "bench cycle", *[f"{k} lab / bench" for k in keys]), rows))
    for wname, w in result.windows.items():
        parts.append(f"<h2>window {html.escape(wname)}</h2>" + _table(
            ("channel", "lab mean", "bench mean", "difference"),
            [(k, d["lab_mean"], d["bench_mean"], d["difference"]) for k, d in w["channels"].items()]))
    parts.append("<h2>Tolerances</h2>" + ("<p>all met</p>" if result.ok else
                                          "<ul>" + "".join(f"<li>{html.escape(v)}</li>" for v in result.violations) + "</ul>"))
    for title, png in _figures(overlays):
        parts.append(f"<h2>{html.escape(title)}</h2><img src=\"data:image/png;base64,{png}\">")
    style = "body{font-family:sans-serif;max-width:60em} table{border-collapse:collapse} td,th{border:1px solid #999;padding:2px 6px}"
    path.write_text(f"<!doctype html><html><head><meta charset=\"utf-8\"><title>bench compare</title><style>{style}"
                    f"</style></head><body>{''.join(parts)}</body></html>\n")
    return path
