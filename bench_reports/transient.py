"""Transient second law on disk: ``transient.csv`` and figures like the paper's Figs. 11-13.

``transient.csv``: one row per cylinder cycle (``cylinder``, ``cycle``, then every key of
``sim_core.second_law.availability.cycle_summary``: J sums per chamber, ``*_pct`` of the injected fuel
availability, ``*_pct_burned`` of the burned one), sorted by cylinder and cycle.  Written by
``bench run LOAD_RAMP.yaml --analyse`` (from the in-process plant's trace) and by ``bench analyse BAG`` (from
the graph's recorded ``/cylinder_<i>/state`` blocks, decoded with rosbags, no rclpy).

Figures (``transient/``):

* ``fig11_cylinder1_terms.png`` -- per-cycle fuel (injected), work, heat loss, exhaust (leaving the cylinder) and
  irreversibility of cylinder 1, with the engine speed;
* ``fig12_main_vs_prechamber.png`` -- cylinder 1's burned-fuel availability and irreversibility per chamber;
* ``fig13_reduced_terms.png`` -- the terms reduced to the injected fuel availability (cylinder 1 and the mean
  of the cylinders' cycles of the same index); the plant-wide terms per engine cycle
  (``sim_core.second_law.plant_balance``: brake work, heat losses, exhaust to ambient after the turbine, the
  total irreversibility incl. manifolds and T/C, as the paper's Fig. 13 "total irreversibilities incl.
  manifolds, T/C"); and the transient closure sum dA per cycle of every cylinder against the paper's 0.40 %
  bound, with the plant-wide closure.

``plant_transient.csv``: one row per engine cycle (``cycle`` = start angle / 720, then every key of the plant
balance, J and ``*_pct``), written beside ``transient.csv`` when the plant rows are given.
"""
from __future__ import annotations

import csv
from dataclasses import fields
from pathlib import Path

import numpy as np

CLOSURE_BOUND_PCT = 0.40      # the paper's transient closure bound, % of the fuel availability per cycle


def write_transient_csv(path: str | Path, rows: list[dict]) -> Path:
    path = Path(path)
    keys: dict = {}
    for r in rows:
        keys.update(dict.fromkeys(r))
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(list(keys))
        for r in rows:
            w.writerow([repr(float(v)) if isinstance(v, float) else v for v in (r.get(k, "") for k in keys)])
    return path


def read_transient_csv(path: str | Path) -> list[dict]:
    with Path(path).open() as fh:
        rows = list(csv.DictReader(fh))
    out = []
    for r in rows:
        d = {}
        for k, v in r.items():
            d[k] = int(v) if k in ("cylinder", "cycle") else float(v) if v not in ("", None) else float("nan")
        out.append(d)
    return out


# --------------------------------------------------------------------------------------- graph bags
def cylinder_record(msg, cylinder: int):
    """A decoded ``bench_msgs/msg/CylinderState`` (rosbags object) as a ``CylinderOutput``: record field
    ``<chamber>_<name>`` is message field ``<chamber>.<name>`` (docs/interfaces.md); species arrays K x 4."""
    from sim_core.records import CylinderOutput

    kw = {}
    for f in fields(CylinderOutput):
        if f.name == "cylinder":
            kw[f.name] = int(cylinder)
            continue
        if hasattr(msg, f.name):
            v = getattr(msg, f.name)
        else:
            prefix, _, rest = f.name.partition("_")
            v = getattr(getattr(msg, prefix), rest)
        v = np.asarray(v)
        shape = f.metadata.get("shape")
        kw[f.name] = v.reshape(-1, *shape) if shape else v
    return CylinderOutput(**kw)


