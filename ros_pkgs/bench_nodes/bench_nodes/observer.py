"""Observer nodes (analyser, daq): off the lock-step, they read the physics topics raw, publish what they derive,
hold their first outputs until the recorder listens, and drain their backlog before they exit."""
from __future__ import annotations

import sys
import time

import rclpy
from rclpy.node import Node

from bench_nodes import compile_report
from bench_nodes.lockstep import (drain, expected_counts, flush_publishers, make_executor, publish_blocking,
                                  take_reported)
from bench_nodes.process_end import run_then_end
from bench_nodes.strays import BlockSequence
from bench_wire import topics
from bench_wire.qos import LOCKSTEP_QOS


class GatedPublisher:
    """A publisher that holds its messages until ``expected`` subscribers are matched (then keeps order),
    for the observer nodes (analyser, daq) whose first outputs the recorder must not miss."""

    def __init__(self, publisher, expected: int) -> None:
        self.publisher = publisher
        self.expected = int(expected)
        self._queue: list | None = [] if self.expected > 0 else None

    def publish(self, msg) -> None:
        if self._queue is None:
            publish_blocking(self.publisher, msg)
            return
        self._queue.append(msg)
        self.poll()

    @property
    def held(self) -> bool:
        """Messages are waiting for the expected subscribers."""
        return bool(self._queue)

    def poll(self) -> None:
        if self._queue is not None and self.publisher.get_subscription_count() >= self.expected:
            queue, self._queue = self._queue, None
            for msg in queue:
                publish_blocking(self.publisher, msg)


class ObserverNode(Node):
    """Base of the observers: raw subscriptions counted in ``messages_handled`` (what ``drain`` watches) and
    gated publishers with the counts of parameter ``expected_subscribers``."""

    def __init__(self, name: str, **kwargs) -> None:
        super().__init__(name, **kwargs)
        self.messages_handled = 0
        self._raw_topics: list[str] = []
        self.readers: dict = {}   # {subscription: callback} of subscribe_raw, for take_pending
        self._expected = expected_counts(self)
        self._gated: list[GatedPublisher] = []
        self.create_timer(0.1, lambda: [g.poll() for g in self._gated])
        self.strays = BlockSequence(self, first=0)   # on the bench's block topics: only the next block counts
        self.create_timer(0.5, self._watch_publishers)

    def _watch_publishers(self) -> None:
        for topic in self.strays_topics():
            if self.count_publishers(self.resolve_topic_name(topic)) > 1:
                self.strays.watch(topic)

    def strays_topics(self) -> list[str]:
        return [t for t in self._raw_topics if t in topics.BLOCK_PUBLISHER]

    def gated_publisher(self, msg_cls, topic: str) -> GatedPublisher:
        gated = GatedPublisher(self.create_publisher(msg_cls, topic, LOCKSTEP_QOS), self._expected.get(topic, 0))
        self._gated.append(gated)
        return gated

    def release_gates(self, executor, budget_s: float = 30.0) -> bool:
        """At shutdown: wait (spinning, at most ``budget_s``) until every gated publisher has its subscribers and
        has sent what it held, so a late-matched recorder still gets the first outputs; False if one stayed shut."""
        end = time.monotonic() + budget_s
        while any(g.held for g in self._gated) and time.monotonic() < end:
            for g in self._gated:
                g.poll()
            executor.spin_once(timeout_sec=0.05)
        shut = [g.publisher.topic_name for g in self._gated if g.held]
        if shut:
            self.get_logger().warning(f"no subscriber matched {', '.join(shut)} before the end: its output is lost")
        return not shut

    def finish(self) -> None:
        """Called once the backlog is drained, before the gates are released: a last output (none here)."""

    def subscribe_raw(self, msg_cls, topic: str, callback) -> None:
        """``callback(raw)`` for each message of the reliable keep-all block ``topic`` (on a bench block topic,
        a stray is dropped and reported first: bench_nodes.strays)."""
        sequenced = topic in topics.BLOCK_PUBLISHER
        self._raw_topics.append(topic)

        def counted(raw):
            self.messages_handled += 1
            if sequenced and not self.strays.accept(topic, raw):
                return
            callback(raw)

        self.readers[self.create_subscription(msg_cls, topic, counted, LOCKSTEP_QOS, raw=True)] = counted



def spin_observer(node: Node, kind: str = "events") -> int:
    """Spin an observer node (analyser, daq: counts ``messages_handled``) until SIGINT/SIGTERM or shutdown,
    then drain its backlog and flush what it published; returns the exit code. The node is not destroyed: its
    process ends without the DDS teardown (bench_nodes.process_end).
    (rclpy 7.1.6's EventsExecutor.spin() does not serve our subscriptions; spin_once in a loop does.)"""
    import signal

    import rclpy

    stop = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.append(1))
    executor = make_executor(kind)
    executor.add_node(node)
    while not stop and rclpy.ok():
        executor.spin_once(timeout_sec=0.1)
    readers = getattr(node, "readers", {})
    drain(executor, lambda: node.messages_handled, poll=lambda: take_reported(node, readers))
    if isinstance(node, ObserverNode):
        node.finish()
        node.release_gates(executor)
    flush_publishers(node.publishers, log=node.get_logger().info)
    executor.remove_node(node)
    print(f"{node.get_name()}: {node.messages_handled} messages ({compile_report.process_summary()})", flush=True)
    return 0



def run_observer(name: str, node_cls, argv: list[str] | None = None) -> int:
    """The executable of an observer: init rclpy, build ``node_cls`` (exit 2 naming the bad parameter), spin, and
    end the process once its outputs are flushed (bench_nodes.process_end)."""
    rclpy.init(args=[name, *(sys.argv[1:] if argv is None else argv)],
               signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    try:
        node = node_cls()
    except (ValueError, OSError) as exc:
        print(f"{name}: error: {exc}", file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    run_then_end(spin_observer, node)
