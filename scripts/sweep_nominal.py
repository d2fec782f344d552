"""Sweep one engine constant at the paper's nominal point and show the second-law figures against its targets.

For each value, a steady state at 1180 rpm / 75 % load (``config/scenarios/steady.yaml``) and the engine-mean
availability summary (``sim_core.second_law.availability``). Prints a table, writes ``sweep.csv`` and ``sweep.png``
(each figure against the swept value, with the paper's band, SAE 2005-01-1131 / issue 4). This is how the
prechamber trade-off in docs/validation.md was measured; nothing is fitted automatically.

Usage: python scripts/sweep_nominal.py combustion.pre_k2 4e3 8e3 1.5e4 2e4 [--set key=value ...] [--out DIR]
"""
from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from calibrate_plant import diagnose  # noqa: E402

# figure key, label, paper's value, tolerance (issue 4 acceptance; pmax: the Fig. 3 axis 40-80 bar)
TARGETS = [
    ("work_pct", "work %", 42.24, 1.5),
    ("heat_loss_pct", "heat loss %", 17.9, 1.5),
    ("irreversibility_pct", "irreversibility %", 14.6, 1.5),
    ("main_irreversibility_share_pct", "main share of irreversibility %", 94.0, 2.0),
    ("prechamber_heat_loss_share_pct", "prechamber share of heat loss %", 8.0, 2.0),
    ("throat_flow_availability_pct", "throat flow availability %", 26.0, 4.0),
    ("pre_fuel_availability_pct", "fuel burned in the prechamber %", None, None),
    ("pmax", "main-chamber pmax bar (band: Fig. 3 axis)", 60.0, 20.0),
]


def sweep(key: str, values: list[str], sets: list[str]) -> list[dict]:
    rows = []
    for v in values:
        d = diagnose(1180.0, 75.0, sets + [f"{key}={v}"], with_availability=True)
        row = {key: float(v), **d["availability"], "pmax": d["pmax"], "converged": d["converged"]}
        rows.append(row)
        print("  ".join([f"{key} {v:>8s}"] + [f"{label.split(' %')[0]} {row[k]:.2f}" for k, label, *_ in TARGETS]),
              flush=True)
    return rows


def plot(rows: list[dict], key: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = [r[key] for r in rows]
    fig, axes = plt.subplots(2, 4, figsize=(14, 6.5), sharex=True)
    for ax, (k, label, target, tol) in zip(axes.flat, TARGETS):
        ax.plot(x, [r[k] for r in rows], "o-", color="C0")
        if target is not None:
            ax.axhspan(target - tol, target + tol, color="C2", alpha=0.2, label="paper ± tolerance")
            ax.axhline(target, color="C2", lw=0.8)
        ax.set_title(label, fontsize=9)
        ax.set_xscale("log")
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel(key)
    axes.flat[0].legend(fontsize=8)
    fig.suptitle("Nominal point 1180 rpm, 75 % load: second-law figures (% of the injected fuel availability)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("key", help="engine constant as <engine.yaml section>.<key>, e.g. combustion.pre_k2")
    ap.add_argument("values", nargs="+")
    ap.add_argument("--set", dest="sets", action="append", default=[])
    ap.add_argument("--out", default="runs/sweep", help="directory for sweep.csv and sweep.png")
    args = ap.parse_args()
    rows = sweep(args.key, args.values, args.sets)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "sweep.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    plot(rows, args.key, out / "sweep.png")
    print(f"wrote {out / 'sweep.csv'} and {out / 'sweep.png'}")


if __name__ == "__main__":
    main()