def analyse_bag(bag: str | Path):
    """``(TransientAnalysis, engine speed per engine cycle, plant rows)`` of a graph bag: every
    ``/cylinder_<i>/state`` block fed in log-time order (block 0 is each cylinder's start state),
    ``/daq/cycle`` for the speed, the analyser's ``/analyser/plant_cycle`` for the plant-wide balance per engine
    cycle (``sim_core.second_law.plant_balance.engine_cycle_rows``)."""
    from rosbags.highlevel import AnyReader

    from bench_bag.typestore import typestore
    from bench_wire import topics
    from sim_core.second_law.plant_balance import balance_from_terms, engine_cycle_rows
    from sim_core.second_law.transient import TransientAnalysis

    index = {t: i for i, t in enumerate(topics.CYLINDERS, 1)}
    out = TransientAnalysis()
    speed: list[tuple[int, float]] = []
    plant: list[dict] = []
    with AnyReader([Path(bag)], default_typestore=typestore()) as reader:
        conns = [c for c in reader.connections
                 if c.topic in index or c.topic in (topics.DAQ_CYCLE, topics.ANALYSER_PLANT_CYCLE)]
        for conn, _, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.topic == topics.DAQ_CYCLE:
                speed.append((int(msg.cycle), float(msg.speed_rpm)))
                continue
            if conn.topic == topics.ANALYSER_PLANT_CYCLE:
                plant.append(balance_from_terms(msg.start_deg, msg.end_deg, dict(zip(msg.names, msg.values_j))))
                continue
            cyl = index[conn.topic]
            rec = cylinder_record(msg, cyl)
            if msg.header.block_index == 0:
                out.start(cyl, rec)
            else:
                out.feed(cyl, rec)
    return out, speed, engine_cycle_rows(plant)


# ------------------------------------------------------------------------------------------ figures
def _series(rows, cylinder, key):
    sel = [r for r in rows if r["cylinder"] == cylinder]
    return np.array([r["cycle"] for r in sel]), np.array([r[key] for r in sel], dtype=float)


PLANT_SERIES = (("brake_work_pct", "brake work"), ("heat_loss_pct", "heat loss, cylinder walls"),
                ("exhaust_to_ambient_pct", "exhaust to ambient (after the turbine)"),
                ("cylinder_irreversibility_pct", "irreversibility, cylinders"),
                ("plant_irreversibility_pct", "total irreversibility incl. manifolds, T/C"),
                ("stored_change_pct", "stored change (shaft and T/C kinetic energy, volumes)"))


