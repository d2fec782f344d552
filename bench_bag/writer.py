"""A rosbag2-layout bag writer (folder + ``NAME_0.mcap`` + ``metadata.yaml``), no ROS import needed.

    w = BagWriter("bags/run1", run_metadata={"scenario": "nominal", "config_hash": "...", "git_revision": "..."})
    w.add_topic("/shaft/state", "bench_msgs/msg/ShaftState", [bag_format.qos_dict(depth=1000)], "RIHS01_...")
    w.write("/shaft/state", cdr_bytes, log_time_ns)
    w.close()

Format: see ``bench_bag.format`` (what rosbag2 Jazzy writes).  Durability: ``flush()`` closes the
open chunk, writes it and fsyncs; ``write`` and ``maybe_flush`` do so when ``flush_period_s`` of wall
time passed since the last flush, so a killed writer loses at most that much (``bag_recover``).
Run metadata goes into an MCAP metadata record ``bench_run`` and into ``custom_data`` of the bag info.

Determinism: the file holds no wall-clock value.  The canonical form of a bag (``bag_order``): every
channel first, in topic-name order, then the messages sorted by (log time, topic, cylinder, arrival),
in chunks closed by size (``chunk_size``) only.  The live file is a journal in call order whose chunks
also close on flushes (which follow wall time), so ``close()`` rewrites it in canonical form unless the
calls already were canonical.  The same topics and messages with the same times therefore give the same
bytes, whatever the order in which they arrived and however the flushes fell.

Memory: a writer keeps each chunk's index until ``close()`` writes the summary, a growth with the run's
wall time in a live journal (periodic flushes, a chunk per flush, rewritten at close).  A journal is
written without message indexes (``JOURNAL_INDEX_TYPES``), whose per-chunk offset of every channel was most
of that memory (about 2.5 kB per chunk with 25 topics); readers scan a chunk without them, and the canonical
rewrite, which every journal gets, writes them.  What is left of each chunk's index is kept packed, about
80 bytes instead of 390 (``bench_bag.chunk_index``).
"""
from __future__ import annotations

import os
import sys
import threading
import time
from pathlib import Path

import yaml
from mcap.reader import make_reader
from mcap.writer import CompressionType, IndexType, Writer

from bench_bag import format as fmt
from bench_bag import order as bag_order
from bench_bag.chunk_index import pack_chunk_indexes

