"""The packed chunk indexes of a live journal (bench_bag.chunk_index): the same file as the plain mcap writer
writes, and a fixed, small number of bytes per chunk."""
import io
import tracemalloc

import pytest
from mcap.reader import make_reader
from mcap.records import ChunkIndex
from mcap.writer import CompressionType, Writer

from bench_bag.chunk_index import PackedChunkIndexes, pack_chunk_indexes
from bench_bag.writer import JOURNAL_INDEX_TYPES, BagWriter


def _journal(packed: bool, compression: CompressionType, chunks: int) -> bytes:
    """A journal-like file: messages on two channels, a chunk closed after every third message."""
    out = io.BytesIO()
    writer = Writer(out, chunk_size=1 << 20, compression=compression, index_types=JOURNAL_INDEX_TYPES)
    if packed:
        assert pack_chunk_indexes(writer)
    writer.start(profile="ros2", library="test")
    schema = writer.register_schema("std_msgs/msg/Float64", "ros2msg", b"float64 data")
    channels = [writer.register_channel(f"/t{i}", "cdr", schema) for i in range(2)]
    for n in range(3 * chunks):
        writer.add_message(channels[n % 2], log_time=1_000_000 * n + 7 * (n % 3), data=bytes([n % 256]) * (8 + n),
                           publish_time=n)
        if n % 3 == 2:
            writer.flush()
    writer.finish()
    return out.getvalue()


@pytest.mark.parametrize("compression", [CompressionType.NONE, CompressionType.ZSTD])
def test_a_journal_with_packed_indexes_is_byte_identical_to_the_plain_writers(compression):
    plain, packed = _journal(False, compression, 40), _journal(True, compression, 40)
    assert packed == plain
    summary = make_reader(io.BytesIO(packed)).get_summary()
    assert len(summary.chunk_indexes) == 40
    assert [m.log_time for _, _, m in make_reader(io.BytesIO(packed)).iter_messages(log_time_order=True)] == \
        sorted(1_000_000 * n + 7 * (n % 3) for n in range(120))


def _index(n: int, compression: str = "") -> ChunkIndex:
    return ChunkIndex(message_start_time=n, message_end_time=n + 5, chunk_start_offset=100 * n + 2 ** 40,
                      chunk_length=90, message_index_offsets={}, message_index_length=0, compression=compression,
                      compressed_size=80 + n, uncompressed_size=2 ** 33 + n)


def test_packed_indexes_give_back_equal_records_and_take_a_fifth_of_the_memory():
    tracemalloc.start()
    try:
        start = tracemalloc.get_traced_memory()[0]
        records = [_index(n, "zstd") for n in range(10_000)]
        after_records = tracemalloc.get_traced_memory()[0]
        packed = PackedChunkIndexes()
        for record in records:
            packed.append(record)
        after_packed = tracemalloc.get_traced_memory()[0]
    finally:
        tracemalloc.stop()
    assert len(packed) == 10_000 and packed.nbytes == 56 * 10_000
    assert list(packed) == records
    per_record, per_packed = (after_records - start) / 10_000, (after_packed - after_records) / 10_000
    assert per_record > 300 and per_packed < 100, (per_record, per_packed)   # measured: 390 and 81 bytes


def test_packed_indexes_refuse_what_they_cannot_hold():
    packed = PackedChunkIndexes()
    with_offsets = _index(1)
    with_offsets.message_index_offsets[3] = 1234
    with pytest.raises(ValueError, match="message index offsets"):
        packed.append(with_offsets)
    packed.append(_index(1, "zstd"))
    with pytest.raises(ValueError, match="one compression, got 'lz4' after 'zstd'"):
        packed.append(_index(2, "lz4"))


def test_a_writer_already_holding_indexes_is_left_alone():
    writer = Writer(io.BytesIO(), index_types=JOURNAL_INDEX_TYPES)
    writer.start()
    channel = writer.register_channel("/t", "cdr", 0)
    writer.add_message(channel, log_time=1, data=b"x", publish_time=1)
    writer.flush()
    assert not pack_chunk_indexes(writer)
    writer.finish()


def test_a_live_bag_writer_keeps_its_chunk_indexes_packed(tmp_path):
    journal = BagWriter(tmp_path / "live", flush_period_s=0.5)
    assert isinstance(journal._mcap._Writer__chunk_indices, PackedChunkIndexes)
    journal.abandon()
    final = BagWriter(tmp_path / "final", flush_period_s=None)
    assert isinstance(final._mcap._Writer__chunk_indices, list)   # it writes message indexes
    final.close()
