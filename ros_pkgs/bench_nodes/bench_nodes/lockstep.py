"""Lock-step block exchange for the bench's physics nodes (the Jacobi schedule of docs/components.md).

A physics node advances block k only from block k-1 of each of its inputs, publishes block k, and waits.
Published ``block_index`` = number of blocks completed: 0 is the initial state (one sample at
``start_deg``, ``n_deg`` = 0), b >= 1 is sim_core block k = b - 1.

Start: a node publishes its initial state only once every output has as many matched subscriptions as
the launcher told it to expect (``expected_subscribers``), so nothing is lost to discovery. QoS is
reliable + keep-all: a slow reader (recorder, analyser) slows the graph down rather than losing data.

Faults: a message whose block index is not the next one expected, an input whose publisher disappears,
or no progress for ``timeout_s`` of wall time: the node publishes an ERROR on /diagnostics naming the
topic and its publisher, and stops with ``LockstepError``.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile

from bench_nodes import parameters
from bench_wire.cdr import encode_message
from bench_wire.header import read_header
from bench_wire.qos import DIAGNOSTICS_QOS, LOCKSTEP_QOS


class LockstepError(RuntimeError):
    """The block exchange broke: a missing, late or out-of-order block, or a vanished partner."""


def publish_blocking(pub, msg, timeout_s: float = 120.0) -> None:
    """Publish on a reliable keep-all topic, waiting while a slow reader's history is full.

    A message object goes out as its canonical CDR bytes (``encode_message``, zero padding): a typed
    ``publish`` (rmw_fastrtps) leaves stale bytes of an earlier message in the alignment padding, which
    depend on the DDS buffer pool's timing and would make the recorded bag differ from run to run.

    Fast DDS gives up a write after its max blocking time (100 ms) when a reader has not taken its samples
    yet; that is back-pressure, not a fault, so retry until ``timeout_s`` has passed and only then raise."""
    from rclpy._rclpy_pybind11 import RCLError

    data = msg if isinstance(msg, (bytes, bytearray, memoryview)) else encode_message(msg)
    deadline = time.monotonic() + timeout_s
    while True:
        try:
            pub.publish(bytes(data))
            return
        except RCLError as exc:
            if "cannot publish" not in str(exc) or time.monotonic() > deadline:
                raise LockstepError(f"publishing on {pub.topic_name} failed for {timeout_s:.0f} s: {exc}") from exc
            time.sleep(0.005)


@dataclass
class _Input:
    topic: str
    msg_cls: type
    pending: dict = field(default_factory=dict)
    last_index: int = -1
    publisher_seen: bool = False
    publisher_names: str = "?"


class LockstepNode(Node):
    """Base class: subclasses declare inputs/outputs, then implement ``initial_msgs`` and ``advance_msgs``."""

    def __init__(self, name: str, **kwargs) -> None:
        super().__init__(name, **kwargs)
        self.started = False
        self.timeout_s = parameters.declare(
            self, "timeout_s", 2.5, "wall seconds without the next block before the node reports a lock-step "
            "fault (/diagnostics) and stops; applied at once when changed", min_value=0.05, max_value=86400.0,
            apply=lambda v: setattr(self, "timeout_s", float(v)))
        self.start_timeout_s = parameters.declare(
            self, "start_timeout_s", 120.0, "wall seconds to wait at start until every output has its expected "
            "subscribers (expected_subscribers); changeable until the node has started",
            min_value=0.1, max_value=86400.0, apply=lambda v: setattr(self, "start_timeout_s", float(v)),
            refuse=lambda v: "the node has started: the start wait is over" if self.started else "")
        self.stop_after_blocks = parameters.declare(
            self, "stop_after_blocks", 0, "blocks to compute before the node finishes (0 = until /bench/status "
            "says STOPPED or the process is stopped); per run", read_only=True, min_value=0, max_value=2 ** 31 - 1)
        self._expected = expected_counts(self)
        self._inputs: dict[str, _Input] = {}
        self._outputs: dict[str, object] = {}
        self._diag = self.create_publisher(DiagnosticArray, "/diagnostics", DIAGNOSTICS_QOS)
        self.blocks_done = 0  # published block index of our latest output
        self.started_at = self.finished_at = None  # wall clock (monotonic) of the initial state, last block
        self.finished = False
        self.error: LockstepError | None = None
        # set by spin_until_done: once this process is told to stop (Ctrl-C reaches every node at once), a
        # partner that stops first is the same stop, not a fault
        self.stop_requested = lambda: False
        self._last_progress = time.monotonic()
        self._created = time.monotonic()
        self._status_sub = None
        self._stop_at: int | None = None
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._watchdog = self.create_timer(0.25, self._check_health, clock=steady)

    # --- declaration -------------------------------------------------------------------------------
    def add_input(self, topic: str, msg_cls: type) -> None:
        """Subscribe raw to a block topic: ``advance_msgs`` gets the CDR bytes (decode with bench_wire)."""
        inp = _Input(topic, msg_cls)
        self._inputs[topic] = inp
        self.create_subscription(msg_cls, topic, lambda raw, i=inp: self._on_message(i, raw), LOCKSTEP_QOS,
                                 raw=True)

    def follow_bench_status(self, topic: str, msg_cls: type, qos: QoSProfile) -> None:
        """Finish cleanly when the bench status says STOPPED (a stop request or the end of the run)."""
        def on_status(msg):
            if msg.state == "STOPPED" and not self.finished:
                # finish once we have produced the block the clock owner stopped at
                self._stop_at = int(msg.block_index)
                self._try_advance()
                if self.blocks_done >= self._stop_at:
                    self.finished = True

        self._status_sub = self.create_subscription(msg_cls, topic, on_status, qos)

    def add_output(self, topic: str, msg_cls: type, qos: QoSProfile = LOCKSTEP_QOS):
        pub = self.create_publisher(msg_cls, topic, qos)
        self._outputs[topic] = pub
        return pub

    # --- to implement ------------------------------------------------------------------------------
    def initial_msgs(self) -> dict[str, object]:
        """Messages (topic -> msg, CDR bytes, or a list of them) of the initial state, block index 0."""
        raise NotImplementedError

    def advance_msgs(self, block_index: int, inputs: dict[str, bytes]) -> dict[str, object]:
        """Messages of block ``block_index`` (>= 1) from the inputs (CDR bytes) of block ``block_index - 1``."""
        raise NotImplementedError

    # --- machinery ---------------------------------------------------------------------------------
    def _ready_to_start(self) -> bool:
        for topic, count in self._expected.items():
            pub = self._outputs.get(topic)
            if pub is not None and pub.get_subscription_count() < count:
                return False
        return True

    def flush_outputs(self, timeout_s: float = 5.0) -> bool:
        """Wait until every subscriber acknowledged our messages (call before the process exits)."""
        from rclpy.duration import Duration

        try:
            return all(pub.wait_for_all_acked(Duration(seconds=timeout_s)) for pub in self._outputs.values())
        except Exception:  # the context is already shut down (Ctrl-C, a crash): nothing left to flush
            return False

    def _publish(self, msgs: dict[str, object]) -> None:
        for topic, msg in msgs.items():
            for m in msg if isinstance(msg, list) else [msg]:
                publish_blocking(self._outputs[topic], m)

    def _fail(self, text: str, topic: str = "") -> None:
        if self.error is not None:
            return
        self.error = LockstepError(f"{self.get_name()}: {text}")
        status = DiagnosticStatus(level=DiagnosticStatus.ERROR, name=self.get_fully_qualified_name(),
                                  message=text, hardware_id="virtual-bench")
        status.values = [KeyValue(key="topic", value=topic), KeyValue(key="blocks_done", value=str(self.blocks_done))]
        arr = DiagnosticArray(status=[status])
        arr.header.stamp = self.get_clock().now().to_msg()
        self._diag.publish(arr)
        self.get_logger().error(text)

    def _on_message(self, inp: _Input, raw: bytes) -> None:
        index = read_header(raw).block_index
        expected = inp.last_index + 1
        if index != expected:
            self._fail(f"out-of-order block on {inp.topic}: got block {index}, expected {expected}"
                       f" (from {inp.publisher_names})", inp.topic)
            return
        inp.last_index = index
        inp.pending[index] = raw
        self._try_advance()

    def _try_advance(self) -> None:
        while self.started and not self.finished and self.error is None:
            need = self.blocks_done  # inputs of block index b-1 = our latest
            if not all(need in inp.pending for inp in self._inputs.values()):
                return
            inputs = {t: inp.pending.pop(need) for t, inp in self._inputs.items()}
            self._publish(self.advance_msgs(need + 1, inputs))
            self.blocks_done += 1
            self._last_progress = time.monotonic()
            if (self.stop_after_blocks and self.blocks_done >= self.stop_after_blocks) or (
                    self._stop_at is not None and self.blocks_done >= self._stop_at):
                self.finished = True
                self.finished_at = time.monotonic()

    def _check_health(self) -> None:
        if self.error is not None or self.finished or self.stop_requested():
            return
        now = time.monotonic()
        self._try_advance()  # use what has arrived before judging who is missing
        if self.finished or self.error is not None:
            return
        for inp in self._inputs.values():
            if not inp.publisher_seen:  # names once (for error messages), then the cheap count
                infos = self.get_publishers_info_by_topic(inp.topic)
                if infos:
                    inp.publisher_seen = True
                    inp.publisher_names = ", ".join(sorted(i.node_name for i in infos))
            elif self.count_publishers(inp.topic) == 0 and self.started and self.blocks_done not in inp.pending:
                self._fail(f"input {inp.topic} lost its publisher ({inp.publisher_names}): it stopped or died",
                           inp.topic)
                return
        if not self.started:
            if self._ready_to_start():
                self.started = True
                self.started_at = time.monotonic()
                self._publish(self.initial_msgs())
                self._last_progress = now
                self._try_advance()
            elif now - self._created > self.start_timeout_s:
                missing = [t for t, c in self._expected.items()
                           if t in self._outputs and self._outputs[t].get_subscription_count() < c]
                self._fail(f"start timeout: subscribers missing on {', '.join(missing)}")
            return
        if self._inputs and now - self._last_progress > self.timeout_s:
            late = [f"{inp.topic} ({inp.publisher_names})" for inp in self._inputs.values()
                    if self.blocks_done not in inp.pending]
            self._fail(f"timeout: no block {self.blocks_done} after {self.timeout_s:.1f} s on " + ", ".join(late),
                       late[0] if late else "")


def make_executor(kind: str = "events"):
    """The executor for the hot path: rclpy's EventsExecutor (far faster), or the single-threaded one."""
    import rclpy.executors

    if kind == "events":
        from rclpy.experimental import EventsExecutor

        return EventsExecutor()
    return rclpy.executors.SingleThreadedExecutor()


