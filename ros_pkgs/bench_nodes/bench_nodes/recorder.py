"""The ``recorder`` node: raw subscriptions to a topic list or to every topic, written as a rosbag2 bag.

* Discovery: the graph is polled every ``discovery_period_s`` (0.5 s, wall clock); a topic is
  subscribed when it first has a publisher.  Its type name comes from the graph (the first one if
  several), its offered QoS profiles and RIHS01 type hash from the publishers' endpoint info (as
  ``ros2 bag record`` does).  Without a topic list every non-hidden topic is recorded (``--exclude``
  regexes drop some); a topic whose type is not installed locally is skipped.
* Subscription QoS (rosbag2's rule): reliable if every publisher offers reliable, else best effort;
  transient-local if every publisher offers it, else volatile; keep-last ``depth`` (1000, as deep as
  the lock-step topics, so a burst is not dropped).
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
* Stop: SIGINT/SIGTERM or ``stop()`` close the bag (summary, ``metadata.yaml``); the only stdout
  output is one summary line at close.
"""
from __future__ import annotations

import re
import signal
import sys
import threading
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
from bench_nodes.strays import BlockSequence
from bench_wire.messages import rclpy_class

LOG_TIME_CLOCK = "log_time_clock"  # run-metadata key: "sim" (stamps, /clock) or "wall" (system time)


def qos_to_dict(q) -> dict:
    """An rclpy QoSProfile (e.g. from the graph) as rosbag2's offered-QoS map."""
    return fmt.qos_dict(q.history.name.lower(), q.depth, q.reliability.name.lower(),
                        q.durability.name.lower(), q.deadline.nanoseconds, q.lifespan.nanoseconds,
                        q.liveliness.name.lower(), q.liveliness_lease_duration.nanoseconds,
                        q.avoid_ros_namespace_conventions)


def subscription_qos(offered: list, depth: int) -> QoSProfile:
    """rosbag2's adaptation of the request to the publishers' offers (see the module docstring)."""
    reliable = bool(offered) and all(q.reliability == ReliabilityPolicy.RELIABLE for q in offered)
    latched = bool(offered) and all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offered)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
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
    record (None = all discovered)."""

    def __init__(self, writer: BagWriter | None, topics: list[str] | None = None, *, exclude: list[str] = (),
                 include_hidden: bool = False, depth: int = 1000, discovery_period_s: float = 0.5,
                 use_sim_time: bool = False, node_name: str = "recorder",
                 stop_event: threading.Event | None = None, block_topics: list[str] = ()):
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
        self._stop = stop_event or threading.Event()
        self.block_topics = set(block_topics)
        self.strays = BlockSequence(self, first=0) if self.block_topics else None
        if writer is not None:
            self.start(writer)

    def start(self, writer: BagWriter) -> None:
        """Begin discovering and recording into ``writer``."""
        self.writer = writer
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(self.discovery_period_s, self.discover, clock=steady)
        self.create_timer(0.1, writer.maybe_flush, clock=steady)
        self.discover()

    def _selected(self, topic: str) -> bool:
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
            self.writer.add_topic(topic, type_name, distinct_profiles([qos_to_dict(q) for q in offered]),
                                  type_hash, definition)
            if self.strays is not None and topic in self.block_topics:
                self.strays.watch(topic)
            stamped = self.sim_time and bag_order.is_stamped(type_name)
            callback = lambda data, t=topic, s=stamped: self._on_message(t, data, s)   # noqa: E731
            self._subs[topic] = self.create_subscription(cls, topic, callback, subscription_qos(offered, self.depth),
                                                         raw=True)
            self.readers[self._subs[topic]] = callback

    def _on_message(self, topic: str, data: bytes, stamped: bool) -> None:
        if topic in self.block_topics and not self.strays.accept(topic, data):
            return   # a stray: reported on /diagnostics, never recorded
        t = bag_order.stamp_ns(data) if stamped else None
        self.writer.write(topic, data, self.get_clock().now().nanoseconds if t is None else t)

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
    then ends its process: bench_nodes.process_end) skips destroying the node and shutting rclpy down."""
    import os

    from bench_wire.qos import bench_environment

    bench_environment(os.environ)   # this host only and the bench's DDS timing (100 ms heartbeats), unless set
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):  # first: a signal at any later point closes the bag
        signal.signal(sig, lambda *_: stop.set())
    meta = dict(kv.split("=", 1) for kv in args.meta)
    if ros_args is None and getattr(args, "ros_args", None) is not None:
        ros_args = ["recorder", "--ros-args", *args.ros_args]
    writer = node = executor = None
    try:
        rclpy.init(args=ros_args, signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
        node = Recorder(None, args.topics, exclude=args.exclude, include_hidden=args.include_hidden,
                        depth=args.depth, use_sim_time=args.use_sim_time, stop_event=stop,
                        block_topics=getattr(args, "block_topics", []))
        meta[LOG_TIME_CLOCK] = "sim" if node.sim_time else "wall"  # a fact of the recording, not a --meta
        writer = BagWriter(args.out, run_metadata=meta, flush_period_s=args.flush_period, compression=args.compression,
                           canonical=not getattr(args, "no_canonical", False))
        node.start(writer)
        executor = make_executor(getattr(args, "executor", "events"))
        executor.add_node(node)
        while not stop.is_set() and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
        # what DDS already delivered still goes into the bag, also a sample whose event was never dispatched
        drain(executor, lambda: writer.message_count, poll=lambda: take_reported(node, node.readers))
    finally:
        info = writer.close() if writer is not None else None
        if executor is not None:
            executor.remove_node(node)
        if teardown:
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown()
    size = (Path(args.out) / writer.file_name).stat().st_size
    print(f"recorder: {info['message_count']} messages on {len(info['topics_with_message_count'])} topics "
          f"-> {args.out} ({size / 1e6:.1f} MB)", flush=True)
    return 0


def main(argv: list[str] | None = None) -> int:
    """The ``recorder`` executable (``ros2 run bench_nodes recorder --out BAG ...``; = ``bench record``)."""
    from bench_nodes import options

    args = options.parse("recorder", options.add_record_arguments, options.check_record_options,
                         list(sys.argv[1:] if argv is None else argv))
    run_then_end(run, args, None, False)

