"""Figure of one injection of the stand-alone injection line (fuel_pump.model: moc): the pressures of the pump
chamber, the delivery chamber (the pipe's inlet) and the nozzle chamber, the delivery-valve and needle lifts,
the ports' open area and the injection rate against crank angle, with the static timing (geometric port
closure), the dynamic start of delivery and the needle opening marked: where the dynamic timing's lag to
the static timing comes from (docs/validation.md, "Injection line").

Usage: python scripts/fuel_line_trace_figure.py [--rpm N] [--rack MM] [--back-pressure-bar P] [--out PNG]
(default 1500 rpm, the full-load stop, 60 bar, docs/figures/moc_line_trace.png).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from sim_core.fuel_system.line_params import FuelLine  # noqa: E402
from sim_core.run.engine_config import EngineConfig  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rpm", type=float, default=1500.0)
    ap.add_argument("--rack", type=float, default=None, help="rack [mm] (default: the full-load stop)")
    ap.add_argument("--back-pressure-bar", type=float, default=60.0)
    ap.add_argument("--cycles", type=int, default=4, help="injections run first (the line's state carried)")
    ap.add_argument("--out", default=str(ROOT / "docs/figures/moc_line_trace.png"))
    args = ap.parse_args()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cfg = EngineConfig.load()
    rack = args.rack if args.rack is not None else cfg.governor.full_load_stop_mm
    static = cfg.fuel_pump.static_timing_deg
    line = FuelLine(cfg["fuel_line"])
    for _ in range(args.cycles):
        inj = line.cycle(rack, args.rpm, args.back_pressure_bar * 1e5)
    phi = inj.phi_deg + 1.0                       # the values are those at each degree's end
    fig, (ax_p, ax_l, ax_r) = plt.subplots(3, 1, figsize=(9, 9), sharex=True,
                                           gridspec_kw={"height_ratios": [3, 2, 2]})
    ax_p.plot(phi, inj.pump_p_pa * 1e-5, label="pump chamber")
    ax_p.plot(phi, inj.delivery_p_pa * 1e-5, label="delivery chamber (pipe inlet)")
    ax_p.plot(phi, inj.nozzle_p_pa * 1e-5, label="nozzle chamber")
    ax_p.axhline(cfg["fuel_line"].opening_pressure_pa * 1e-5, color="0.6", lw=0.8, ls=":",
                 label="nozzle opening pressure")
    ax_p.set_ylabel("pressure [bar]")
    ax_l.plot(phi, inj.valve_lift_m * 1e3, label="delivery valve lift")
    ax_l.plot(phi, inj.needle_lift_m * 1e3, label="needle lift")
    ax_l.axhline(cfg["fuel_line"].valve_retraction_lift_m * 1e3, color="0.6", lw=0.8, ls=":",
                 label="valve collar (retraction lift)")
    ax_l.set_ylabel("lift [mm]")
    ax_a = ax_l.twinx()
    ax_a.plot(phi, inj.port_area_m2 * 1e6, color="tab:gray", lw=1.0, label="ports' open area")
    ax_a.set_ylabel("ports' open area [mm²]")
    ax_r.step(inj.phi_deg, inj.rate_kg_per_deg * 1e6, where="post", color="tab:red")
    ax_r.set_ylabel("injection rate [mg/°CA]")
    ax_r.set_xlabel("φ [°CA] (firing TDC 180)")
    marks = ((static, "static timing (port closure)", "k"),
             (inj.delivery_start_deg, "start of delivery", "tab:blue"),
             (inj.start_deg, "needle opening (dynamic timing)", "tab:red"))
    for ax in (ax_p, ax_l, ax_r):
        for x, label, colour in marks:
            ax.axvline(x, color=colour, lw=0.8, ls="--", label=label if ax is ax_r else None)
        ax.grid(alpha=0.3)
    ax_p.legend(fontsize=8, loc="upper right")
    lines, labels = ax_l.get_legend_handles_labels()
    lines2, labels2 = ax_a.get_legend_handles_labels()
    ax_l.legend(lines + lines2, labels + labels2, fontsize=8, loc="upper right")
    ax_r.legend(fontsize=8, loc="upper right")
    lo = min(static, inj.delivery_start_deg) - 15.0
    ax_r.set_xlim(lo, inj.start_deg + inj.duration_deg + 25.0)
    fig.suptitle(f"Injection line (moc), stand-alone: {args.rpm:.0f} rpm, rack {rack:.1f} mm, "
                 f"{args.back_pressure_bar:.0f} bar back pressure; {inj.mass_kg * 1e6:.1f} mg\n"
                 f"start of delivery {static - inj.delivery_start_deg:.2f}° before port closure, needle "
                 f"{inj.start_deg - inj.delivery_start_deg:.2f}° after it (lag {inj.start_deg - static:+.2f}°)")
    fig.tight_layout()
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    print(f"{out}: delivery {inj.delivery_start_deg:.2f}, needle {inj.start_deg:.2f}, static {static:.2f} degCA; "
          f"{inj.mass_kg * 1e6:.2f} mg")


if __name__ == "__main__":
    main()
