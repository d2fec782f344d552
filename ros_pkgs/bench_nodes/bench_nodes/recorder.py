"""The ``recorder`` node: raw subscriptions to a topic list or to every topic, written as a rosbag2 bag.

* Discovery: the graph is polled every ``discovery_period_s`` (0.5 s, wall clock); a topic is
  subscribed when it first has a publisher.  Its type name comes from the graph (the first one if
  several), its offered QoS profiles and RIHS01 type hash from the publishers' endpoint info (as
  ``ros2 bag record`` does).  Without a topic list every non-hidden topic is recorded (``--exclude``
  regexes drop some); a topic whose type is not installed locally is skipped.
* Subscription QoS (rosbag2's rule): reliable if every publisher offers reliable, else best effort;
  transient-local if every publisher offers it, else volatile; keep-last ``depth`` (1000), but keep-all on
  the reliable ``block_topics``: Fast DDS replaces the oldest unread sample of a full keep-last reader, so a
  recorder that fell ``depth`` blocks behind would lose blocks; keep-all pushes back on the writers instead
  (their keep-all history fills, and the graph waits for the recorder like for any lock-step reader).
* Offered QoS: each distinct profile once, sorted (rosbag2 lists one per publisher; how many
  publishers were discovered by the time of subscription must not show in the bag).
* Messages are never deserialized (``raw=True``): the stored bytes are those received from DDS.
* Log time under ``use_sim_time``: the message's own simulation stamp for the types of
  ``bag_order.STAMPED`` (read from the bytes at a fixed offset), else ``/clock`` at reception (0
  before the first /clock message).  Without sim time: system time at reception, and the run metadata
  says so (``log_time_clock: wall``; ``sim`` otherwise).  Publish time = log time (rosbag2 stores the DDS
  source timestamp, a wall-clock value; we keep wall clock out of the file).
* The bag is written in arrival order and rewritten in canonical order at close (``bag_writer``).
* Durability: ``BagWriter`` flushes and fsyncs every ``flush_period_s`` (0.5 s) of wall time.
* Strays: on the ``block_topics`` (``--block-topics``; ``bench up`` gives the physical ones) only the next
  block of each topic is recorded; anything else is dropped, counted and reported on /diagnostics naming the
  publisher that is not the bench's (bench_nodes.strays), so a message published by hand never enters the bag.
* Lag (bench_nodes.recorder_lag): every ``lag_period_s`` (1 s, wall clock) a ``diagnostic_msgs/DiagnosticArray``
  on ``lag_topic`` (``/recorder/lag``) gives how far the recording is behind the newest block the recorder knows
  of (blocks, seconds of sim time) and how many messages it holds unwritten. Its values follow wall time, so the
  topic is never recorded (also not by a recorder of every topic).
* A write that fails (disk full: ENOSPC, or any other OSError) ends the recording: one line on stderr naming the
  bag and the cause, exit code 1, the file left as it is for ``bench recover`` (what was flushed before the
  failure is restored; docs/reliability.md).
* Live view (``--live PORT``): every message recorded is also served to the Foxglove app
  (``bench_nodes.live_server``: raw channels and the per-degree channel), from the bytes the recorder takes for
  the bag anyway, so the graph delivers nothing more for it (what ``bench up --live`` uses; docs/live.md). A
  server that cannot start or fails is reported on stderr and the recording goes on without it.
* Stop: SIGINT/SIGTERM or ``stop()`` close the bag (summary, ``metadata.yaml``); the only stdout
  output is one summary line at close.
"""
from __future__ import annotations

import errno
import re
import signal
import sys
import time
from pathlib import Path

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from bench_bag import format as fmt
from bench_bag import order as bag_order
from bench_bag.writer import BagWriter
from bench_nodes.lockstep import drain, make_executor, take_reported
from bench_nodes.process_end import run_then_end
from bench_nodes.recorder_lag import LagReport, LagTracker
from bench_nodes.stop_flag import StopFlag
from bench_nodes.strays import BlockSequence
from bench_wire.header import read_header
from bench_wire.messages import rclpy_class

