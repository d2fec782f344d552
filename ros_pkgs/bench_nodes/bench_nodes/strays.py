"""Messages that do not belong to the bench: a block topic accepts only the next block of its own publisher.

Per-message publisher identity is not available here: rclpy 7.1's message info carries no publisher GID, and
its EventsExecutor (the bench's executor) cannot deliver message info at all (a callback taking it fails with
``SystemError``, measured). The bench's own block publishers are known instead by what they send: on a
reliable keep-all block topic the bench's publisher delivers blocks 0, 1, 2, ... in order, one each. So a message
whose block index is not the next one expected on its topic is a stray: it is dropped (never used, never
recorded), counted, and reported on /diagnostics (level WARN) naming the publishers of the topic that are not
the bench's own (``bench_wire.topics.BLOCK_PUBLISHER``), as DDS discovery lists them; it is never a fault.

What this cannot tell apart: a stray that carries exactly the next block index and arrives before the bench's
own message is taken for it (and the bench's own one is then dropped as a repeat). A stray typed by hand
(``ros2 topic pub``) carries such an index only by chance; docs/reliability.md.
"""
from __future__ import annotations

from collections import Counter

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from bench_wire import topics
from bench_wire.header import read_header
from bench_wire.qos import DIAGNOSTICS_QOS

UNKNOWN = "_NODE_NAME_UNKNOWN_"   # rmw's node name of an endpoint whose participant is not fully discovered


def own_publisher(topic: str) -> str | None:
    """The bench node that publishes block ``topic`` (also under a namespace: /NAME/shaft/state)."""
    for name, node in topics.BLOCK_PUBLISHER.items():
        if topic == name or topic.endswith(name):
            return node
    return None


def foreign_publishers(node, topic: str) -> list[str]:
    """'name (namespace, gid ..)' of each publisher on ``topic`` that is not the bench's own for it."""
    own = own_publisher(topic)
    out = []
    for info in node.get_publishers_info_by_topic(node.resolve_topic_name(topic)):
        if own is not None and info.node_name == own:
            continue
        gid = "".join(f"{b:02x}" for b in bytes(info.endpoint_gid))
        name = info.node_name if info.node_name != UNKNOWN else "a node not yet named by discovery"
        out.append(f"{name} (namespace {info.node_namespace}, gid {gid})")
    return sorted(out)


class BlockSequence:
    """Accepts on each block topic block 0, 1, 2, ... once each (``first``: the first index expected; None =
    whatever arrives first, for a recorder joining a running graph); drops and reports everything else."""

    def __init__(self, node, first: int | None = 0, diagnostics=None) -> None:
        self.node = node
        self.first = first
        self.last: dict[str, int] = {}
        self.dropped: Counter = Counter()
        self._diag = diagnostics or node.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, DIAGNOSTICS_QOS)
        self.foreign_seen: dict[str, list[str]] = {}

    def expected(self, topic: str) -> int | None:
        last = self.last.get(topic)
        if last is None:
            return self.first
        return last + 1

    def accept(self, topic: str, raw) -> bool:
        index = read_header(raw).block_index
        expected = self.expected(topic)
        if expected is None or index == expected:
            self.last[topic] = index
            return True
        self._report(topic, index, expected)
        return False

    def watch(self, topic: str, resolved: str = "") -> None:
        """Remember foreign publishers on ``topic`` now (a short-lived one may be gone when its message is handled)."""
        foreign = foreign_publishers(self.node, resolved or topic)
        if foreign:
            self.foreign_seen[topic] = foreign

    def report_status(self, topic: str, index: int, blocks_done: int) -> None:
        """A STOPPED status at a block the bench's clock owner cannot be at (we are at ``blocks_done``)."""
        self._report(topic, index, blocks_done, what="a STOPPED status")

    def _report(self, topic: str, index: int, expected: int, what: str = "") -> None:
        self.dropped[topic] += 1
        n = self.dropped[topic]
        if n > 10 and n % 100:   # a flood: report the first ten, then every hundredth
            return
        foreign = foreign_publishers(self.node, topic) or self.foreign_seen.get(topic) or [
            "a publisher that left the graph before it could be named"]
        what = what or f"block {index} where block {expected} was next"
        if "STOPPED" in what:
            what += f" at block {index} while this node is at block {expected}"
        text = (f"dropped a stray message on {topic}: {what}; publisher "
                f"not of this bench: {'; '.join(foreign)} ({n} dropped on this topic)")
        status = DiagnosticStatus(level=DiagnosticStatus.WARN, name=self.node.get_fully_qualified_name(),
                                  message=text, hardware_id="virtual-bench")
        status.values = [KeyValue(key="topic", value=topic), KeyValue(key="foreign_publisher", value="; ".join(foreign)),
                         KeyValue(key="stray_block_index", value=str(index)),
                         KeyValue(key="dropped", value=str(n))]
        arr = DiagnosticArray(status=[status])
        arr.header.stamp = self.node.get_clock().now().to_msg()
        self._diag.publish(arr)
        self.node.get_logger().warning(text)