def plot_transient(rows: list[dict], out_dir: str | Path, speed: list | None = None, title: str = "",
                   plant_rows: list[dict] | None = None) -> list[Path]:
    """The Figs. 11-13-like PNGs of the per-cycle rows (``speed``: (engine cycle, rpm) pairs, optional;
    ``plant_rows``: the plant-wide balance per engine cycle, optional)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if not rows:
        return []
    cyl = 1 if any(r["cylinder"] == 1 for r in rows) else rows[0]["cylinder"]
    paths = []

    def with_speed(ax):
        if speed:
            ax2 = ax.twinx()
            c, s = zip(*speed)
            ax2.plot(c, s, "k--", lw=1, label="engine speed")
            ax2.set_ylabel("Engine speed (rpm), dashed")

    fig, ax = plt.subplots(figsize=(10, 6))
    for key, label in (("fuel_availability_injected_j", "fuel (injected)"), ("work_j", "work"),
                       ("heat_loss_j", "heat loss"), ("exhaust_j", "exhaust (leaving the cylinder)"),
                       ("irreversibility_j", "irreversibility")):
        x, y = _series(rows, cyl, key)
        ax.plot(x, y / 1e3, "o-", ms=3, label=label)
    ax.set_xlabel("Cycle")
    ax.set_ylabel(f"Cylinder {cyl}, availability per cycle (kJ)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    with_speed(ax)
    ax.set_title(f"{title} per-cycle availability terms, cylinder {cyl} (Fig. 11)")
    fig.tight_layout()
    paths.append(out / "fig11_cylinder1_terms.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 7.5), sharex=True)
    for key, label, ax in (("main_fuel_availability_j", "main chamber", a1), ("pre_fuel_availability_j",
                                                                              "prechamber", a1),
                           ("main_irreversibility_j", "main chamber", a2), ("pre_irreversibility_j",
                                                                            "prechamber", a2)):
        x, y = _series(rows, cyl, key)
        ax.plot(x, y / 1e3, "o-", ms=3, label=label)
    a1.set_ylabel("Burned-fuel availability per cycle (kJ)")
    a2.set_ylabel("Irreversibility per cycle (kJ)")
    a2.set_xlabel("Cycle")
    for ax in (a1, a2):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    with_speed(a1)
    a1.set_title(f"{title} main chamber vs prechamber, cylinder {cyl} (Fig. 12)")
    fig.tight_layout()
    paths.append(out / "fig12_main_vs_prechamber.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)

    plant_rows = plant_rows or []
    if plant_rows:
        fig, (a1, a3, a2) = plt.subplots(3, 1, figsize=(10, 11), sharex=True)
        pc = [r["cycle"] for r in plant_rows]
        for key, label in PLANT_SERIES:
            a3.plot(pc, [r[key] for r in plant_rows], "s-", ms=3, label=label)
        a3.set_ylabel("Plant, % of the injected fuel availability")
        a3.grid(True, alpha=0.3)
        a3.legend(fontsize=7, ncol=2)
        a3.set_title("plant-wide balance per engine cycle", fontsize=9)
    else:
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 8), sharex=True)
    cycles = sorted({r["cycle"] for r in rows})
    for key, label in (("work_pct", "work"), ("heat_loss_pct", "heat loss"),
                       ("exhaust_pct", "exhaust (leaving the cylinder)"), ("irreversibility_pct", "irreversibility"),
                       ("pre_irreversibility_pct", "prechamber irreversibility")):
        x, y = _series(rows, cyl, key)
        line, = a1.plot(x, y, "o-", ms=3, label=f"{label} (cyl {cyl})")
        mean = [np.mean([r[key] for r in rows if r["cycle"] == c]) for c in cycles]
        a1.plot(cycles, mean, ":", color=line.get_color(), label=f"{label} (mean of cylinders)")
    a1.set_ylabel("% of the injected fuel availability")
    a1.grid(True, alpha=0.3)
    a1.legend(fontsize=7, ncol=2)
    for c in sorted({r["cylinder"] for r in rows}):
        x, y = _series(rows, c, "cycle_closure_pct")
        a2.plot(x, y, "o-", ms=3, label=f"cyl {c}")
    if plant_rows:
        a2.plot([r["cycle"] for r in plant_rows], [r["closure_pct"] for r in plant_rows], "ks-", ms=4,
                label="plant-wide closure")
    for b in (-CLOSURE_BOUND_PCT, CLOSURE_BOUND_PCT):
        a2.axhline(b, color="r", lw=0.8, ls="--")
    a2.set_ylabel("Closure sum dA per cycle (% of fuel)")
    a2.set_xlabel("Cycle")
    a2.grid(True, alpha=0.3)
    a2.legend(fontsize=7, ncol=6)
    a1.set_title(f"{title} terms reduced to the injected fuel availability; transient closure (Fig. 13)")
    fig.tight_layout()
    paths.append(out / "fig13_reduced_terms.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)
    return paths


def write_transient(out_dir: str | Path, rows: list[dict], speed: list | None = None, title: str = "",
                    figures: bool = True, plant_rows: list[dict] | None = None) -> list[Path]:
    """``out_dir/transient.csv``, with ``plant_rows`` ``out_dir/plant_transient.csv``, and (``figures``)
    ``out_dir/transient/*.png``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = [write_transient_csv(out / "transient.csv", rows)]
    if plant_rows is not None:
        paths.append(write_transient_csv(out / "plant_transient.csv", plant_rows))
    if figures:
        paths += plot_transient(rows, out / "transient", speed, title, plant_rows)
    return paths


__all__ = ["write_transient", "write_transient_csv", "read_transient_csv", "plot_transient", "analyse_bag",
           "cylinder_record", "CLOSURE_BOUND_PCT"]