RUN_METADATA_NAME = "bench_run"
LIBRARY = "virtual-test-bench bag_writer 1"
DEFAULT_CHUNK_SIZE = 1 << 20
DEFAULT_FLUSH_PERIOD_S = 0.5
JOURNAL_INDEX_TYPES = IndexType.ALL & ~IndexType.MESSAGE
"""Indexes of a live journal: no message indexes (see the module docstring)."""
_COMPRESSION = {"none": CompressionType.NONE, "": CompressionType.NONE,
                "zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4}


def fsync_write(path: Path, text: str) -> None:
    """Write a small text file atomically (temp file, fsync, rename)."""
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


class BagWriter:
    """Writes one bag. Not re-entrant across processes; thread-safe within one (one lock)."""

    def __init__(self, bag_dir, *, run_metadata: dict | None = None, chunk_size: int = DEFAULT_CHUNK_SIZE,
                 compression: str = "none", flush_period_s: float | None = DEFAULT_FLUSH_PERIOD_S,
                 ros_distro: str = fmt.ROS_DISTRO, canonical: bool = True, mcap_path=None,
                 write_metadata_yaml: bool = True):
        self.bag_dir = Path(bag_dir)
        if self.bag_dir.exists() and any(self.bag_dir.iterdir()) and mcap_path is None:
            raise FileExistsError(f"bag folder {self.bag_dir} exists and is not empty")
        self.bag_dir.mkdir(parents=True, exist_ok=True)
        self.file_name = fmt.mcap_file_name(self.bag_dir)
        self.path = Path(mcap_path) if mcap_path else self.bag_dir / self.file_name
        self.run_metadata = {str(k): str(v) for k, v in (run_metadata or {}).items()}
        self.ros_distro = ros_distro
        self.chunk_size = chunk_size
        self.compression = compression
        self.flush_period_s = flush_period_s
        self.canonical = canonical
        self.write_metadata_yaml = write_metadata_yaml
        self.topics: dict[str, dict] = {}   # name -> bag_format.bag_info topic entry (+ channel id, qos text)
        self._schemas: dict[str, int] = {}
        self._lock = threading.Lock()
        self._pending = 0          # messages written since the last flush()
        self.max_pending = 0       # the most messages ever held between two flushes (not yet on disk)
        self._irregular = False    # a flush closed a chunk before it was full
        self._unordered = False    # the calls were not in canonical order (see the module docstring)
        self._last_key: tuple = ()
        self._last_flush = time.monotonic()
        self._closed = False
        self._file = open(self.path, "wb")
        self._journal = canonical and flush_period_s is not None   # a live file, rewritten at close
        self._mcap = Writer(self._file, chunk_size=chunk_size, compression=_COMPRESSION[compression],
                            index_types=JOURNAL_INDEX_TYPES if self._journal else IndexType.ALL)
        if self._journal:
            pack_chunk_indexes(self._mcap)
        self._mcap.start(profile=fmt.PROFILE, library=LIBRARY)
        if self.run_metadata:
            self._mcap.add_metadata(RUN_METADATA_NAME, self.run_metadata)
        self._write_bag_info()
        self._sync()

    # ---- topics and messages ----------------------------------------------------------------------

    def add_topic(self, name: str, type_name: str, qos_profiles: list[dict] | str = (), type_hash: str = "",
                  definition_text: str | None = None) -> None:
        """Declare a topic before its first message. ``qos_profiles``: the publishers' offered QoS
        (``bag_format.qos_dict`` maps, or the YAML text as stored); ``definition_text``: the
        ``ros2msg`` schema (default: ``bag_format.full_definition(type_name)``). A second
        declaration of the same topic is ignored."""
        if definition_text is None:
            definition_text = fmt.full_definition(type_name)
        qos_text = qos_profiles if isinstance(qos_profiles, str) else fmt.qos_yaml(list(qos_profiles))
        with self._lock:
            if name in self.topics:
                return
            if self._last_key or any(t > name for t in self.topics):
                self._unordered = True  # canonical: every channel before the messages, in name order
            schema_id = self._schemas.get(type_name)
            if schema_id is None:
                schema_id = self._mcap.register_schema(type_name, fmt.SCHEMA_ENCODING, definition_text.encode())
                self._schemas[type_name] = schema_id
            channel_id = self._mcap.register_channel(
                name, fmt.MESSAGE_ENCODING, schema_id,
                {"offered_qos_profiles": qos_text, "topic_type_hash": type_hash})
            self.topics[name] = {"name": name, "type": type_name, "channel_id": channel_id,
                                 "offered_qos_profiles": fmt.parse_qos_yaml(qos_text),
                                 "type_description_hash": type_hash, "message_count": 0,
                                 "start_ns": None, "end_ns": None}

    def write(self, topic: str, data: bytes, log_time_ns: int, publish_time_ns: int | None = None) -> None:
        """Append one serialized (CDR) message. ``publish_time_ns`` defaults to the log time."""
        with self._lock:
            entry = self.topics[topic]
            t = int(log_time_ns)
            key = bag_order.sort_key(t, topic, entry["type"], data)
            if key < self._last_key:
                self._unordered = True
            self._last_key = key
            self._mcap.add_message(entry["channel_id"], t, bytes(data),
                                   t if publish_time_ns is None else int(publish_time_ns))
            entry["message_count"] += 1
            entry["start_ns"] = t if entry["start_ns"] is None else min(entry["start_ns"], t)
            entry["end_ns"] = t if entry["end_ns"] is None else max(entry["end_ns"], t)
            self._pending += 1
            self.max_pending = max(self.max_pending, self._pending)
            self._maybe_flush_locked()

    @property
    def message_count(self) -> int:
        return sum(t["message_count"] for t in self.topics.values())

    @property
    def pending_messages(self) -> int:
        """Messages accepted since the last flush: in memory, not yet written and fsynced (lost to a kill)."""
        return self._pending

    # ---- durability --------------------------------------------------------------------------------

    def maybe_flush(self) -> None:
        """``flush()`` if ``flush_period_s`` of wall time passed since the last one (call it from a timer)."""
        with self._lock:
            self._maybe_flush_locked()

    def _maybe_flush_locked(self) -> None:
        if (self.flush_period_s is not None and self._pending and not self._closed
                and time.monotonic() - self._last_flush >= self.flush_period_s):
            self._flush_locked()

    def flush(self) -> None:
        """Close the open chunk, write everything to the file and fsync it."""
        with self._lock:
            if not self._closed:
                self._flush_locked()

    def _flush_locked(self) -> None:
        if self._pending:
            self._irregular = True
        self._mcap.flush()
        self._sync()
        self._pending = 0
        self._last_flush = time.monotonic()

    def _sync(self) -> None:
        self._file.flush()
        os.fsync(self._file.fileno())

    # ---- bag info -----------------------------------------------------------------------------------

    def bag_info(self) -> dict:
        return fmt.bag_info(self.file_name, list(self.topics.values()), self.run_metadata, self.ros_distro)

    def _write_bag_info(self) -> None:
        self._mcap.add_metadata(fmt.ROSBAG2_METADATA_NAME,
                                {"serialized_metadata": fmt.dump_yaml(self.bag_info())})

    def close(self) -> dict:
        """Finish the file (summary, footer), write ``metadata.yaml``; returns the bag info."""
        with self._lock:
            if self._closed:
                return self.bag_info()
            self._closed = True
            # Close the last chunk first so the final bag-info record always follows the data
            # (the same layout whether or not flushes happened).
            not_canonical = self._irregular or self._unordered or self._journal
            self._mcap.flush()
            self._write_bag_info()
            self._mcap.finish()
            self._sync()
            self._file.close()
            info = self.bag_info()
        if self.write_metadata_yaml:  # before the rewrite: a kill during it leaves a valid bag
            fsync_write(self.bag_dir / "metadata.yaml", fmt.metadata_yaml(info))
        if self.canonical and not_canonical:
            try:
                report = rewrite(self.path, self.bag_dir, chunk_size=self.chunk_size, compression=self.compression,
                                 write_metadata_yaml=False, expect_messages=info["message_count"])
            except Exception as exc:  # the journal is a complete bag already: keep it
                print(f"bag_writer: canonical rewrite of {self.path} skipped: {exc}", file=sys.stderr)
            else:
                if report["info"] != info and self.write_metadata_yaml:  # keep it equal to the .mcap
                    fsync_write(self.bag_dir / "metadata.yaml", fmt.metadata_yaml(report["info"]))
                info = report["info"]
        return info

    def abandon(self) -> None:
        """Give up the file as it is on disk (after a failed write, e.g. ENOSPC): no summary, no metadata.yaml;
        ``bench recover`` restores what was flushed. Never raises."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            try:
                self._file.close()   # may flush buffered bytes; a partial record is what recover cuts off
            except OSError:
                pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def writer_metadata(records) -> tuple[dict, str]:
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


def _write_canonical(src: Path, dst: Path, bag_dir: Path, chunk_size: int, compression: str | None,
                     report: dict) -> dict:
    """Write the complete, indexed file ``src`` to ``dst`` in canonical form (``bag_order``); returns
    the bag info. Messages are read in log-time order chunk by chunk, so memory stays small."""
    with open(src, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        run_metadata, ros_distro = writer_metadata(reader.iter_metadata())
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
            write_metadata_yaml: bool = True, expect_messages: int | None = None, salvage=None) -> dict:
    """Write the readable content of ``src`` as the canonical ``bag_dir/NAME_0.mcap`` (replacing it).

    ``src`` must be complete and intact (a closed ``BagWriter`` file) unless ``salvage(src, dst, bag_dir,
    report)`` is given (``bench_bag.recover``), which first copies what is readable into an indexed file. Returns a report:
    messages, topics, complete (src had a footer), error (why reading stopped), skipped, info.
    With ``expect_messages``, a result with another message count raises and replaces nothing."""
    bag_dir = Path(bag_dir)
    final = bag_dir / fmt.mcap_file_name(bag_dir)
    tmp = final.with_name(final.name + ".rewrite")
    report: dict = {"complete": True, "error": ""} if salvage is None else {}
    src = Path(src)
    salvaged = None
    try:
        if salvage is not None:
            salvaged = final.with_name(final.name + ".salvage")
            salvage(src, salvaged, bag_dir, report)
            compression = report["compression"] if compression is None else compression
            src = salvaged
        info = _write_canonical(src, tmp, bag_dir, chunk_size, compression, report)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    finally:
        if salvaged is not None and salvaged.exists():
            salvaged.unlink()
    if expect_messages is not None and info["message_count"] != expect_messages:
        tmp.unlink()
        raise RuntimeError(f"rewrite read {info['message_count']} messages, expected {expect_messages}")
    os.replace(tmp, final)
    if write_metadata_yaml:
        fsync_write(bag_dir / "metadata.yaml", fmt.metadata_yaml(info))
    report.pop("compression", None)
    report.update(messages=info["message_count"], topics=len(info["topics_with_message_count"]), info=info)
    return report
