"""``bench analyse-pressure LAB [LAB...] --map MAP``: heat release and second law from measured pressure.

Per complete cycle of every mapped main-chamber pressure (with the prechamber's when mapped): burned fuel
and heat release (first law of the closed charge, IVC to EVO), mean gas temperature, MFB 10/50/90, imep,
pmax, and work / heat-loss availability / irreversibility as % of the burned fuel's availability
(bench_labdata.heat_release; assumptions in docs/labdata.md). Writes pressure_analysis.json and .png.
"""
from __future__ import annotations

import sys
from pathlib import Path

NAME = "analyse-pressure"
HELP = "heat release, MFB, imep and second-law terms per cycle from measured cylinder pressure (lab files)"

COLUMNS = (("cycle", "cycle", "{:6d}"), ("imep_bar", "imep", "{:7.3f}"), ("pmax_bar", "pmax", "{:7.2f}"),
           ("pmax_angle_deg", "@deg", "{:6.1f}"), ("mfb10_deg", "MFB10", "{:6.2f}"), ("mfb50_deg", "MFB50", "{:6.2f}"),
           ("mfb90_deg", "MFB90", "{:6.2f}"), ("trapped_mass_mg", "trap mg", "{:8.1f}"),
           ("burned_fuel_mg", "fuel mg", "{:8.2f}"), ("t_max_k", "Tmax K", "{:7.0f}"),
           ("work_pct", "work%", "{:6.2f}"), ("heat_loss_availability_pct", "heat%", "{:6.2f}"),
           ("irreversibility_pct", "irrev%", "{:6.2f}"), ("combustion_irreversibility_estimate_pct", "comb%", "{:6.2f}"))


def add_arguments(p) -> None:
    p.add_argument("lab", nargs="+", help="lab file(s): .csv, .mf4 or a bag")
    p.add_argument("--map", required=True, help="channel map (config/labdata/*.yaml)")
    p.add_argument("--engine", help="engine config (default config/engine.yaml)")
    p.add_argument("--speed-rpm", type=float, help="engine speed (default: mean of the mapped speed_rpm)")
    p.add_argument("--trapped-mass-mg", type=float, help="trapped mass per cylinder (default: a gas-exchange "
                   "analysis when the map has the cylinder's intake and exhaust port pressures cyl<i>_intake_p, "
                   "cyl<i>_exhaust_p with intake_ and exhaust_manifold_t_k; else from air_flow_kg_s and "
                   "exhaust_manifold_t_k, which ignores scavenging)")
    p.add_argument("--filter-deg", type=int, default=0, help="Savitzky-Golay window [samples] (default: none)")
    p.add_argument("--peg-bar", type=float, help="peg the trace to this pressure at IVC (default: absolute as read)")
    p.add_argument("--tdc-offset-deg", type=float, default=0.0, help="TDC offset of the lab's crank angle (lab = "
                   "true + offset; bench compare fits it), taken off before the analysis")
    p.add_argument("--out", help="output directory (default: <first lab file stem>_pressure)")


def run(args) -> int:
    from bench_labdata.heat_release import analyse_paths

    out = Path(args.out) if args.out else Path(args.lab[0]).with_name(Path(args.lab[0]).stem + "_pressure")
    summary = analyse_paths(args.lab, args.map, out, args.engine, args.speed_rpm, args.trapped_mass_mg,
                            args.filter_deg, args.peg_bar, args.tdc_offset_deg)
    for name, rows in summary["channels"].items():
        print(f"{name} ({'with' if rows[0]['prechamber_pressure'] else 'without'} prechamber pressure; trapped mass: "
              f"{_methods(rows)}; angles deg after firing TDC; % of burned fuel availability)")
        print(" ".join(f"{h:>7s}" for _, h, _ in COLUMNS))
        for r in rows:
            print(" ".join(fmt.format(r[k]).rjust(7) for k, _, fmt in COLUMNS))
        failed = [r for r in rows if r.get("gas_exchange_error")]
        if failed:
            print(f"bench analyse-pressure: {name}: cycles {', '.join(str(r['cycle']) for r in failed)} take the "
                  f"air-flow trapped mass: {failed[0]['gas_exchange_error']}", file=sys.stderr)
    print(f"bench analyse-pressure: {out / 'pressure_analysis.json'}", file=sys.stderr)
    return 0


def _methods(rows) -> str:
    """The trapped-mass methods of a channel's rows: one name, or each with its number of cycles."""
    from collections import Counter

    counts = Counter(r["trapped_mass_method"] for r in rows)
    if len(counts) == 1:
        return next(iter(counts)).replace("_", " ")
    return ", ".join(f"{k.replace('_', ' ')} {n} cycles" for k, n in counts.items())
