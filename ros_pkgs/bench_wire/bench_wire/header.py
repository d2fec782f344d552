"""The BlockHeader every block message starts with: its values, and reading them from the wire bytes."""
from __future__ import annotations

import struct
from typing import NamedTuple


class Header(NamedTuple):
    """The BlockHeader values: block_index, start_deg, n_deg and the stamp (sec, nanosec)."""

    block_index: int
    start_deg: int
    n_deg: int
    sec: int = 0
    nanosec: int = 0

    @classmethod
    def make(cls, block_index: int, start_deg: int, n_deg: int, stamp_s: float) -> "Header":
        """Stamp from seconds, rounded to the nanosecond like convert.time_msg."""
        ns = int(round(stamp_s * 1e9))
        return cls(int(block_index), int(start_deg), int(n_deg), ns // 1_000_000_000, ns % 1_000_000_000)

    @classmethod
    def of_window(cls, window, start_time_s: float) -> "Header":
        """What convert.fill_header writes: index window.index + 1, or 0/0/0 for ``window`` None."""
        if window is None:
            return cls.make(0, 0, 0, start_time_s)
        return cls.make(window.index + 1, window.start_deg, window.n_deg, start_time_s)

    @property
    def wire_values(self) -> tuple:
        """The values in the wire order of BlockHeader (stamp.sec, stamp.nanosec, block_index, start_deg,
        n_deg): a message codec's first five prefix scalars."""
        return self.sec, self.nanosec, self.block_index, self.start_deg, self.n_deg

    @property
    def stamp_s(self) -> float:
        """Like convert.time_seconds."""
        return self.sec + self.nanosec * 1e-9

    @property
    def window(self):
        """Like convert.window_of: the sim_core BlockWindow, None for the initial state."""
        from sim_core.records import BlockWindow

        if self.block_index == 0:
            return None
        return BlockWindow(index=self.block_index - 1, start_deg=self.start_deg, n_deg=self.n_deg)


# BlockHeader as the first field: stamp.sec i32 @0, nanosec u32 @4, block_index u64 @8, start_deg i64 @16,
# n_deg u32 @24 (relative to the origin)
_HEADER = struct.Struct("<4xiIQqI")


def read_header(raw) -> Header:
    """The BlockHeader of any message whose first field is ``header: BlockHeader`` (no other decoding)."""
    sec, nanosec, block_index, start_deg, n_deg = _HEADER.unpack_from(raw)
    return Header(block_index, start_deg, n_deg, sec, nanosec)
