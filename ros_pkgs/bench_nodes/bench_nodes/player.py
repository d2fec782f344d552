"""The ``player`` node: republishes a bag's raw messages with their recorded QoS, and /clock.

* Each recorded topic gets a publisher of its recorded type with the first recorded offered QoS
  (reliability, durability, deadline, lifespan, liveliness); history is local, so it is keep-last
  ``max(recorded depth, 1000)`` (the graph reports depth 0 / history unknown for remote publishers),
  except for transient-local topics: the recorded depth, or 1 when unknown (a late joiner gets the
  latest message, as from a latched publisher).
* A topic recorded with an interface hash (RIHS01) other than the installed type's is refused: the
  player does not start (``ValueError`` naming the topic, the type and both hashes; ``bench replay`` exit 2),
  since the stored bytes would be read with another definition.
* Messages go out in log-time order as the stored bytes (``Publisher.publish(bytes)``).
* ``/clock`` (rosgraph_msgs/Clock) is published from the log times: one message before the first
  message of each new log time.  A ``/clock`` topic recorded in the bag is not replayed (unless
  ``clock=False``, then it is replayed as recorded and no clock is generated).
* Pacing: ``rate`` R > 0 replays log time at R x wall time; R = 0 replays as fast as possible while
  keeping order.  Either way a publisher never overruns its reliable subscribers: after every
  min(500, depth / 2) messages (every message for depth 1) it waits until they have acknowledged
  everything; its writers send a heartbeat every 2 ms (a reader acknowledges in answer to one), so a wait
  lasts a few ms.  At the end every publisher waits for its acknowledgements, then the player exits.
* Live view (``--live PORT``, ``bench replay --live``): what is published is also served to the Foxglove app
  (``bench_nodes.live_server``), from the player's own bytes in batches every 0.05 s, so a client connected
  before the replay starts misses nothing (a separate subscriber would miss what goes out while it discovers
  the topics). The generated /clock is not served: every served message carries its own log time.
"""
from __future__ import annotations

import sys
import time

import rclpy
from rclpy.duration import Duration, Infinite
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy

from bench_bag import format as fmt
from bench_bag.reader import BagReader
from bench_wire.messages import rclpy_class

CLOCK_TOPIC = "/clock"
FLOW_CONTROL_EVERY = 500
ACK_TIMEOUT = Duration(seconds=10)
ACK_HEARTBEAT_MS = 2.0   # the player's writers' heartbeat period (bench_wire.qos.fast_ack_profile_path)


def _enum(policy_cls, name: str, default):
    try:
        return policy_cls[str(name).upper()]
    except KeyError:
        return default


def _duration(d) -> Duration:
    ns = fmt.duration_ns(d or {})
    return Infinite if ns >= fmt.INFINITE_NS else Duration(nanoseconds=ns)


def offer_qos(profiles: list[dict], min_depth: int = 1000) -> QoSProfile:
    """The QoS to publish a recorded topic with (see the module docstring)."""
    if not profiles:
        return QoSProfile(depth=min_depth, reliability=ReliabilityPolicy.RELIABLE)
    p = profiles[0]
    durability = _enum(DurabilityPolicy, p.get("durability"), DurabilityPolicy.VOLATILE)
    depth = int(p.get("depth", 0))
    if depth <= 0 and durability == DurabilityPolicy.TRANSIENT_LOCAL:
        depth = 1  # latched, depth unknown: a late joiner gets the latest message, as live
    elif durability != DurabilityPolicy.TRANSIENT_LOCAL:
        depth = max(depth, min_depth)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=_enum(ReliabilityPolicy, p.get("reliability"), ReliabilityPolicy.RELIABLE),
        durability=durability,
        deadline=_duration(p.get("deadline")), lifespan=_duration(p.get("lifespan")),
        liveliness=_enum(LivelinessPolicy, p.get("liveliness"), LivelinessPolicy.SYSTEM_DEFAULT),
        liveliness_lease_duration=_duration(p.get("liveliness_lease_duration")),
        avoid_ros_namespace_conventions=bool(p.get("avoid_ros_namespace_conventions", False)))


def check_type_hash(topic: str, type_name: str, recorded: str) -> None:
    """Refuse a topic recorded with another interface definition than the installed one (ValueError)."""
    installed = fmt.installed_type_hash(type_name)
    if recorded and installed and recorded != installed:
        raise ValueError(f"topic {topic}: type {type_name} was recorded with interface hash {recorded}, the installed "
                         f"one is {installed}: the bag's messages do not match the installed definition; "
                         "replay refused")


