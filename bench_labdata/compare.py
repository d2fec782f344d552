"""Score a bench run (or bag) against a lab measurement: ``compare_paths(run_or_bag, lab, map, out)``.

Steps: read both sides (bench_labdata.readers), map the lab channels onto bench channels in bench units
(channel_map.apply_map), align (align: time shift, cycle matching, TDC offset), then per channel the errors
e = lab − bench at the lab samples (bench interpolated: linear in time, cubic spline in crank angle):
mean error, RMSE, max |e|, and the least-squares gain lab ≈ g·bench; per pressure channel and matched cycle
pmax, its angle, imep and MFB 10/50/90 of both (bench_labdata.pressure) and their differences; per steady
window the window means. Tolerances (YAML, optional) bound any of those figures:

    channels: {speed_rpm: {rmse: 5.0, mean_error: 2.0, max_abs_error: 20.0}}
    pressure: {cyl1_main_p: {pmax_bar: 2.0, pmax_angle_deg: 1.0, imep_bar: 0.2, mfb50_deg: 1.0}}   # "*": all
    windows:  {speed_rpm: 3.0}              # |lab mean − bench mean| per window

(channels: |figure|; pressure: the worst matched cycle's |lab − bench|.)

Writes ``comparison.json`` and ``report.html`` (self-contained, overlays like the paper's Figs. 2-3) into
``out``; ``Result.violations`` lists every tolerance exceeded (``bench compare`` then exits 1). Nothing is
written when reading or mapping fails.
"""
from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from bench_labdata import align, pressure
from bench_labdata.channel_map import ChannelMap, apply_map, load_map
from bench_labdata.channels import Measurement, TimeChannel
from bench_labdata.errors import LabDataError
from bench_labdata.readers import read_bench, read_labs
from sim_core.config import read_yaml
from sim_core.measures.daq_channels import PORT_NAMES

ERROR_KEYS = ("mean_error", "rmse", "max_abs_error")


@dataclass
class Result:
    """What ``compare`` found; ``violations`` empty when every declared tolerance holds."""

    bench: str
    lab: str
    map: str
    shift_s: float | None = None
    shift_correlation: float | None = None
    channels: dict = field(default_factory=dict)
    pressure: dict = field(default_factory=dict)
    windows: dict = field(default_factory=dict)
    violations: list = field(default_factory=list)
    json_path: str | None = None
    report_path: str | None = None

    @property
    def ok(self) -> bool:
        return not self.violations

    def to_dict(self) -> dict:
        return _clean(asdict(self))


def _clean(v):
    if isinstance(v, dict):
        return {k: _clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_clean(x) for x in v]
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    if isinstance(v, np.integer):
        return int(v)
    return v


def errors(lab: np.ndarray, ref: np.ndarray) -> dict[str, float]:
    e = lab - ref
    den = float(np.dot(ref, ref))
    return {"n": int(len(e)), "mean_error": float(e.mean()), "rmse": float(np.sqrt(np.mean(e * e))),
            "max_abs_error": float(np.max(np.abs(e))), "bench_mean": float(ref.mean()), "lab_mean": float(lab.mean()),
            "gain": float(np.dot(lab, ref) / den) if den > 0 else float("nan")}


def _time_errors(lab: TimeChannel, bench: TimeChannel, shift: float) -> tuple[dict, np.ndarray, np.ndarray]:
    t = lab.time_s - shift
    sel = (t >= bench.time_s[0]) & (t <= bench.time_s[-1])
    if not sel.any():
        raise LabDataError(f"channel {lab.name}: the lab and bench records do not overlap in time "
                           f"(lab {t[0]:.4f}..{t[-1]:.4f} s after the shift, bench {bench.time_s[0]:.4f}.."
                           f"{bench.time_s[-1]:.4f} s)")
    ref = np.interp(t[sel], bench.time_s, bench.values)
    out = errors(lab.values[sel], ref)
    dt = np.diff(lab.time_s)
    out["dropped_samples"] = int(np.sum(np.round(dt / np.median(dt)) - 1))
    return out, t[sel], ref


def _shift(cmap: ChannelMap, lab: Measurement, bench: Measurement) -> tuple[float, float | None]:
    spec = cmap.time
    if spec.align == "none" or not lab.time:
        return 0.0, None
    name = cmap.spec(spec.channel).bench
    if name not in bench.time:
        raise LabDataError(f"time alignment: bench channel {name!r} not in {bench.source}")
    if spec.align == "trigger":
        return align.trigger_shift(lab.time[name], bench.time[name], spec.trigger_level), None
    return align.xcorr_shift(lab.time[name], bench.time[name], spec.max_shift_s)


