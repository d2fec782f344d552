"""ASAM MDF4 files through asammdf: one channel group per raster.

Reading: a group whose master has sync type time gives time channels; sync type angle gives crank-angle
channels, with the cycle from a ``cycle`` channel of the group when there is one (and ``crank_deg`` from a
``crank_deg`` channel, else master - 720 cycle), otherwise cycle = floor(angle/720). Units and comments
are the channels' own. A file asammdf cannot read through, or whose groups hold fewer samples than their
headers declare, is refused naming the file and the byte where it ends.

Writing: ``write_mdf(path, groups)`` with groups of TimeChannel or of CrankChannel (angle master = 720 cycle
+ crank_deg, plus ``cycle`` and ``crank_deg`` channels), values as float64 (bit-equal on reading back).
"""
from __future__ import annotations

import logging
import warnings
from pathlib import Path

import numpy as np

from bench_labdata.channels import CrankChannel, Measurement, TimeChannel
from bench_labdata.errors import LabDataError

SYNC_TIME, SYNC_ANGLE = 1, 2
AXIS_NAMES = {"cycle", "crank_deg"}


def check_blocks(path: Path) -> None:
    """Walk the MDF4 block graph (every block: ``##XX``, reserved, u64 length, u64 link count, links) from
    the header block and refuse a file in which a block or a link lies past its end, naming the byte."""
    import struct

    size = path.stat().st_size
    with path.open("rb") as fh:
        ident = fh.read(64)
        if len(ident) < 64 or not ident.startswith(b"MDF"):
            raise LabDataError(f"{path}: not an MDF file (no MDF identification block; it ends at byte {size})")
        if not ident[8:12].startswith(b"4"):
            return                                  # MDF 3: left to asammdf
        todo, seen = [64], set()
        while todo:
            at = todo.pop()
            if at in seen or at == 0:
                continue
            seen.add(at)
            fh.seek(at)
            head = fh.read(24)
            if len(head) < 24 or not head.startswith(b"##"):
                raise LabDataError(f"{path}: truncated or damaged: a block is expected at byte {at}, the file "
                                   f"ends at byte {size}" if at + 24 > size else
                                   f"{path}: damaged: no block header at byte {at} (file of {size} bytes)")
            length, n_links = struct.unpack("<QQ", head[8:24])
            if at + length > size:
                raise LabDataError(f"{path}: truncated: block {head[:4].decode(errors='replace')} at byte {at} needs "
                                   f"{length} bytes up to byte {at + length}, the file ends at byte {size}")
            links = struct.unpack(f"<{n_links}Q", fh.read(8 * n_links)) if n_links else ()
            todo.extend(x for x in links if x)


def _open(path: Path):
    from asammdf import MDF

    logging.getLogger("asammdf").setLevel(logging.CRITICAL)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return MDF(str(path))


def read_mdf(path: str | Path) -> Measurement:
    path = Path(path)
    if not path.is_file():
        raise LabDataError(f"lab file {str(path)!r}: no such file")
    size = path.stat().st_size
    check_blocks(path)
    try:
        mdf = _open(path)
    except Exception as exc:
        raise LabDataError(f"{path}: not a readable MDF4 file, truncated or damaged (it ends at byte {size}; "
                           f"asammdf: {exc.__class__.__name__}: {exc})") from None
    out = Measurement(str(path))
    try:
        for gi, group in enumerate(mdf.groups):
            declared = int(group.channel_group.cycles_nr)
            master = next((c for c in group.channels if c.channel_type in (2, 3)), None)
            sync = master.sync_type if master is not None else SYNC_TIME
            sigs = {}
            for ci, ch in enumerate(group.channels):
                if ch is master:
                    continue
                try:
                    s = mdf.get(group=gi, index=ci, raw=False)
                except Exception as exc:
                    raise LabDataError(f"{path}: channel {ch.name!r} (group {gi}) cannot be read: file truncated "
                                       f"or damaged (it ends at byte {size}; asammdf: {exc})") from None
                if len(s.samples) != declared:
                    raise LabDataError(f"{path}: channel {ch.name!r} (group {gi}) has {len(s.samples)} samples, its "
                                       f"group declares {declared}: file truncated or damaged (it ends at byte {size})")
                sigs[ch.name] = s
            _group(out, path, gi, sync, sigs)
    finally:
        mdf.close()
    return out


def _group(out: Measurement, path: Path, gi: int, sync: int, sigs: dict) -> None:
    if not sigs:
        return
    first = next(iter(sigs.values()))
    axis = np.asarray(first.timestamps, dtype=float)
    if sync == SYNC_ANGLE:
        if "cycle" in sigs:
            cycle = np.asarray(sigs["cycle"].samples).astype(np.int64)
            crank = (np.asarray(sigs["crank_deg"].samples, dtype=float) if "crank_deg" in sigs
                     else axis - 720.0 * cycle)
        else:
            cycle = np.floor(axis / 720.0).astype(np.int64)
            crank = axis - 720.0 * cycle
        for name, s in sigs.items():
            if name in AXIS_NAMES:
                continue
            _unique(out, path, name, gi)
            out.crank[name] = CrankChannel(name, s.unit or None, cycle, crank,
                                           np.asarray(s.samples, dtype=float), s.comment or "")
    else:
        if np.any(np.diff(axis) < 0):
            raise LabDataError(f"{path}: group {gi}: time master decreases")
        for name, s in sigs.items():
            _unique(out, path, name, gi)
            out.time[name] = TimeChannel(name, s.unit or None, axis, np.asarray(s.samples, dtype=float),
                                         s.comment or "")


def _unique(out: Measurement, path: Path, name: str, gi: int) -> None:
    if name in out.time or name in out.crank:
        raise LabDataError(f"{path}: channel {name!r} appears in more than one group (second in group {gi})")


def write_mdf(path: str | Path, groups: list[tuple[str, list]]) -> Path:
    """Write ``groups`` = [(group name, [TimeChannel...] or [CrankChannel...]), ...] as MDF 4.10."""
    from asammdf import MDF, Signal

    path = Path(path)
    mdf = MDF(version="4.10")
    for gname, chans in groups:
        if not chans:
            continue
        sigs = []
        if isinstance(chans[0], CrankChannel):
            c0 = chans[0]
            angle = 720.0 * c0.cycle + c0.crank_deg
            meta = ("crank_angle", SYNC_ANGLE)
            sigs.append(Signal(c0.cycle.astype(np.int64), angle, name="cycle", unit="", master_metadata=meta))
            sigs.append(Signal(c0.crank_deg.astype(np.float64), angle, name="crank_deg", unit="deg",
                               master_metadata=meta))
            for ch in chans:
                sigs.append(Signal(np.asarray(ch.values, dtype=np.float64), angle, name=ch.name, unit=ch.unit or "",
                                   comment=ch.comment, master_metadata=meta))
        else:
            t = np.asarray(chans[0].time_s, dtype=np.float64)
            for ch in chans:
                sigs.append(Signal(np.asarray(ch.values, dtype=np.float64), t, name=ch.name, unit=ch.unit or "",
                                   comment=ch.comment))
        mdf.append(sigs, acq_name=gname, comment=gname)
    tmp = path.with_name(path.stem + ".part.mf4")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        written = mdf.save(str(tmp), overwrite=True)
    mdf.close()
    Path(written).replace(path)
    return path
