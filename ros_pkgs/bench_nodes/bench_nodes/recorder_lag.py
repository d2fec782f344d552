"""How far the recorder is behind the graph (no ROS import): the numbers the recorder publishes on its lag topic.

The recorder writes each message into the bag in the callback that receives it, so what it has not recorded yet
is what DDS holds for it: samples delivered to its readers but not taken, and samples its publishers still hold
for it (back-pressure). It cannot count those directly, so it compares what it recorded with the newest block it
knows of: ``newest`` is fed from a probe (a best-effort, depth-1 subscription to one block topic that no executor
dispatches; the recorder takes its one sample when it reports, so it is the newest block DDS delivered, not the
next one in the recorder's queue) and from every block the recorder records. The lag is then

* ``lag_blocks`` = newest block index - the lowest "last recorded block" over the block topics (a topic that has
  recorded nothing yet counts as block -1 once a newest block is known);
* ``lag_sim_s`` = the sim time between the newest block's stamp and that lowest topic's last stamp (the whole
  newest block when nothing is recorded on that topic yet is not counted: 0 until its first block);
* ``unwritten`` = messages accepted into the bag but not yet on disk (``BagWriter.pending_messages``: between two
  flushes; a kill loses them).

The maxima are over the reports (the lag topic's period), not over every message.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class LagReport:
    newest_block: int          # the newest block index the recorder knows of (-1: none yet)
    recorded_block: int        # the lowest last-recorded block index over the block topics (-1: none)
    behind_topic: str          # the block topic with that lowest block ("" when there are no block topics)
    lag_blocks: int            # newest_block - recorded_block (0 before the first block)
    lag_sim_s: float           # sim time between the two blocks' stamps [s]
    unwritten: int             # messages accepted but not yet flushed to disk
    messages: int              # messages in the bag so far
    max_lag_blocks: int
    max_lag_sim_s: float
    max_unwritten: int

    def values(self) -> list[tuple[str, str]]:
        """(key, text) pairs in a fixed order, for a diagnostic_msgs KeyValue list."""
        return [("newest_block", str(self.newest_block)), ("recorded_block", str(self.recorded_block)),
                ("behind_topic", self.behind_topic), ("lag_blocks", str(self.lag_blocks)),
                ("lag_sim_s", f"{self.lag_sim_s:.6f}"), ("unwritten_messages", str(self.unwritten)),
                ("messages", str(self.messages)), ("max_lag_blocks", str(self.max_lag_blocks)),
                ("max_lag_sim_s", f"{self.max_lag_sim_s:.6f}"), ("max_unwritten_messages", str(self.max_unwritten))]

    def summary(self) -> str:
        return (f"lag max {self.max_lag_blocks} blocks, {self.max_lag_sim_s:.3f} s sim, "
                f"{self.max_unwritten} messages unwritten")


class LagTracker:
    """Keeps the newest known block and each block topic's last recorded block (see the module docstring)."""

    def __init__(self, block_topics=()) -> None:
        self.last: dict[str, tuple[int, int]] = {t: (-1, -1) for t in sorted(block_topics)}   # (index, stamp_ns)
        self.newest: tuple[int, int] = (-1, -1)
        self.max_lag_blocks = 0
        self.max_lag_sim_s = 0.0
        self.max_unwritten = 0

    def recorded(self, topic: str, index: int, stamp_ns: int) -> None:
        if topic in self.last and index > self.last[topic][0]:
            self.last[topic] = (index, stamp_ns)
        self.seen(index, stamp_ns)

    def seen(self, index: int, stamp_ns: int) -> None:
        """A block the recorder knows exists (recorded, or taken from the probe)."""
        if index > self.newest[0]:
            self.newest = (index, stamp_ns)

    def report(self, unwritten: int, messages: int, max_unwritten: int | None = None) -> LagReport:
        newest_index, newest_ns = self.newest
        behind, (index, stamp_ns) = ("", (-1, -1))
        if self.last:
            behind, (index, stamp_ns) = min(self.last.items(), key=lambda kv: (kv[1][0], kv[0]))
        lag_blocks = newest_index - index if newest_index >= 0 else 0
        lag_s = (newest_ns - stamp_ns) / 1e9 if newest_index >= 0 and index >= 0 else 0.0
        self.max_lag_blocks = max(self.max_lag_blocks, lag_blocks)
        self.max_lag_sim_s = max(self.max_lag_sim_s, lag_s)
        self.max_unwritten = max(self.max_unwritten, unwritten if max_unwritten is None else max_unwritten)
        return LagReport(newest_index, index, behind, lag_blocks, lag_s, unwritten, messages,
                         self.max_lag_blocks, self.max_lag_sim_s, self.max_unwritten)
