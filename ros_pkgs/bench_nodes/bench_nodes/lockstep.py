"""Lock-step block exchange for the bench's physics nodes (the Jacobi schedule of docs/components.md).

A physics node advances block k only from block k-1 of each of its inputs, publishes block k, and waits.
Published ``block_index`` = number of blocks completed: 0 is the initial state (one sample at
``start_deg``, ``n_deg`` = 0), b >= 1 is sim_core block k = b - 1.

Start: a node publishes its initial state only once every output has as many matched subscriptions as
the launcher told it to expect (``expected_subscribers``), so nothing is lost to discovery. QoS is
reliable + keep-all: a slow reader (recorder, analyser) slows the graph down rather than losing data.

Faults: an input whose publisher is gone (its process exited, or DDS declared its participant lost: the
lease of config/dds_profile.xml, 8 s) is a fault: the node publishes an ERROR on /diagnostics naming the topic
and the lost publisher, and stops with ``LockstepError``. Waiting is not: a busy machine may hold a partner
for seconds, so a block that is late by ``stall_warn_s`` of wall time is a warning in the node's log
(/rosout; not /diagnostics, which is recorded) naming the late inputs, and the node keeps waiting.

A stall is bounded all the same. While it waits, the node takes what its block readers hold directly
(``take_pending``): a sample that DDS delivered but whose new-data event the executor never dispatched would
otherwise wait forever, since in lock-step nothing else arrives on that topic until this node publishes. What
such a poll recovers is logged and counted (``recovered``). A block still missing after the stall budget while
its publisher is alive is a fault naming the late inputs: the budget is ``stall_fault_s`` of wall time or
``STALL_FAULT_BLOCKS`` times the mean wall time of a block so far, whichever is longer, so a machine that runs
the whole graph slowly gets a proportionally longer budget (``timeout_s`` > 0: a fixed wall budget instead).
A message whose block index is not the next one expected is a stray (bench_nodes.strays): dropped,
counted, reported, never a fault. At start, a node that waited ``start_timeout_s`` for its subscribers names
every node that has not come up (``expected_subscriber_nodes``).

Stop: ``request_stop()`` (the executables call it on SIGINT/SIGTERM) also ends a publish that waits on
back-pressure, so a node asked to stop never hangs in a publish; its process then ends without the DDS teardown
(bench_nodes.process_end).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile

from bench_nodes import parameters
from bench_nodes.stop_flag import StopFlag
from bench_nodes.strays import UNKNOWN, BlockSequence
from bench_wire.cdr import encode_message
from bench_wire.header import read_header
from bench_wire.qos import DIAGNOSTICS_QOS, LOCKSTEP_QOS


class LockstepError(RuntimeError):
    """The block exchange broke: a partner is gone, or (opt-in ``timeout_s``) a block is late."""


STALL_FAULT_BLOCKS = 500   # a stall longer than this many mean block times (and stall_fault_s) is a fault
POLL_AFTER_S = 0.5         # wall seconds without progress before the readers are polled directly


def take_pending(node: Node, callbacks: dict) -> int:
    """Take every sample that ``node``'s raw subscriptions in ``callbacks`` ({subscription: callback}) hold
    and hand each to its callback, bypassing the executor; returns the number taken. Used when a node waits:
    a sample already in the reader whose new-data event was never dispatched is then not lost to a hang."""
    taken = 0
    for sub, callback in callbacks.items():
        while True:
            try:
                with sub.handle:
                    got = sub.handle.take_message(sub.msg_type, sub.raw)
            except Exception:   # destroyed (shutting down): nothing to take
                break
            if got is None:
                break
            taken += 1
            callback(got[0])
    return taken


def take_reported(node: Node, readers: dict) -> int:
    """``take_pending`` at the end of an observer's drain, logged when it found samples never dispatched."""
    taken = take_pending(node, readers)
    if taken:
        node.get_logger().warning(f"recovered {taken} sample(s) that had arrived but were not dispatched by the "
                                  "executor")
    return taken


class StopRequested(Exception):
    """This process was asked to stop (SIGINT/SIGTERM) while a publish waited on back-pressure."""


STOP = StopFlag()   # set by request_stop(): this process is stopping
STOP_BUDGET_S = 5.0        # a physics process asked to stop is gone within this many wall seconds


def request_stop() -> None:
    """Mark this process as stopping (signal-safe): a publish waiting on back-pressure gives up at once."""
    STOP.set()


