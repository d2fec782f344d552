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

import yaml
from mcap.reader import make_reader
from mcap.records import Channel, Chunk, DataEnd, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import StreamReader, breakup_chunk

from bench_bag import format as fmt
from bench_bag import order as bag_order
from bench_bag.writer import DEFAULT_CHUNK_SIZE, RUN_METADATA_NAME, BagWriter, fsync_write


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


def _writer_metadata(records) -> tuple[dict, str]:
    """(run metadata, ros_distro) from a bag's MCAP metadata records, for a BagWriter that rewrites it."""
    run_metadata: dict = {}
    ros_distro = fmt.ROS_DISTRO
    for record in records:
        if record.name == RUN_METADATA_NAME:
            run_metadata = dict(record.metadata)
        elif record.name == fmt.ROSBAG2_METADATA_NAME:
            info = yaml.safe_load(record.metadata.get("serialized_metadata", "")) or {}
            ros_distro = info.get("ros_distro", ros_distro)
    return run_metadata, ros_distro


def _salvage(src: Path, dst: Path, bag_dir: Path, report: dict) -> None:
    """Copy the readable part of ``src`` into ``dst`` as a complete, indexed file, in file order.

    Fills ``report``: complete, error (see ``read_records``), compression (of the chunks read), skipped."""
    records = read_records(src, report)
    head = []  # metadata records written before any topic, which go to the new writer's constructor
    for record, comp in records:
        head.append((record, comp))
        if not isinstance(record, (Metadata, Header)):
            break
    run_metadata, ros_distro = _writer_metadata(r for r, _ in head if isinstance(r, Metadata))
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


def _write_canonical(src: Path, dst: Path, bag_dir: Path, chunk_size: int, compression: str | None,
                     report: dict) -> dict:
    """Write the complete, indexed file ``src`` to ``dst`` in canonical form (``bag_order``); returns
    the bag info. Messages are read in log-time order chunk by chunk, so memory stays small."""
    with open(src, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        run_metadata, ros_distro = _writer_metadata(reader.iter_metadata())
        if compression is None:
            compression = next((ci.compression for ci in summary.chunk_indexes), "")
        writer = BagWriter(bag_dir, run_metadata=run_metadata, chunk_size=chunk_size,
                           compression=compression or "none", flush_period_s=None, ros_distro=ros_distro,
                           canonical=False, mcap_path=dst, write_metadata_yaml=False)
        type_of: dict[str, str] = {}
        for channel in sorted(summary.channels.values(), key=lambda c: (c.topic, c.id)):
            schema = summary.schemas.get(channel.schema_id)
            if schema is None or channel.topic in type_of:
                continue
            type_of[channel.topic] = schema.name
            writer.add_topic(channel.topic, schema.name, channel.metadata.get("offered_qos_profiles", ""),
                             channel.metadata.get("topic_type_hash", ""), schema.data.decode())
        skipped = 0

        def messages():  # mcap's log-time order breaks ties by file position, i.e. arrival in a journal
            nonlocal skipped
            for _schema, channel, message in reader.iter_messages(log_time_order=True):
                if channel.topic in type_of:
                    yield channel.topic, message.data, message.log_time, message.publish_time
                else:
                    skipped += 1

        for topic, data, log_time, publish_time in bag_order.canonical(messages(), type_of):
            writer.write(topic, data, log_time, publish_time)
        report["skipped"] = report.get("skipped", 0) + skipped
        return writer.close()


def rewrite(src: Path, bag_dir: Path, *, chunk_size: int = DEFAULT_CHUNK_SIZE, compression: str | None = None,
            write_metadata_yaml: bool = True, expect_messages: int | None = None, indexed: bool = False) -> dict:
    """Write the readable content of ``src`` as the canonical ``bag_dir/NAME_0.mcap`` (replacing it).

    ``indexed``: ``src`` is known to be complete and intact (a closed ``BagWriter`` file); otherwise it is
    first read in file order up to the first damage into a temporary indexed copy. Returns a report:
    messages, topics, complete (src had a footer), error (why reading stopped), skipped, info.
    With ``expect_messages``, a result with another message count raises and replaces nothing."""
    bag_dir = Path(bag_dir)
    final = bag_dir / fmt.mcap_file_name(bag_dir)
    tmp = final.with_name(final.name + ".rewrite")
    report: dict = {"complete": True, "error": ""} if indexed else {}
    src = Path(src)
    salvage = None
    try:
        if not indexed:
            salvage = final.with_name(final.name + ".salvage")
            _salvage(src, salvage, bag_dir, report)
            compression = report["compression"] if compression is None else compression
            src = salvage
        info = _write_canonical(src, tmp, bag_dir, chunk_size, compression, report)
    finally:
        if salvage is not None and salvage.exists():
            salvage.unlink()
    if expect_messages is not None and info["message_count"] != expect_messages:
        tmp.unlink()
        raise RuntimeError(f"rewrite read {info['message_count']} messages, expected {expect_messages}")
    os.replace(tmp, final)
    if write_metadata_yaml:
        fsync_write(bag_dir / "metadata.yaml", fmt.metadata_yaml(info))
    report.pop("compression", None)
    report.update(messages=info["message_count"], topics=len(info["topics_with_message_count"]), info=info)
    return report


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
    report = rewrite(src, bag_dir, indexed=probe["complete"])
    report["damaged_copy"] = str(src) if src != path else ""
    return report
