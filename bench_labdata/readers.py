"""One entry point for every source: ``read_lab`` (CSV, MDF4, bag) and ``read_bench`` (a bench run
directory or a bag), both giving a Measurement."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from bench_labdata.channels import CrankChannel, Measurement, TimeChannel
from bench_labdata.errors import LabDataError

MDF_SUFFIXES = (".mf4", ".mdf", ".mdf4")
# the compact per-degree channels of a bench run (sim_core.run.plant.compact_channels) -> DAQ channel names
# (brake torque: the load cell's reading, as the DAQ node's channel; a run from before the brake had a load cell
# has only the absorbed torque, which is read instead)
RUN_TIME = {"speed_rpm": ("speed_rpm", "rpm"), "load_torque_nm": ("brake_torque_nm", "N m"),
            "measured_torque_nm": ("brake_torque_nm", "N m"),
            "rack_mm": ("rack_mm", "mm"), "boost_bar": ("boost_bar", "bar"),
            "exhaust_bar": ("exhaust_manifold_bar", "bar"), "tc_speed_rpm": ("tc_speed_rpm", "rpm"),
            "intake_t_k": ("intake_manifold_t_k", "K"), "exhaust_t_k": ("exhaust_manifold_t_k", "K")}


def is_bag(path: Path) -> bool:
    return path.suffix == ".mcap" or (path.is_dir() and (path / "metadata.yaml").is_file()) or (
        path.is_dir() and any(path.glob("*.mcap")))


def read_lab(path: str | Path) -> Measurement:
    """A lab measurement by its file type: ``.csv``, ``.mf4``/``.mdf``, a bag folder or ``.mcap``."""
    path = Path(path)
    if not path.exists():
        raise LabDataError(f"lab file {str(path)!r}: no such file")
    if path.suffix.lower() == ".csv":
        from bench_labdata.csv_io import read_csv

        return read_csv(path)
    if path.suffix.lower() in MDF_SUFFIXES:
        from bench_labdata.mdf_io import read_mdf

        return read_mdf(path)
    if is_bag(path):
        from bench_labdata.bag_io import read_bag

        return read_bag(path)
    raise LabDataError(f"lab file {path}: unknown type (expected .csv, .mf4, a bag folder or .mcap)")


def read_labs(paths) -> Measurement:
    """Several lab files (e.g. a time-based export and an indicating file) as one measurement; a channel
    name in more than one of them is refused."""
    paths = [paths] if isinstance(paths, (str, Path)) else list(paths)
    parts = [read_lab(p) for p in paths]
    if len(parts) == 1:
        return parts[0]
    out = Measurement(" + ".join(p.source for p in parts))
    for part in parts:
        for name in part.names():
            if name in out.time or name in out.crank:
                raise LabDataError(f"lab channel {name!r} is in more than one lab file (again in {part.source})")
        out.time.update(part.time)
        out.crank.update(part.crank)
    return out


def read_run(run_dir: str | Path) -> Measurement:
    """A ``bench run`` directory: the compact per-degree channels of the whole transient (trace.npz) or of the
    recorded cycles (per_degree.csv), under the DAQ channel names (the port pressures are the manifolds', as
    the DAQ's)."""
    run_dir = Path(run_dir)
    if (run_dir / "trace.npz").is_file():
        with np.load(run_dir / "trace.npz") as z:
            cols = {k: z[k] for k in z.files}
    elif (run_dir / "per_degree.csv").is_file():
        data = np.genfromtxt(run_dir / "per_degree.csv", delimiter=",", names=True)
        cols = {k: np.asarray(data[k], dtype=float) for k in data.dtype.names}
    else:
        raise LabDataError(f"run {run_dir}: neither trace.npz nor per_degree.csv (not a bench run directory)")
    from bench_labdata.bag_io import cylinder_angle

    out = Measurement(str(run_dir))
    t = cols["time_s"]
    for key, (name, unit) in RUN_TIME.items():
        if key in cols:
            out.time[name] = TimeChannel(name, unit, t, cols[key])
    for i in range(1, 7):
        cycle, phi = cylinder_angle(cols["theta_deg"], i)
        # the chambers' pressures, then the ports', which are the manifolds'
        for kind, key in (("main", f"p_main_bar_{i}"), ("pre", f"p_pre_bar_{i}"), ("intake", "boost_bar"),
                          ("exhaust", "exhaust_bar")):
            if key in cols:
                out.crank[f"cyl{i}_{kind}_p"] = CrankChannel(f"cyl{i}_{kind}_p", "bar", cycle, phi, cols[key])
    return out


def read_bench(path: str | Path, topics=None) -> Measurement:
    """The bench side of a comparison: a bench run directory or a bag (of a bag only ``topics`` when given)."""
    path = Path(path)
    if not path.exists():
        raise LabDataError(f"run or bag {str(path)!r}: no such file or folder")
    if is_bag(path):
        from bench_labdata.bag_io import read_bag

        return read_bag(path, topics)
    return read_run(path)