def publish_blocking(pub, msg, timeout_s: float | None = None, warn_after_s: float | None = None, warn=None) -> None:
    """Publish on a reliable keep-all topic, waiting while a slow reader's history is full.

    A message object goes out as its canonical CDR bytes (``encode_message``, zero padding): a typed
    ``publish`` (rmw_fastrtps) leaves stale bytes of an earlier message in the alignment padding, which
    depend on the DDS buffer pool's timing and would make the recorded bag differ from run to run.

    Fast DDS gives up a write after its max blocking time (100 ms) when a reader has not taken its samples
    yet; that is back-pressure, not a fault, so retry: for as long as it takes (a reader that is gone is
    unmatched by DDS, which ends the wait), or ``timeout_s`` if given; ``request_stop()`` ends the wait with
    StopRequested. A wait longer than ``warn_after_s`` is said once through ``warn(text)``: the partners that wait
    for this node's block then name this node as late, while what holds it is a slower reader of its output (an
    observer or the recorder, up to the DDS history bound behind)."""
    from rclpy._rclpy_pybind11 import RCLError

    data = msg if isinstance(msg, (bytes, bytearray, memoryview)) else encode_message(msg)
    t0 = time.monotonic()
    deadline = None if timeout_s is None else t0 + timeout_s
    warned = warn is None or warn_after_s is None
    data = bytes(data)
    while True:
        try:
            pub.publish(data)
            return
        except RCLError as exc:
            now = time.monotonic()
            if "cannot publish" not in str(exc) or (deadline is not None and now > deadline):
                raise LockstepError(f"publishing on {pub.topic_name} failed: {exc}") from exc
            if STOP.is_set():
                raise StopRequested(f"stopped while publishing on {pub.topic_name}") from None
            if not warned and now - t0 > warn_after_s:
                warn(f"publishing on {pub.topic_name} has waited {now - t0:.1f} s for a reader whose history is full "
                     "(back-pressure: a slower reader, an observer or the recorder, holds the graph; still waiting)")
                warned = True
            time.sleep(0.005)


# At the end of a run, how long a status topic (/diagnostics, /bench/status, /clock: keep-last, or the
# observers' keep-all /diagnostics) may wait for its acknowledgements. Its readers are the recorder, which
# acknowledges within a heartbeat (0.1 s), and lock-step partners or alarm listeners (dyno, fuel pump) that may
# have ended already without acknowledging the last reports (a process ends without the DDS teardown,
# bench_nodes.process_end): waiting for them would last until DDS drops them (the 8 s lease), in every run.
STATUS_FLUSH_S = 2.0


