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






def recover(bag_dir, keep_damaged: bool = True) -> dict:
    """Make a bag folder whole again (see the module docstring); returns the ``rewrite`` report."""
    bag_dir = Path(bag_dir)
    path = bag_dir / fmt.mcap_file_name(bag_dir)
    if not path.is_file():
        raise FileNotFoundError(f"{bag_dir}: no {path.name}")
    probe: dict = {}
    for _ in read_records(path, probe):
        pass
    src = path
    if not probe["complete"] and keep_damaged:
        src = path.with_name(path.name + ".damaged")
        os.replace(path, src)
    report = rewrite(src, bag_dir, salvage=None if probe["complete"] else _salvage)
    report["damaged_copy"] = str(src) if src != path else ""
    return report
