"""Restore a bag whose writer was killed, and rewrite bags in canonical form.

A killed ``BagWriter`` leaves an ``.mcap`` without summary and footer (and maybe a half-written last
chunk) and no ``metadata.yaml``.  ``recover(bag_dir)`` reads the file sequentially up to the first
damage (truncated or CRC-failing record), writes a complete ``.mcap`` holding every message of every
intact chunk, and rewrites ``metadata.yaml`` with the real counts.  The damaged original is kept
as ``NAME_0.mcap.damaged`` unless ``keep_damaged=False``.

``rewrite`` gives the canonical form of ``bag_writer`` (order of ``bag_order``), so a recovered bag is
sorted and laid out like a closed recording of the same messages.
"""
from __future__ import annotations

import os
from pathlib import Path

from mcap.records import Channel, Chunk, DataEnd, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import StreamReader, breakup_chunk

from bench_bag import format as fmt
from bench_bag.writer import BagWriter, rewrite, writer_metadata


def read_records(path: Path, report: dict):
    """Yield (record, compression) from an MCAP file in file order, chunks opened; stop quietly at
    the first damage, noting it in ``report['error']`` (``report['complete']`` once the footer is read)."""
    report.setdefault("complete", False)
    report.setdefault("error", "")
    with open(path, "rb") as f:
        try:
            for record in StreamReader(f, emit_chunks=True).records:
                if isinstance(record, Chunk):
                    inner = breakup_chunk(record, validate_crc=True)  # all or nothing per chunk
                    for r in inner:
                        yield r, record.compression
                else:
                    yield record, None
                if isinstance(record, Footer):
                    report["complete"] = True
        except Exception as exc:  # truncated or corrupt: keep what was read
            report["error"] = f"{type(exc).__name__}: {exc}".strip()




def _salvage(src: Path, dst: Path, bag_dir: Path, report: dict) -> None:
    """Copy the readable part of ``src`` into ``dst`` as a complete, indexed file, in file order.

    Fills ``report``: complete, error (see ``read_records``), compression (of the chunks read), skipped."""
    records = read_records(src, report)
    head = []  # metadata records written before any topic, which go to the new writer's constructor
    for record, comp in records:
        head.append((record, comp))
        if not isinstance(record, (Metadata, Header)):
            break
    run_metadata, ros_distro = writer_metadata(r for r, _ in head if isinstance(r, Metadata))
    report["compression"] = next((c for _, c in head if c), None)
    writer = BagWriter(bag_dir, run_metadata=run_metadata, flush_period_s=None, ros_distro=ros_distro,
                       canonical=False, mcap_path=dst, write_metadata_yaml=False)
    schemas: dict[int, Schema] = {}
    channels: dict[int, str] = {}
    skipped = 0
    in_summary = False

    def feed(record):
        nonlocal skipped, in_summary
        if isinstance(record, Schema):
            schemas.setdefault(record.id, record)
        elif isinstance(record, Channel):
            if record.id in channels:
                return
            schema = schemas.get(record.schema_id)
            if schema is None:
                skipped += 1
                return
            channels[record.id] = record.topic
            writer.add_topic(record.topic, schema.name, record.metadata.get("offered_qos_profiles", ""),
                             record.metadata.get("topic_type_hash", ""), schema.data.decode())
        elif isinstance(record, Message) and not in_summary:
            topic = channels.get(record.channel_id)
            if topic is None:
                skipped += 1
                return
            writer.write(topic, record.data, record.log_time, record.publish_time)
        elif isinstance(record, DataEnd):
            in_summary = True

    for record, _ in head:
        if not isinstance(record, Metadata):
            feed(record)
    for record, _ in records:
        feed(record)
    writer.close()
    report["skipped"] = skipped






class NothingToRecover(ValueError):
    """The file holds nothing a bag could be rebuilt from (empty, not MCAP, or no message readable)."""


MCAP_MAGIC = b"\x89MCAP0\r\n"


def recover(bag_dir, keep_damaged: bool = True) -> dict:
    """Make a bag folder whole again (see the module docstring); returns the ``rewrite`` report.

    Refuses (``NothingToRecover``, the original untouched) a file from which nothing can be recovered: zero
    bytes, no MCAP magic, or not one readable topic or message.  The damaged original is only ever removed
    (``keep_damaged=False``) once the recovered bag has been read back whole: a footer, and as many messages
    as were salvaged; otherwise it stays as ``NAME_0.mcap.damaged``."""
    bag_dir = Path(bag_dir)
    path = bag_dir / fmt.mcap_file_name(bag_dir)
    if not path.is_file():
        raise FileNotFoundError(f"{bag_dir}: no {path.name}")
    with open(path, "rb") as f:
        head = f.read(len(MCAP_MAGIC))
    if not head:
        raise NothingToRecover(f"{path}: empty file (0 bytes), nothing to recover; left as it is")
    if head != MCAP_MAGIC:
        raise NothingToRecover(f"{path}: not an MCAP file (no MCAP magic), nothing to recover; left as it is")
    probe: dict = {}
    readable = 0
    for record, _ in read_records(path, probe):
        readable += isinstance(record, (Message, Channel))
    if not probe["complete"] and readable == 0:
        why = probe["error"] or "no topic, no message"
        raise NothingToRecover(f"{path}: no readable topic or message ({why}), nothing to recover; "
                               f"left as it is")
    if probe["complete"]:
        report = rewrite(path, bag_dir)
        report["damaged_copy"] = ""
        return report
    # damaged: keep a copy of the original under another name first (a hard link where the file system has
    # them), so the rewrite below never destroys the only copy
    damaged = path.with_name(path.name + ".damaged")
    if damaged.exists():
        damaged.unlink()
    try:
        os.link(path, damaged)
    except OSError:
        import shutil
        shutil.copy2(path, damaged)
    try:
        report = rewrite(damaged, bag_dir, salvage=_salvage)
    except BaseException:
        if not path.exists():
            os.replace(damaged, path)
        raise
    verified = _read_back_whole(path, report["messages"])
    report["verified"] = verified
    if verified and not keep_damaged:
        damaged.unlink()
        report["damaged_copy"] = ""
    else:
        report["damaged_copy"] = str(damaged)
    return report


def _read_back_whole(path: Path, messages: int) -> bool:
    """True if ``path`` reads to its footer without damage and holds ``messages`` messages."""
    check: dict = {}
    count = sum(isinstance(r, Message) for r, _ in read_records(path, check))
    return check["complete"] and not check["error"] and count == messages