def carries_backlog(pub) -> bool:
    """A data topic whose reader may hold a backlog at the end of a run: keep-all (the block topics, the
    observers' outputs), /diagnostics excepted. Such a reader acknowledges as it takes, so a slow observer's
    samples wait in this writer until it gets to them."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.qos import HistoryPolicy

    return pub.qos_profile.history == HistoryPolicy.KEEP_ALL and pub.msg_type is not DiagnosticArray


def flush_publishers(publishers, budget_s: float | None = None, stop=lambda: False, log=None) -> bool:
    """Wait until every matched subscriber acknowledged what ``publishers`` published (before the process
    ends), the data topics first (``carries_backlog``), the status topics last: in slices of at most a second
    while a publisher still has subscribers, ``budget_s`` in all if given. By default no wall-clock cap for the
    data topics, so that a slow reader on a loaded machine gets its whole backlog (a reader that vanished is
    unmatched by DDS when its lease ends), and STATUS_FLUSH_S for the status topics; ``stop()`` ends the wait.
    ``log(text)`` is told how long the data took when it was more than a second. True when the data topics were
    acknowledged by every reader (the status topics' acknowledgements are not counted: see STATUS_FLUSH_S)."""
    from rclpy.duration import Duration

    def flush(pubs, end):
        acked = True
        for pub in pubs:
            while True:
                left = 1.0 if end is None else end - time.monotonic()
                if left <= 0 or stop():
                    return False
                if pub.wait_for_all_acked(Duration(seconds=min(1.0, left))):
                    break
                if pub.get_subscription_count() == 0:
                    acked = False
                    break
        return acked

    data, status = [], []
    for pub in publishers:
        (data if carries_backlog(pub) else status).append(pub)
    t0 = time.monotonic()
    end = None if budget_s is None else t0 + budget_s   # a budget is for the whole call
    try:
        acked = flush(data, end)
        if log is not None and time.monotonic() - t0 > 1.0:
            log(f"waited {time.monotonic() - t0:.1f} s until the readers had our last messages "
                f"({'all' if acked else 'not all'} acknowledged)")
        flush(status, end or time.monotonic() + STATUS_FLUSH_S)
    except Exception:  # the context is already shut down (Ctrl-C, a crash): nothing left to deliver
        return False
    return acked


@dataclass
class _Input:
    topic: str
    msg_cls: type
    pending: dict = field(default_factory=dict)
    last_index: int = -1
    publisher_seen: bool = False
    publisher_names: str = "?"
    publisher_count: int = 0
    resolved: str = ""       # the topic name after remapping (bench up --namespace)
    recovered: int = 0       # samples taken by a poll that the executor had not dispatched


class LockstepNode(Node):
    """Base class: subclasses declare inputs/outputs, then implement ``initial_msgs`` and ``advance_msgs``."""

    def __init__(self, name: str, **kwargs) -> None:
        super().__init__(name, **kwargs)
        self.started = False
        self.timeout_s = parameters.declare(
            self, "timeout_s", 0.0, "wall seconds without the next block before the node reports a lock-step "
            "fault (/diagnostics) and stops, a fixed budget; 0 = the stall budget (stall_fault_s, scaled with the "
            "block time); applied at once when changed", min_value=0.0, max_value=86400.0,
            apply=lambda v: setattr(self, "timeout_s", float(v)))
        self.stall_fault_s = parameters.declare(
            self, "stall_fault_s", 60.0, "least wall seconds without the next block, while its publisher is alive, "
            f"before the node reports a lock-step fault naming the late inputs; the budget is the longer of this and "
            f"{STALL_FAULT_BLOCKS} mean block times; applied at once when changed", min_value=1.0, max_value=86400.0,
            apply=lambda v: setattr(self, "stall_fault_s", float(v)))
        self.stall_warn_s = parameters.declare(
            self, "stall_warn_s", 2.5, "wall seconds without the next block before the node logs the late "
            "inputs as a warning on /rosout (it keeps waiting); applied at once when changed",
            min_value=0.05, max_value=86400.0, apply=lambda v: setattr(self, "stall_warn_s", float(v)))
        self.start_timeout_s = parameters.declare(
            self, "start_timeout_s", 120.0, "wall seconds to wait at start until every output has its expected "
            "subscribers (expected_subscribers); changeable until the node has started",
            min_value=0.1, max_value=86400.0, apply=lambda v: setattr(self, "start_timeout_s", float(v)),
            refuse=lambda v: "the node has started: the start wait is over" if self.started else "")
        self.stop_after_blocks = parameters.declare(
            self, "stop_after_blocks", 0, "blocks to compute before the node finishes (0 = until /bench/status "
            "says STOPPED or the process is stopped); per run", read_only=True, min_value=0, max_value=2 ** 31 - 1)
        self._expected = expected_counts(self)
        self._expected_nodes = expected_nodes(self)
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
        self._stall_reported = False
        self._readers: dict = {}   # {subscription: callback} of the block inputs, for take_pending
        self.recovered = 0
        self.strays = BlockSequence(self, first=0, diagnostics=self._diag)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._watchdog = self.create_timer(0.25, self._check_health, clock=steady)

    # --- declaration -------------------------------------------------------------------------------
    def add_input(self, topic: str, msg_cls: type) -> None:
        """Subscribe raw to a block topic: ``advance_msgs`` gets the CDR bytes (decode with bench_wire)."""
        inp = _Input(topic, msg_cls, resolved=self.resolve_topic_name(topic))
        self._inputs[topic] = inp
        callback = lambda raw, i=inp: self._on_message(i, raw)   # noqa: E731
        sub = self.create_subscription(msg_cls, topic, callback, LOCKSTEP_QOS, raw=True)
        self._readers[sub] = callback

    def follow_bench_status(self, topic: str, msg_cls: type, qos: QoSProfile) -> None:
        """Finish cleanly when the bench status says STOPPED (a stop request or the end of the run)."""
        def on_status(msg):
            # the clock owner is at most one block ahead of us or behind us: a STOPPED status of another block
            # is not the bench's (a stray, bench_nodes.strays), and is dropped and reported
            if msg.state == "STOPPED" and self.started and abs(int(msg.block_index) - self.blocks_done) > 1:
                self.strays.report_status(topic, int(msg.block_index), self.blocks_done)
                return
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

    def flush_outputs(self, timeout_s: float | None = 5.0) -> bool:
        """Wait until every subscriber acknowledged our messages (call before the process exits): at most
        ``timeout_s``, or with None for as long as a reader of a block topic is matched and the process is not
        stopping (``flush_publishers``)."""
        return flush_publishers(self._outputs.values(), timeout_s, log=self.get_logger().info,
                                stop=lambda: STOP.is_set() or self.stop_requested())

    def _publish(self, msgs: dict[str, object]) -> None:
        for topic, msg in msgs.items():
            for m in msg if isinstance(msg, list) else [msg]:
                publish_blocking(self._outputs[topic], m, warn_after_s=self.stall_warn_s,
                                 warn=self.get_logger().warning)

    def _fail(self, text: str, topic: str = "") -> None:
        if self.error is not None:
            return
        self.error = LockstepError(f"{self.get_name()}: {text}")
        self._report(DiagnosticStatus.ERROR, text, topic)

    def _report(self, level, text: str, topic: str = "") -> None:
        status = DiagnosticStatus(level=level, name=self.get_fully_qualified_name(),
                                  message=text, hardware_id="virtual-bench")
        status.values = [KeyValue(key="topic", value=topic), KeyValue(key="blocks_done", value=str(self.blocks_done))]
        arr = DiagnosticArray(status=[status])
        arr.header.stamp = self.diagnostics_stamp()
        self._diag.publish(arr)
        if level == DiagnosticStatus.ERROR:   # (rclpy: one severity per logging call site)
            self.get_logger().error(text)
        else:
            self.get_logger().warning(text)

    def diagnostics_stamp(self):
        """Stamp of this node's /diagnostics (the bag orders them by it): the node's clock here; the physics
        nodes give the sim time of their latest block (bench_nodes.physics_node)."""
        return self.get_clock().now().to_msg()

    def _on_message(self, inp: _Input, raw: bytes) -> None:
        if not self.strays.accept(inp.topic, raw):   # not the next block of the bench's own publisher
            return
        index = read_header(raw).block_index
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
            self._stall_reported = False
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
            count = self.count_publishers(inp.resolved)   # (graph queries want the remapped name)
            if count != inp.publisher_count or (inp.publisher_seen and UNKNOWN in inp.publisher_names):
                # the publishers changed: name them (for error messages) and note foreign ones (strays)
                inp.publisher_count = count
                infos = self.get_publishers_info_by_topic(inp.resolved)
                if infos:
                    inp.publisher_seen = True
                    inp.publisher_names = ", ".join(sorted({i.node_name for i in infos}))
                    self.strays.watch(inp.topic, inp.resolved)
            if inp.publisher_seen and count == 0 and self.started and self.blocks_done not in inp.pending:
                self._fail(f"input {inp.topic} lost its publisher ({inp.publisher_names}): it stopped or died",
                           inp.topic)
                return
        if not self.started:
            if not self.ready_to_start():
                self.started = True
                self.started_at = time.monotonic()
                self._publish(self.initial_msgs())
                self._last_progress = now
                self._try_advance()
            elif now - self._created > self.start_timeout_s:
                self._fail(self._start_failure())
            return
        if not self._inputs:
            return
        stalled = now - self._last_progress
        if stalled > POLL_AFTER_S:
            self._poll_readers()
            if self.finished or self.error is not None or self._last_progress > now:   # it moved on
                return
        late = [f"{inp.topic} ({inp.publisher_names})" for inp in self._inputs.values()
                if self.blocks_done not in inp.pending]
        budget = self.stall_budget_s()
        if stalled > budget:
            self._fail(f"timeout: no block {self.blocks_done} after {budget:.1f} s on " + ", ".join(late)
                       + " although its publisher is alive", late[0] if late else "")
        elif stalled > self.stall_warn_s and not self._stall_reported:
            # on /rosout (the node's log), not /diagnostics: /diagnostics is recorded, and a wall-clock event
            # must not change the bag of a run
            self._stall_reported = True
            self.get_logger().warning(f"waiting {stalled:.1f} s for block {self.blocks_done} on " + ", ".join(late)
                                      + " (still waiting: a partner is lost only when it is gone)")

    def stall_budget_s(self) -> float:
        """Wall seconds a block may be late while its publisher is alive before that is a fault: ``timeout_s``
        if set, else the longer of ``stall_fault_s`` and STALL_FAULT_BLOCKS mean block times so far (before the
        first block, the longer of ``stall_fault_s`` and ``start_timeout_s``)."""
        if self.timeout_s > 0.0:
            return self.timeout_s
        if self.blocks_done == 0:   # still the start: the partners' initial states wait for theirs (await_goals)
            return max(self.stall_fault_s, self.start_timeout_s)
        per_block = 0.0
        if self.started_at is not None and self.blocks_done > 0:
            per_block = (self._last_progress - self.started_at) / self.blocks_done
        return max(self.stall_fault_s, STALL_FAULT_BLOCKS * per_block)

    def _poll_readers(self) -> None:
        """Take what the block readers hold (take_pending); a sample found here is one the executor never
        dispatched: count it and say so in the log (not /diagnostics: the bag must not depend on it)."""
        before = {t: inp.last_index for t, inp in self._inputs.items()}
        if take_pending(self, self._readers) == 0:
            return
        for topic, inp in self._inputs.items():
            got = inp.last_index - before[topic]
            if got > 0:
                inp.recovered += got
                self.recovered += got
                self.get_logger().warning(f"recovered {got} sample(s) on {topic} that had arrived but were not "
                                          f"dispatched by the executor (block {inp.last_index}; {inp.recovered} "
                                          f"on this topic so far)")

    def ready_to_start(self) -> str:
        """'' when this node may publish its initial state, else what it still waits for (subclasses add to it)."""
        return "" if self._ready_to_start() else "subscribers"

    def _start_failure(self) -> str:
        """The start-timeout fault: every expected subscriber node that has not come up, by name."""
        missing_topics = [t for t, c in self._expected.items()
                          if t in self._outputs and self._outputs[t].get_subscription_count() < c]
        absent: dict[str, list[str]] = {}
        for t in missing_topics:
            present = {i.node_name for i in self.get_subscriptions_info_by_topic(self._outputs[t].topic_name)}
            for name in self._expected_nodes.get(t, ()):
                if name not in present:
                    absent.setdefault(name, []).append(t)
        waits = self.ready_to_start()
        text = f"start timeout after {self.start_timeout_s:.0f} s: "
        if absent:
            text += "not up: " + ", ".join(f"{n} (no subscription on {', '.join(ts)})"
                                           for n, ts in sorted(absent.items()))
        elif missing_topics:
            text += f"subscribers missing on {', '.join(missing_topics)}"
        else:
            text += f"still waiting for {waits}"
        return text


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
            try:
                executor.spin_once(timeout_sec=0.1)
            except StopRequested:   # a publish waiting on back-pressure was ended by the stop
                break
    finally:
        # at a normal end, wait until every matched reader has our last blocks: an observer slower than the
        # graph (the analyser on a loaded machine) may still be up to the DDS history bound behind, and what it
        # has not acknowledged dies with this process. On a fault, give the recorder a moment but do not wait
        # for a dead partner; when asked to stop, a second at most (gone within STOP_BUDGET_S)
        node.flush_outputs(1.0 if stop() or STOP.is_set() else None if node.error is None else 0.5)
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


def expected_nodes(node: Node) -> dict[str, list[str]]:
    """{topic: [node names]} of the read-only parameter expected_subscriber_nodes ('topic=name,name' entries,
    from the launcher): who the start gate waits for, so that a start timeout names the nodes not up."""
    if not node.has_parameter("expected_subscriber_nodes"):
        parameters.declare(
            node, "expected_subscriber_nodes", [""], "'topic=name,name' entries: the nodes expected to subscribe to "
            "each output topic, named by a start timeout when they did not come up (the launcher derives them "
            "from the graph); per run", read_only=True, constraints="each entry 'topic=name[,name...]'; an empty "
            "entry is ignored")
    out = {}
    for entry in node.get_parameter("expected_subscriber_nodes").value:
        if entry:
            topic, _, names = entry.partition("=")
            out[topic] = [n for n in names.split(",") if n]
    return out


def drain(executor, activity, idle_s: float = 0.5, max_s: float | None = None, poll=None) -> None:
    """Keep executing what DDS has already delivered until no message arrives for ``idle_s`` (or ``max_s``
    has passed, if given): an observer that is told to stop finishes its backlog instead of dropping it.
    No wall-clock cap by default: on a loaded machine an analyser may be minutes behind the physics, and a cap
    of 120 s lost the end of its output (test_graph_equals_in_process[1-5-False], 3163 of 3600 blocks).
    ``activity()`` is a count of the messages handled so far (timers do not count). ``poll()`` (e.g.
    ``take_pending`` of the node's readers) is called once the executor is quiet: it takes what a reader still
    holds without a dispatched event, and the drain goes on while it finds something."""
    end = None if max_s is None else time.monotonic() + max_s
    while end is None or time.monotonic() < end:
        before = activity()
        quiet_until = time.monotonic() + idle_s
        while time.monotonic() < quiet_until:
            executor.spin_once(timeout_sec=0.05)
        if activity() == before and (poll is None or poll() == 0):
            return
