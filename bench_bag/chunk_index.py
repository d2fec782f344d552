"""The chunk indexes of a long live journal, kept packed (about 80 bytes per chunk instead of a record's 390).

An MCAP writer keeps one ``ChunkIndex`` per chunk until ``finish()`` writes the summary. The recorder's live
journal closes a chunk on every flush (twice a second), so over a long run those records are a memory growth
linear in wall time (docs/reliability.md, "Soak"). ``PackedChunkIndexes`` holds the same fields as fixed-size
integers in one ``bytearray`` (56 bytes a chunk, ~80 with its slack; measured) and gives the records back, equal
field for field, when the summary is written: the file is byte-identical to what the plain writer writes
(tests/bench_bag/test_chunk_index.py).

It takes the place of the writer's own list (``pack_chunk_indexes``), which is a private attribute of
``mcap.writer.Writer``: where a future mcap has none, or one that already holds records, the writer is left as
it is (``False``) and keeps its own list.
"""
from __future__ import annotations

import struct

from mcap.records import ChunkIndex

_FIELDS = ("message_start_time", "message_end_time", "chunk_start_offset", "chunk_length",
           "message_index_length", "compressed_size", "uncompressed_size")
_RECORD = struct.Struct("<7Q")
_WRITER_LIST = "_Writer__chunk_indices"


class PackedChunkIndexes:
    """A list of MCAP chunk indexes without message index offsets (what a journal without message indexes
    has) stored packed; ``append`` and iteration are the list operations the writer uses."""

    def __init__(self):
        self._data = bytearray()
        self._compression: str | None = None

    def append(self, index: ChunkIndex) -> None:
        if index.message_index_offsets:
            raise ValueError("PackedChunkIndexes holds indexes without message index offsets only, got "
                             f"{len(index.message_index_offsets)} offsets")
        if self._compression is None:
            self._compression = index.compression
        elif index.compression != self._compression:
            raise ValueError(f"PackedChunkIndexes holds one compression, got {index.compression!r} after "
                             f"{self._compression!r}")
        self._data += _RECORD.pack(*(getattr(index, name) for name in _FIELDS))

    def __len__(self) -> int:
        return len(self._data) // _RECORD.size

    def __iter__(self):
        for values in _RECORD.iter_unpack(bytes(self._data)):
            yield ChunkIndex(message_index_offsets={}, compression=self._compression or "",
                             **dict(zip(_FIELDS, values)))

    @property
    def nbytes(self) -> int:
        """Bytes held for the indexes (``_RECORD.size`` per chunk)."""
        return len(self._data)


def pack_chunk_indexes(writer) -> bool:
    """Give an unstarted or empty ``mcap.writer.Writer`` a ``PackedChunkIndexes`` in place of its list of chunk
    indexes; False (nothing changed) when this mcap keeps them elsewhere or some are already held."""
    current = getattr(writer, _WRITER_LIST, None)
    if not isinstance(current, list) or current:
        return False
    setattr(writer, _WRITER_LIST, PackedChunkIndexes())
    return True
