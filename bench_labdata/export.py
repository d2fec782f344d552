"""``bench export``: a bag as MDF4 (one channel group per topic raster) or as CSV files (one per raster).

Rasters are bench_labdata.bag_io's: block topics (and /daq/crank) on the engine crank angle [deg] as an
angle master (plus ``cycle`` = engine cycle and ``crank_deg`` = angle within it), every other topic with
numeric fields on its time stamps [s]. Channel names are ``<topic>/<field>`` (the /daq/time and /daq/crank
channels keep their own names); units are the messages' own ([unit] of the .msg comment, or the /daq
units). Values are the float64 of the messages (integers and the /daq channels' float32 widened), so asammdf reads them
back bit-equal.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from bench_labdata.bag_io import DAQ_CRANK, DAQ_TIME, group_by_topic, read_rasters
from bench_labdata.channels import CrankChannel, TimeChannel
from bench_labdata.errors import LabDataError

SKIP_TOPICS = ("/clock", "/rosout", "/parameter_events")


def channel_groups(bag, topics=None) -> list[tuple[str, list]]:
    """[(topic, [TimeChannel...] or [CrankChannel...])] of the bag, in topic order."""
    rasters = group_by_topic(read_rasters(bag, topics))
    groups = []
    for topic in sorted(rasters):
        r = rasters[topic]
        if topics is None and topic in SKIP_TOPICS:
            continue
        axis, chans = r.arrays()
        if not chans or not len(axis):
            continue
        plain = topic in (DAQ_TIME, DAQ_CRANK)
        names = {k: (k if plain else f"{topic}/{k}") for k in chans}
        if r.kind == "angle":
            cycle = np.floor(axis / 720.0).astype(np.int64)
            crank = axis - 720.0 * cycle
            groups.append((topic, [CrankChannel(names[k], r.units.get(k, ""), cycle, crank, v) for k, v in chans.items()]))
        else:
            groups.append((topic, [TimeChannel(names[k], r.units.get(k, ""), axis, v) for k, v in chans.items()]))
    if not groups:
        raise LabDataError(f"bag {bag}: nothing to export (no topic with numeric fields)")
    return groups


def export_bag(bag, fmt: str, out=None, topics=None) -> list[Path]:
    """Write the bag as ``fmt`` (``mdf4``: one file; ``csv``: a folder of one file per topic); the paths."""
    bag = Path(bag)
    if fmt not in ("mdf4", "csv"):
        raise LabDataError(f"--format = {fmt!r}: must be mdf4 or csv")
    groups = channel_groups(bag, topics)
    if fmt == "mdf4":
        from bench_labdata.mdf_io import write_mdf

        path = Path(out) if out else bag.with_suffix(".mf4") if bag.is_file() else bag.parent / f"{bag.name}.mf4"
        return [write_mdf(path, groups)]
    from bench_labdata.csv_io import write_csv

    folder = Path(out) if out else bag.parent / f"{bag.name}_csv"
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for topic, chans in groups:
        kind = "crank" if isinstance(chans[0], CrankChannel) else "time"
        paths.append(write_csv(folder / (topic.strip("/").replace("/", "_") + ".csv"), chans, kind))
    return paths
