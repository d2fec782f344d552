"""Lab data as CSV, the way test-bed software exports it: one header row of ``name[unit]`` columns.

Time based: first column ``time_s``. Crank-angle based: first columns ``cycle`` and ``crank_deg``. A column
without ``[unit]`` has no declared unit (the channel map must then give one). A row with fewer or more
fields than the header, or a field that is not a number, is refused naming the file, line and column (a
file cut short in the middle of a row is caught that way).
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from bench_labdata.channels import CrankChannel, Measurement, TimeChannel
from bench_labdata.errors import LabDataError


def split_header(h: str) -> tuple[str, str | None]:
    """``"p_cyl1[kPa]"`` -> ``("p_cyl1", "kPa")``; ``"rack"`` -> ``("rack", None)``."""
    h = h.strip()
    if h.endswith("]") and "[" in h:
        name, _, unit = h[:-1].partition("[")
        return name.strip(), unit.strip()
    return h, None


def read_csv(path: str | Path) -> Measurement:
    path = Path(path)
    if not path.is_file():
        raise LabDataError(f"lab file {str(path)!r}: no such file")
    text = path.read_text()
    rows = list(csv.reader(text.splitlines()))
    if not rows or not rows[0]:
        raise LabDataError(f"{path}: line 1: empty file (no header)")
    header = [h.strip() for h in rows[0]]
    if header[0] == "time_s":
        n_axis = 1
    elif header[:2] == ["cycle", "crank_deg"]:
        n_axis = 2
    else:
        raise LabDataError(f"{path}: line 1: the first column must be time_s, or the first two cycle,crank_deg "
                           f"(got {','.join(header[:2])!r})")
    names = [split_header(h) for h in header[n_axis:]]
    seen = set()
    for col, (name, _) in enumerate(names, start=n_axis + 1):
        if not name or name in seen:
            raise LabDataError(f"{path}: line 1, column {col}: channel name {name!r} empty or repeated")
        seen.add(name)
    data = np.empty((len(rows) - 1, len(header)))
    for i, row in enumerate(rows[1:]):
        line = i + 2
        if len(row) != len(header):
            raise LabDataError(f"{path}: line {line}: {len(row)} fields, the header has {len(header)} "
                               f"(file truncated or damaged at line {line})")
        for j, cell in enumerate(row):
            try:
                v = float(cell)
            except ValueError:
                raise LabDataError(f"{path}: line {line}, column {j + 1} ({header[j]}): {cell!r} is not a number "
                                   f"(file truncated or damaged at line {line})") from None
            if not math.isfinite(v):
                raise LabDataError(f"{path}: line {line}, column {j + 1} ({header[j]}): {cell!r} is not finite")
            data[i, j] = v
    if not text.endswith("\n") and len(rows) > 1:
        raise LabDataError(f"{path}: line {len(rows)}: the last line has no line end (file truncated at line "
                           f"{len(rows)})")
    out = Measurement(str(path))
    for k, (name, unit) in enumerate(names, start=n_axis):
        if n_axis == 1:
            out.time[name] = TimeChannel(name, unit, data[:, 0].copy(), data[:, k].copy())
        else:
            out.crank[name] = CrankChannel(name, unit, data[:, 0].astype(np.int64), data[:, 1].copy(),
                                           data[:, k].copy())
    if n_axis == 1 and np.any(np.diff(data[:, 0]) < 0):
        bad = int(np.argmax(np.diff(data[:, 0]) < 0)) + 3
        raise LabDataError(f"{path}: line {bad}: time_s decreases")
    return out


def write_csv(path: str | Path, channels: list, kind: str) -> Path:
    """Write channels sharing one axis: ``kind`` = ``time`` (TimeChannel) or ``crank`` (CrankChannel).

    Values are written with repr (shortest round-trip form), so reading back gives the same floats.
    """
    path = Path(path)
    if not channels:
        raise LabDataError(f"{path}: nothing to write")
    first = channels[0]
    if kind == "time":
        header, cols = ["time_s"], [first.time_s]
    else:
        header, cols = ["cycle", "crank_deg"], [first.cycle, first.crank_deg]
    for ch in channels:
        header.append(f"{ch.name}[{ch.unit}]" if ch.unit else ch.name)
        cols.append(ch.values)
    tmp = path.with_name(path.name + ".part")
    with tmp.open("w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(header)
        axis_int = kind == "crank"
        for k in range(len(cols[0])):
            w.writerow([str(int(c[k])) if (axis_int and j == 0) else repr(float(c[k])) for j, c in enumerate(cols)])
    tmp.replace(path)
    return path
