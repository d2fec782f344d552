"""Figure like the paper's rate-of-injection plot: injection rate vs crank angle, cylinder by cylinder, for the
first engine cycles of the load ramp (config/scenarios/load_ramp.yaml) with fuel_pump.model: moc.

Runs the ramp with ``transient_cycles`` (default 6) and records those cycles per degree; writes the figure
(default docs/figures/moc_ramp_injection.png) and prints per cylinder and cycle the injected mass, the
dynamic timing and the duration.  Usage: python scripts/fuel_line_ramp_figure.py [--cycles N] [--out PNG]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from sim_core.run.scenario_config import load_scenario  # noqa: E402
from sim_core.run.scenarios import run_scenario  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--cycles", type=int, default=6)
    ap.add_argument("--out", default=str(ROOT / "docs/figures/moc_ramp_injection.png"))
    args = ap.parse_args()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    loaded = load_scenario(ROOT / "config/scenarios/load_ramp.yaml",
                           ["fuel_pump.model=moc", f"transient_cycles={args.cycles}", f"record_cycles={args.cycles}"])
    res = run_scenario(loaded)
    blocks = res.plant.recorded_blocks()
    fig, axes = plt.subplots(2, 3, figsize=(12, 6), sharex=True, sharey=True)
    for i, ax in enumerate(axes.flat):
        phi = np.concatenate([b.cylinders[i].crank_angle_deg for b in blocks])
        cyc = np.concatenate([b.cylinders[i].cycle for b in blocks])
        inj = np.concatenate([b.cylinders[i].fuel_injected_kg for b in blocks]) * 1e6
        for c in np.unique(cyc):
            sel = (cyc == c) & (phi > 140) & (phi < 200)
            if inj[sel].sum() <= 0.0:
                continue
            ax.plot(phi[sel] - 1.0, inj[sel], drawstyle="steps-post", label=f"cycle {c}")
        ax.set_title(f"cylinder {i + 1}")
        ax.grid(alpha=0.3)
        if i % 3 == 0:
            ax.set_ylabel("injection rate [mg/°CA]")
        if i >= 3:
            ax.set_xlabel("φ [°CA] (TDC 180, static 154)")
    axes.flat[0].legend(fontsize=7)
    fig.suptitle("Injection line (moc): rate of injection, first cycles of the load ramp (10 → 75 % at 1180 rpm)")
    fig.tight_layout()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=90)
    print(f"wrote {args.out}")
    for row in res.plant.cylinder_cycles[-6 * args.cycles:]:
        print(f"cyl {row['cylinder']} cycle {row['cycle']:3d}: {row['injection_mass_mg']:7.2f} mg, start "
              f"{row['injection_start_deg']:7.2f} deg, duration {row['injection_duration_deg']:6.2f} deg")


if __name__ == "__main__":
    main()