class Player(Node):
    """Publishers for the bag's topics; ``play()`` replays once."""

    def __init__(self, reader: BagReader, topics: list[str] | None = None, *, rate: float = 1.0,
                 clock: bool = True, min_depth: int = 1000, node_name: str = "player", live=None):
        super().__init__(node_name)
        self.reader = reader
        self.live = live   # a LiveServer that serves what is published (None: none)
        self.rate = rate
        self.clock = clock
        wanted = None if topics is None else {t if t.startswith("/") else "/" + t for t in topics}
        self.pubs = {}
        self._ack_every = {}  # flow control: wait for acknowledgements after this many messages
        self.skipped = []
        for name, info in reader.topics.items():
            if (wanted is not None and name not in wanted) or (clock and name == CLOCK_TOPIC):
                continue
            cls = rclpy_class(info.type, missing_ok=True)
            if cls is None:
                self.skipped.append(name)
                self.get_logger().warning(f"not replaying {name}: type {info.type} is not installed")
                continue
            check_type_hash(name, info.type, info.type_hash)
            qos = offer_qos(info.offered_qos_profiles, min_depth)
            self.pubs[name] = self.create_publisher(cls, name, qos)
            self._ack_every[name] = max(1, min(FLOW_CONTROL_EVERY, qos.depth // 2))
            if live is not None:
                live.guarded(lambda: live.add_topic(name, info.type, cls))
        self.clock_pub = None
        if clock:
            from rosgraph_msgs.msg import Clock
            self._clock_cls = Clock
            self.clock_pub = self.create_publisher(Clock, CLOCK_TOPIC, QoSProfile(
                depth=10, reliability=ReliabilityPolicy.RELIABLE))
        self.published = 0

    def wait_for_subscribers(self, timeout_s: float, should_stop=lambda: False) -> bool:
        """Wait until every replayed topic has at least one subscriber (or the timeout)."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and not should_stop():
            if all(p.get_subscription_count() > 0 for p in self.pubs.values()):
                return True
            time.sleep(0.05)
        return False

    def _publish_clock(self, t_ns: int) -> None:
        msg = self._clock_cls()
        msg.clock.sec, msg.clock.nanosec = divmod(t_ns, 1_000_000_000)
        self.clock_pub.publish(msg)

    def play(self, should_stop=lambda: False) -> int:
        """Replay every selected message once; returns the number published."""
        t0_wall = t0_log = None
        last_clock = None
        since_ack = {name: 0 for name in self.pubs}
        for topic, data, log_ns, _pub_ns in self.reader.messages(topics=list(self.pubs)):
            if should_stop():
                break
            if self.rate > 0:
                if t0_wall is None:
                    t0_wall, t0_log = time.monotonic(), log_ns
                due = t0_wall + (log_ns - t0_log) / 1e9 / self.rate
                while (delay := due - time.monotonic()) > 0 and not should_stop():
                    time.sleep(min(delay, 0.1))
            if self.clock_pub is not None and (last_clock is None or log_ns > last_clock):
                self._publish_clock(log_ns)
                last_clock = log_ns
            pub = self.pubs[topic]
            pub.publish(bytes(data))
            self.published += 1
            if self.live is not None:
                self.live.queue(topic, data)
                if time.monotonic() >= self.live.next_flush:
                    self.live.flush()
            since_ack[topic] += 1
            if since_ack[topic] >= self._ack_every[topic]:
                pub.wait_for_all_acked(ACK_TIMEOUT)
                since_ack[topic] = 0
        if self.live is not None:
            self.live.flush()
        for pub in list(self.pubs.values()) + ([self.clock_pub] if self.clock_pub else []):
            pub.wait_for_all_acked(ACK_TIMEOUT)
        return self.published


def run(args, ros_args: list[str] | None = None) -> int:
    """Replay once and exit (``args``: checked options of ``bench_nodes.options.add_replay_arguments``)."""
    import os
    import signal

    from bench_wire.qos import bench_environment, fast_ack_profile_path

    # this host only and the bench's DDS settings, with a heartbeat every ACK_HEARTBEAT_MS: each periodic ack
    # wait below then takes a few ms (the graph's 100 ms heartbeat: up to 100 ms; Fast DDS's default: 3 s)
    bench_environment(os.environ, fast_ack_profile_path(ACK_HEARTBEAT_MS))
    if ros_args is None and getattr(args, "ros_args", None) is not None:
        ros_args = ["player", "--ros-args", *args.ros_args]
    stop = []
    rclpy.init(args=ros_args, signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.append(True))
    from bench_nodes import live_server

    live = live_server.start(getattr(args, "live", None), getattr(args, "live_host", "127.0.0.1"), "player")
    try:
        with BagReader(args.bag) as reader:
            node = Player(reader, args.topics, rate=args.rate, clock=not args.no_clock, live=live)
            end = time.monotonic() + max(args.delay, 0.0)
            while not stop and time.monotonic() < end:
                time.sleep(0.05)
            if args.wait_for_subscribers > 0 and not node.wait_for_subscribers(
                    args.wait_for_subscribers, lambda: bool(stop)):
                missing = [n for n, p in node.pubs.items() if p.get_subscription_count() == 0]
                print(f"player: no subscriber yet on {', '.join(missing)}; replaying anyway", file=sys.stderr)
            t = time.monotonic()
            n = node.play(lambda: bool(stop))
            print(f"player: {n} messages on {len(node.pubs)} topics in {time.monotonic() - t:.2f} s"
                  f"{' (interrupted)' if stop else ''}", flush=True)
            node.destroy_node()
    finally:
        live_server.finish(live)
        rclpy.try_shutdown()
    return 130 if stop else 0


def main(argv: list[str] | None = None) -> int:
    """The ``player`` executable (``ros2 run bench_nodes player BAG ...``; = ``bench replay``)."""
    from bench_nodes import options

    args = options.parse("player", options.add_replay_arguments, options.check_replay_options,
                         list(sys.argv[1:] if argv is None else argv))
    try:
        return run(args)
    except ValueError as exc:  # e.g. a bag without summary
        print(f"player: error: {exc}", file=sys.stderr)
        return 2