def spin_until_done(node: LockstepNode, executor=None, extra_nodes=(), stop=lambda: False) -> None:
    """Spin ``node`` (and ``extra_nodes``) until it finishes its blocks or ``stop()`` says so (a signal);
    raise its LockstepError if it fails."""
    executor = executor or make_executor()
    node.stop_requested = stop
    executor.add_node(node)
    for other in extra_nodes:
        executor.add_node(other)
    try:
        while not node.finished and node.error is None and not stop():
            executor.spin_once(timeout_sec=0.1)
    finally:
        # on a fault, give the recorder a moment for our last messages but do not wait for a dead partner
        node.flush_outputs(5.0 if node.error is None else 0.5)
        executor.remove_node(node)
    if node.error is not None:
        raise node.error


def expected_counts(node: Node) -> dict[str, int]:
    """{topic: count} of the node's read-only parameter expected_subscribers ('topic=count' entries, from the
    launcher), declared here if needed: the node's first messages on a topic wait for that many subscribers."""
    if not node.has_parameter("expected_subscribers"):
        parameters.declare(
            node, "expected_subscribers", [""], "'topic=count' entries: the node publishes on an output topic "
            "only once it has that many matched subscriptions, so that nothing is lost to discovery (the "
            "launcher derives the counts from the graph); per run", read_only=True,
            constraints="each entry 'topic=count', count >= 0; an empty entry is ignored")
    return parameters.parse_counts("expected_subscribers", node.get_parameter("expected_subscribers").value)


def drain(executor, activity, idle_s: float = 0.5, max_s: float = 120.0) -> None:
    """Keep executing what DDS has already delivered until no message arrives for ``idle_s`` (at most
    ``max_s``): an observer that is told to stop finishes its backlog instead of dropping it.
    ``activity()`` is a count of the messages handled so far (timers do not count)."""
    end = time.monotonic() + max_s
    while time.monotonic() < end:
        before = activity()
        quiet_until = time.monotonic() + idle_s
        while time.monotonic() < quiet_until:
            executor.spin_once(timeout_sec=0.05)
        if activity() == before:
            return