LOG_TIME_CLOCK = "log_time_clock"  # run-metadata key: "sim" (stamps, /clock) or "wall" (system time)
LAG_TOPIC = "/recorder/lag"
EXIT_WRITE_FAILED = 1


def write_error_text(bag, exc: OSError) -> str:
    """One line naming the bag and the cause, e.g. '... No space left on device (ENOSPC) ...'."""
    name = errno.errorcode.get(exc.errno, "") if exc.errno else ""
    cause = f"{exc.strerror or exc} ({name})" if name else str(exc)
    return (f"recorder: error: cannot write the bag {bag}: {cause}; recording stopped, the file is left as it "
            f"is: `bench recover {bag}` restores what was flushed before the failure")


def qos_to_dict(q) -> dict:
    """An rclpy QoSProfile (e.g. from the graph) as rosbag2's offered-QoS map."""
    return fmt.qos_dict(q.history.name.lower(), q.depth, q.reliability.name.lower(),
                        q.durability.name.lower(), q.deadline.nanoseconds, q.lifespan.nanoseconds,
                        q.liveliness.name.lower(), q.liveliness_lease_duration.nanoseconds,
                        q.avoid_ros_namespace_conventions)


def subscription_qos(offered: list, depth: int, keep_all: bool = False) -> QoSProfile:
    """rosbag2's adaptation of the request to the publishers' offers (see the module docstring); ``keep_all``
    (the block topics) makes a reliable reader keep-all, so that a recorder far behind pushes back on the graph
    instead of losing its oldest unread samples."""
    reliable = bool(offered) and all(q.reliability == ReliabilityPolicy.RELIABLE for q in offered)
    latched = bool(offered) and all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offered)
    history = HistoryPolicy.KEEP_ALL if keep_all and reliable else HistoryPolicy.KEEP_LAST
    return QoSProfile(history=history, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def distinct_profiles(profiles: list[dict]) -> list[dict]:
    """Each distinct offered-QoS map once, in the order of their YAML text."""
    unique = {fmt.dump_yaml(p): p for p in profiles}
    return [unique[k] for k in sorted(unique)]


def is_hidden(topic: str) -> bool:
    return any(part.startswith("_") for part in topic.split("/"))


class Recorder(Node):
    """Records into ``writer`` (a BagWriter; None: given later to ``start``). ``topics``: names to
    record (None = all discovered); ``live``: a ``LiveServer`` that serves what is recorded (None: none)."""

    def __init__(self, writer: BagWriter | None, topics: list[str] | None = None, *, exclude: list[str] = (),
                 include_hidden: bool = False, depth: int = 1000, discovery_period_s: float = 0.5,
                 use_sim_time: bool = False, node_name: str = "recorder",
                 stop_event: StopFlag | None = None, block_topics: list[str] = (),
                 lag_topic: str = LAG_TOPIC, lag_period_s: float = 1.0, live=None):
        # Only force use_sim_time on: "--ros-args -p use_sim_time:=true" must keep working.
        overrides = [Parameter("use_sim_time", value=True)] if use_sim_time else []
        super().__init__(node_name, parameter_overrides=overrides)
        self.writer = None
        self.sim_time = bool(self.get_parameter("use_sim_time").value)
        self.discovery_period_s = discovery_period_s
        self.wanted = None if topics is None else {t if t.startswith("/") else "/" + t for t in topics}
        self.exclude = [re.compile(p) for p in exclude]
        self.include_hidden = include_hidden
        self.depth = depth
        self.skipped: set[str] = set()
        self._subs = {}
        self.readers: dict = {}   # {subscription: callback}, for take_pending at the end of the drain
        self._stop = stop_event or StopFlag()
        self.block_topics = set(block_topics)
        self.strays = BlockSequence(self, first=0) if self.block_topics else None
        self.write_error: OSError | None = None
        self.lag = LagTracker(self.block_topics)
        self.last_lag: LagReport | None = None
        self.lag_topic = lag_topic
        self.lag_period_s = lag_period_s
        self.live = live
        from diagnostic_msgs.msg import DiagnosticArray

        # never recorded (wall-clock timing); a keep-last 10 reliable topic nobody has to read
        self._lag_pub = self.create_publisher(DiagnosticArray, lag_topic, 10)
        self._probe_node = None
        self._probe = None
        if writer is not None:
            self.start(writer)

    def start(self, writer: BagWriter) -> None:
        """Begin discovering and recording into ``writer``."""
        self.writer = writer
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(self.discovery_period_s, self.discover, clock=steady)
        self.create_timer(0.1, lambda: self._guarded(writer.maybe_flush), clock=steady)
        self.create_timer(self.lag_period_s, self.publish_lag, clock=steady)
        if self.live is not None:
            from bench_nodes.live_server import BATCH_PERIOD_S

            self.create_timer(BATCH_PERIOD_S, self.live.flush, clock=steady)
        self.discover()

    def _guarded(self, action, *args) -> None:
        """Run a write to the bag; an OSError (disk full) ends the recording instead of escaping the executor."""
        if self.write_error is not None:
            return
        try:
            action(*args)
        except OSError as exc:
            self.write_error = exc
            self._stop.set()

    # ---- lag -------------------------------------------------------------------------------------------

    def _make_probe(self) -> None:
        """A best-effort depth-1 subscription to the reference block topic on a node no executor spins: its one
        sample is the newest block DDS delivered, whatever the recorder's own queue holds (recorder_lag)."""
        # the dyno's /shaft/state only: the launcher's start gate counts this second subscription there
        # (bench_bringup.graph.recorder_node)
        reference = next((t for t in sorted(self.block_topics) if t.endswith("/shaft/state")), None)
        if reference is None or reference not in self._subs:
            return
        cls = self._subs[reference].msg_type
        # its own node, outside the launcher's remapping of the node name (no second node called 'recorder')
        self._probe_node = rclpy.create_node(f"{self.get_name()}_lag_probe", use_global_arguments=False,
                                             start_parameter_services=False, context=self.context)
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
        self._probe = self._probe_node.create_subscription(cls, reference, lambda _m: None, qos, raw=True)

    def _take_probe(self) -> None:
        if self._probe is None:
            return
        while True:
            try:
                with self._probe.handle:
                    got = self._probe.handle.take_message(self._probe.msg_type, True)
            except Exception:   # destroyed (shutting down)
                return
            if got is None:
                return
            h = read_header(got[0])
            self.lag.seen(h.block_index, h.sec * 1_000_000_000 + h.nanosec)

    def lag_report(self) -> LagReport:
        self._take_probe()
        w = self.writer
        self.last_lag = self.lag.report(w.pending_messages if w else 0, w.message_count if w else 0,
                                        w.max_pending if w else 0)
        return self.last_lag

    def publish_lag(self) -> None:
        """Publish the lag report (see the module docstring); its header has the node's clock (sim time under
        use_sim_time), the values are wall-clock timing and the topic is never recorded."""
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

        report = self.lag_report()
        array = DiagnosticArray()
        array.header.stamp = self.get_clock().now().to_msg()
        status = DiagnosticStatus(level=DiagnosticStatus.OK, name=f"{self.get_name()}: lag",
                                  message=f"{report.lag_blocks} blocks ({report.lag_sim_s:.3f} s sim) behind block "
                                          f"{report.newest_block}, {report.unwritten} messages unwritten")
        if report.lag_blocks >= self.depth // 2:
            # the block topics' readers are keep-all (the graph waits for the recorder); the other topics' are
            # keep-last `depth`, and one more than `depth` samples behind loses its oldest unread ones in DDS
            status.level = DiagnosticStatus.WARN
            status.message += (f"; half the keep-last depth {self.depth} of the other topics: the recorder holds "
                               f"the graph back")
        if self.write_error is not None:
            status.level = DiagnosticStatus.ERROR
            status.message = f"recording stopped: {self.write_error}"
        status.values = [KeyValue(key=k, value=v) for k, v in report.values()]
        array.status = [status]
        self._lag_pub.publish(array)

    def _selected(self, topic: str) -> bool:
        if topic == self.lag_topic:
            return False   # our own lag reports: wall-clock timing, never in the bag
        if self.wanted is not None:
            return topic in self.wanted
        if is_hidden(topic) and not self.include_hidden:
            return False
        return not any(p.search(topic) for p in self.exclude)

    def discover(self) -> None:
        """Subscribe to every selected topic that has publishers and no subscription yet (and note foreign
        publishers on the block topics, to name them if a stray of theirs arrives after they left)."""
        if self.strays is not None:
            for topic in self.block_topics & set(self._subs):
                if self.count_publishers(topic) > 1:
                    self.strays.watch(topic)
        for topic, types in self.get_topic_names_and_types():
            if topic in self._subs or topic in self.skipped or not self._selected(topic):
                continue
            infos = self.get_publishers_info_by_topic(topic)
            if not infos:
                continue
            type_name = types[0]
            cls = rclpy_class(type_name, missing_ok=True)
            if cls is None:
                self.skipped.add(topic)
                self.get_logger().warning(f"not recording {topic}: type {type_name} is not installed")
                continue
            offered = [i.qos_profile for i in infos]
            hashes = {str(i.topic_type_hash) for i in infos if str(i.topic_type_hash).startswith("RIHS01_")}
            type_hash = hashes.pop() if len(hashes) == 1 else ("" if hashes else fmt.installed_type_hash(type_name))
            try:
                definition = fmt.full_definition(type_name)
            except (FileNotFoundError, ValueError):
                definition = ""  # rosbag2 leaves it empty too when the .msg files are missing
            self._guarded(self.writer.add_topic, topic, type_name,
                          distinct_profiles([qos_to_dict(q) for q in offered]), type_hash, definition)
            if self.write_error is not None:
                return
            if self.strays is not None and topic in self.block_topics:
                self.strays.watch(topic)
            stamped = self.sim_time and bag_order.is_stamped(type_name)
            callback = lambda data, t=topic, s=stamped: self._on_message(t, data, s)   # noqa: E731
            qos = subscription_qos(offered, self.depth, keep_all=topic in self.block_topics)
            self._subs[topic] = self.create_subscription(cls, topic, callback, qos, raw=True)
            self.readers[self._subs[topic]] = callback
            if self.live is not None:
                self.live.guarded(lambda: self.live.add_topic(topic, type_name, cls))
            if self._probe is None and topic in self.block_topics:
                self._make_probe()

    def _on_message(self, topic: str, data: bytes, stamped: bool) -> None:
        if self.write_error is not None:
            return   # the recording ended at a failed write: nothing after it goes into the file
        if topic in self.block_topics:
            if not self.strays.accept(topic, data):
                return   # a stray: reported on /diagnostics, never recorded
            h = read_header(data)
            self.lag.recorded(topic, h.block_index, h.sec * 1_000_000_000 + h.nanosec)
        t = bag_order.stamp_ns(data) if stamped else None
        self._guarded(self.writer.write, topic, data, self.get_clock().now().nanoseconds if t is None else t)
        if self.live is not None:
            self.live.queue(topic, data)   # served in the next batch (LiveServer.flush, a timer)

    def stop(self) -> None:
        """Ask the spin loop to end (thread- and signal-safe)."""
        self._stop.set()

    @property
    def stopping(self) -> bool:
        return self._stop.is_set()


def run(args, ros_args: list[str] | None = None, teardown: bool = True) -> int:
    """Record until SIGINT/SIGTERM; print one summary line. Returns the exit code.

    ``args``: checked options of ``bench_nodes.options.add_record_arguments``. The bag is closed before the
    node is destroyed, so a hang in the DDS teardown cannot lose it; ``teardown=False`` (the executable, which
    then ends its process: bench_nodes.process_end) skips destroying the node and shutting rclpy down.
    A write that fails (disk full) ends the recording with one line on stderr and EXIT_WRITE_FAILED; the file is
    left unclosed for ``bench recover`` (closing it would write more to a full disk)."""
    import os

    from bench_wire.qos import bench_environment

    bench_environment(os.environ)   # this host only and the bench's DDS timing (100 ms heartbeats), unless set
    stop = StopFlag()   # not a threading.Event: a second signal inside its set() would deadlock
    for sig in (signal.SIGINT, signal.SIGTERM):  # first: a signal at any later point closes the bag
        signal.signal(sig, lambda *_: stop.set())
    meta = dict(kv.split("=", 1) for kv in args.meta)
    if ros_args is None and getattr(args, "ros_args", None) is not None:
        ros_args = ["recorder", "--ros-args", *args.ros_args]
    writer = node = executor = None
    failed: OSError | None = None
    info = None
    from bench_nodes import live_server

    live = live_server.start(getattr(args, "live", None), getattr(args, "live_host", "127.0.0.1"), "recorder")
    try:
        rclpy.init(args=ros_args, signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
        node = Recorder(None, args.topics, exclude=args.exclude, include_hidden=args.include_hidden,
                        depth=args.depth, use_sim_time=args.use_sim_time, stop_event=stop,
                        block_topics=getattr(args, "block_topics", []),
                        lag_topic=getattr(args, "lag_topic", LAG_TOPIC), lag_period_s=getattr(args, "lag_period", 1.0),
                        live=live)
        meta[LOG_TIME_CLOCK] = "sim" if node.sim_time else "wall"  # a fact of the recording, not a --meta
        try:
            writer = BagWriter(args.out, run_metadata=meta, flush_period_s=args.flush_period,
                               compression=args.compression, canonical=not getattr(args, "no_canonical", False))
        except OSError as exc:
            failed = exc
        if failed is None:
            node.start(writer)
            executor = make_executor(getattr(args, "executor", "events"))
            executor.add_node(node)
            while not stop.is_set() and rclpy.ok():
                executor.spin_once(timeout_sec=0.1)
            failed = node.write_error
        if failed is None:
            # what DDS already delivered still goes into the bag, also a sample whose event was never dispatched
            drain(executor, lambda: writer.message_count, poll=lambda: take_reported(node, node.readers))
            if live is not None:
                live.flush()
            failed = node.write_error
        if failed is None:
            try:
                info = writer.close()
            except OSError as exc:   # e.g. metadata.yaml on a disk filled by the last chunk
                failed = exc
        if node is not None:
            node.publish_lag()   # the last report: the figures of the whole run (also after a failure)
    finally:
        if writer is not None and info is None:
            writer.abandon()   # no summary written to a failed disk; the interpreter must not try either
        if executor is not None:
            executor.remove_node(node)
        live_server.finish(live, f" (recorder process CPU {time.process_time():.2f} s)")
        if teardown:
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown()
    lag = f"; {node.last_lag.summary()}" if node is not None and node.last_lag is not None else ""
    if failed is not None:
        print(write_error_text(args.out, failed) + lag, file=sys.stderr, flush=True)
        return EXIT_WRITE_FAILED
    size = (Path(args.out) / writer.file_name).stat().st_size
    print(f"recorder: {info['message_count']} messages on {len(info['topics_with_message_count'])} topics "
          f"-> {args.out} ({size / 1e6:.1f} MB){lag}; process CPU {time.process_time():.2f} s", flush=True)
    return 0


def main(argv: list[str] | None = None) -> int:
    """The ``recorder`` executable (``ros2 run bench_nodes recorder --out BAG ...``; = ``bench record``)."""
    from bench_nodes import options

    args = options.parse("recorder", options.add_record_arguments, options.check_record_options,
                         list(sys.argv[1:] if argv is None else argv))
    run_then_end(run, args, None, False)