def _pressure(cmap: ChannelMap, name: str, lab, bench, geom) -> dict:
    pairs, margin = align.match_cycles(lab, bench, cmap.crank.cycle_offset)
    if not pairs:
        raise LabDataError(f"channel {name}: no cycle is complete in both the lab file and the bench record "
                           f"(lab cycles {align.complete_cycles(lab)}, bench {align.complete_cycles(bench)})")
    delta, corr = 0.0, None
    if cmap.crank.tdc_fit:
        fit = (cmap.crank.tdc_fit_window_deg, cmap.crank.tdc_fit_max_deg)
        delta, corr = align.fit_tdc_offset(lab, bench, pairs, *fit)
        again, margin = align.match_cycles(lab, bench, cmap.crank.cycle_offset, delta)
        if again != pairs:
            pairs = again
            delta, corr = align.fit_tdc_offset(lab, bench, pairs, *fit)
    cycles, lab_all, ref_all = [], [], []
    for lc, bc in pairs:
        phi, v = lab.of_cycle(lc)
        phi = phi - delta
        spline = align.bench_spline(bench, bc)
        inside = (phi >= 0.0) & (phi <= 719.0)
        ref = spline(phi[inside])
        lab_all.append(v[inside])
        ref_all.append(ref)
        bphi, bv = bench.of_cycle(bc)
        ml, mb = pressure.cycle_metrics(phi, v, geom), pressure.cycle_metrics(bphi, bv, geom)
        cycles.append({"lab_cycle": lc, "bench_cycle": bc, "lab": ml, "bench": mb,
                       "error": {k: ml[k] - mb[k] for k in pressure.METRICS}})
    mean_err = {k: float(np.mean([c["error"][k] for c in cycles])) for k in pressure.METRICS}
    return {"tdc_offset_deg": delta, "tdc_correlation": corr, "cycle_match_margin": margin, "cycles": cycles, "metric_mean_error": mean_err,
            **errors(np.concatenate(lab_all), np.concatenate(ref_all))}


def _windows(cmap: ChannelMap, lab: Measurement, bench: Measurement, shift: float) -> dict:
    out = {}
    for w in cmap.windows:
        row = {}
        for name, ch in lab.time.items():
            b = bench.time[name]
            tl = ch.time_s - shift
            sl, sb = (tl >= w.start_s) & (tl <= w.end_s), (b.time_s >= w.start_s) & (b.time_s <= w.end_s)
            if sl.any() and sb.any():
                lm, bm = float(ch.values[sl].mean()), float(b.values[sb].mean())
                row[name] = {"lab_mean": lm, "bench_mean": bm, "difference": lm - bm}
        out[w.name] = {"start_s": w.start_s, "end_s": w.end_s, "channels": row}
    return out


def load_tolerances(path: str | Path | None) -> dict:
    if path is None:
        return {}
    data = read_yaml(path)
    bad = sorted(set(data) - {"channels", "pressure", "windows"})
    if bad:
        raise LabDataError(f"{path}: {bad[0]}: unknown key (known: channels, pressure, windows)")
    for section in ("channels", "pressure"):
        for ch, limits in (data.get(section) or {}).items():
            allowed = ERROR_KEYS if section == "channels" else pressure.METRICS
            for k, v in (limits or {}).items():
                if k not in allowed:
                    raise LabDataError(f"{path}: {section}.{ch}.{k}: unknown figure (known: {', '.join(allowed)})")
                if isinstance(v, bool) or not isinstance(v, (int, float)) or v < 0:
                    raise LabDataError(f"{path}: {section}.{ch}.{k} = {v!r}: must be a number >= 0")
    return data


def check_tolerances(result: Result, tol: dict) -> list[str]:
    out = []
    for ch, limits in (tol.get("channels") or {}).items():
        got = result.channels.get(ch) or result.pressure.get(ch)
        if got is None:
            out.append(f"channels.{ch}: not compared (no such mapped channel)")
            continue
        for k, lim in limits.items():
            if not abs(got[k]) <= lim:
                out.append(f"channels.{ch}.{k}: {got[k]:.6g} exceeds {lim:g}")
    for ch, limits in (tol.get("pressure") or {}).items():
        names = sorted(result.pressure) if ch == "*" else [ch]
        for name in names:
            got = result.pressure.get(name)
            if got is None:
                out.append(f"pressure.{name}: not compared (no such mapped pressure channel)")
                continue
            for k, lim in limits.items():
                worst = max(abs(c["error"][k]) for c in got["cycles"])
                if not worst <= lim:
                    out.append(f"pressure.{name}.{k}: worst cycle {worst:.6g} exceeds {lim:g}")
    for ch, lim in (tol.get("windows") or {}).items():
        for wname, w in result.windows.items():
            d = w["channels"].get(ch)
            if d is not None and not abs(d["difference"]) <= lim:
                out.append(f"windows.{wname}.{ch}: {d['difference']:.6g} exceeds {lim:g}")
    return out


def compare(bench: Measurement, lab_raw: Measurement, cmap: ChannelMap, tolerances: dict | None = None,
            engine_file: str | None = None) -> tuple[Result, dict]:
    """The comparison in memory: (Result, overlay data for the report)."""
    lab = apply_map(cmap, lab_raw, bench)
    for name in lab.names():
        if name in PORT_NAMES:
            raise LabDataError(f"channel {name!r}: a port pressure (mapped by {cmap.path}); bench compare compares "
                               f"the chamber pressures and the time channels, the port pressures are for the "
                               f"gas-exchange analysis of `bench analyse-pressure`")
        if name not in bench.time and name not in bench.crank:
            raise LabDataError(f"channel {name!r}: mapped by {cmap.path} but not in the bench record {bench.source} "
                               f"(it has {', '.join(bench.names()[:20])}...)")
    result = Result(bench.source, lab_raw.source, cmap.path)
    shift, corr = _shift(cmap, lab, bench)
    result.shift_s, result.shift_correlation = (shift, corr) if cmap.time.align != "none" else (None, None)
    overlays = {"time": {}, "crank": {}}
    for name, ch in sorted(lab.time.items()):
        result.channels[name], t, ref = _time_errors(ch, bench.time[name], shift)
        result.channels[name]["unit"] = ch.unit
        overlays["time"][name] = (t, ch.values[(ch.time_s - shift >= t[0]) & (ch.time_s - shift <= t[-1])], ref, ch.unit)
    geom = pressure.geometry(engine_file)
    for name, ch in sorted(lab.crank.items()):
        p = _pressure(cmap, name, ch, bench.crank[name], geom)
        p["unit"] = ch.unit
        result.pressure[name] = p
        lc, bc = p["cycles"][-1]["lab_cycle"], p["cycles"][-1]["bench_cycle"]
        lphi, lv = ch.of_cycle(lc)
        bphi, bv = bench.crank[name].of_cycle(bc)
        overlays["crank"][name] = (lphi - p["tdc_offset_deg"], lv, bphi, bv, ch.unit, lc, bc)
    result.windows = _windows(cmap, lab, bench, shift)
    result.violations = check_tolerances(result, tolerances or {})
    return result, overlays


def compare_paths(run_or_bag, lab, map, out, tolerances=None, engine_file=None, figures: bool = True) -> Result:
    """Compare a bench run directory or bag with a lab file (CSV, MDF4 or bag; or a list of them) through a channel map; write
    ``out/comparison.json`` and ``out/report.html``; return the Result (``.ok`` False if a tolerance in the
    ``tolerances`` YAML file is exceeded). Raises LabDataError (a ConfigError) on bad input, writing nothing."""
    cmap = load_map(map)
    tol = load_tolerances(tolerances)
    lab_m = read_labs(lab)
    wanted = {"/daq/time", "/daq/crank"} | {s.bench.rsplit("/", 1)[0] for s in cmap.channels if "/" in s.bench}
    result, overlays = compare(read_bench(run_or_bag, sorted(wanted)), lab_m, cmap, tol, engine_file)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if figures:
        from bench_labdata.report import write_report

        result.report_path = str(write_report(result, overlays, out / "report.html"))
    result.json_path = str(out / "comparison.json")
    Path(result.json_path).write_text(json.dumps(result.to_dict(), indent=2) + "\n")
    return result


def score_table(result: Result) -> str:
    """The score table ``bench compare`` prints."""
    lines = [f"lab {result.lab} vs bench {result.bench} (map {result.map})"]
    if result.shift_s is not None:
        lines.append(f"time shift: {result.shift_s * 1e3:.3f} ms (correlation {result.shift_correlation or float('nan'):.5f})")
    lines.append(f"{'channel':22s} {'unit':6s} {'n':>7s} {'mean err':>11s} {'RMSE':>11s} {'max |err|':>11s} {'gain':>9s}")
    for name, c in {**result.channels, **result.pressure}.items():
        lines.append(f"{name:22s} {c['unit']:6s} {c['n']:7d} {c['mean_error']:11.4g} {c['rmse']:11.4g} "
                     f"{c['max_abs_error']:11.4g} {c['gain']:9.5f}")
    for name, p in result.pressure.items():
        how = ("by the map's cycle_offset" if p["cycle_match_margin"] is None or not math.isfinite(p["cycle_match_margin"])
               else f"by correlation, margin {p['cycle_match_margin']:.2e}")
        lines.append(f"{name}: TDC offset {p['tdc_offset_deg']:+.3f} degCA; {len(p['cycles'])} cycles matched {how} "
                     f"(lab {p['cycles'][0]['lab_cycle']} = bench {p['cycles'][0]['bench_cycle']}); mean lab - bench: "
                     + ", ".join(f"{k} {v:+.3g}" for k, v in p["metric_mean_error"].items()))
    for wname, w in result.windows.items():
        lines.append(f"window {wname} ({w['start_s']}..{w['end_s']} s): " + ", ".join(
            f"{k} {d['difference']:+.4g}" for k, d in w["channels"].items()))
    lines.append("tolerances: " + ("all met" if result.ok else f"{len(result.violations)} exceeded"))
    lines += [f"  {v}" for v in result.violations]
    return "\n".join(lines)
