"""The ``live_view`` node: a Foxglove WebSocket server (``foxglove-sdk``) that serves the bench topics live.

* **An observer that never holds up the physics.** Every selected topic is subscribed raw (``raw=True``, the
  CDR bytes are forwarded as received, never deserialized for the raw channels) and **best effort, keep
  last** (``depth``): a best-effort reader sends no acknowledgements, so a slow live view loses samples
  instead of applying the lock-step topics' keep-all back-pressure.  It is not one of the graph's expected
  subscribers, so the physics never waits for it to appear either; the server's own queue per client
  (``backlog`` messages) drops the oldest data when a client is slow.
* **Raw channels.** Each topic becomes a Foxglove channel of the same name, message encoding ``cdr``,
  schema = the ``ros2msg`` definition rosbag2 stores (``bench_bag.format.full_definition``: the .msg text and
  its dependencies), so the Foxglove app decodes them like a ROS 2 bag.  Log time: the message's simulation
  stamp for stamped types (``bench_bag.order``), else the live view's clock.
* **Per-degree channels** (``flatten``, default on).  A block message carries K samples per field; Foxglove's
  Plot would only show its first sample per message.  For the block topics (shaft, brake, air path, pump,
  cylinders) the live view also publishes ``/live<topic>`` (``/live/cylinder_1/state`` ...): one JSON message
  per degree with every per-degree field of the block (nested fields flattened as ``main.p_pa`` ->
  ``main_p_pa``; species arrays left out), stamped with the shaft's simulation time of that degree (the
  shaft block of the same block index), so the per-degree pressures plot as time series.

Parameters: ``port`` (8765; 0 = any free port, printed), ``host`` (127.0.0.1), ``topics`` (default: every
non-hidden topic discovered), ``flatten`` (true), ``depth`` (100), ``backlog`` (4096).
Wiring into a graph: ``process(port)`` gives the ``(command, name)`` that ``launch_graph(..., extra=[...])``
starts and stops with the others (docs/live.md).
"""
from __future__ import annotations

import signal
import sys
import threading

import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from bench_bag import format as fmt
from bench_bag import order as bag_order
from bench_nodes.lockstep import make_executor
from bench_wire import topics

DEFAULT_PORT = 8765
BLOCK_TOPICS = (topics.SHAFT, topics.BRAKE, topics.AIRPATH, topics.PUMP) + topics.CYLINDERS
LIVE_PREFIX = "/live"
MAX_PENDING_BLOCKS = 64


def process(port: int = DEFAULT_PORT, host: str = "127.0.0.1", name: str = "live_view",
            flatten: bool = True) -> tuple[list[str], str]:
    """``(command, name)`` of a live-view process for ``bench_bringup.launcher.launch_graph(extra=[...])``."""
    return ([sys.executable, "-m", "bench_nodes", "live_view", "--ros-args", "-r", f"__node:={name}",
             "-p", f"port:={int(port)}", "-p", f"host:={host}", "-p", f"flatten:={'true' if flatten else 'false'}"],
            name)


def live_qos(offered: list, depth: int) -> QoSProfile:
    """Best effort, keep last ``depth``; transient local only if every publisher offers it (latched status)."""
    latched = bool(offered) and all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offered)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def per_degree_fields(msg, n: int, prefix: str = "") -> dict:
    """The per-degree arrays (length ``n``) of a deserialized block message, nested names joined by '_'."""
    import numpy as np

    out = {}
    for name in getattr(msg, "__dataclass_fields__", {}):
        if name == "header":
            continue
        v = getattr(msg, name)
        if isinstance(v, np.ndarray):
            if v.ndim == 1 and len(v) == n and v.dtype.kind in "fiu":
                out[prefix + name] = v
        elif hasattr(v, "__dataclass_fields__"):
            out.update(per_degree_fields(v, n, f"{prefix}{name}_"))
    return out


class Flattener:
    """Per-degree JSON samples of the block topics, timed by the shaft's ``time_s`` of the same block."""

    def __init__(self, emit):
        from bench_wire import messages as msg_defs

        self.store = msg_defs.rosbags_typestore()
        self.emit = emit                     # emit(topic, dict, log_time_ns)
        self.times: dict[int, list] = {}     # block index -> shaft time_s per degree [ns]
        self.pending: dict[int, list] = {}   # block index -> [(topic, fields)] waiting for the shaft

    def feed(self, topic: str, type_name: str, raw: bytes) -> None:
        msg = self.store.deserialize_cdr(bytes(raw), type_name)
        b, n = int(msg.header.block_index), max(int(msg.header.n_deg), 1)
        fields = per_degree_fields(msg, n)
        if not fields:
            return
        if topic == topics.SHAFT:
            self.times[b] = [int(round(t * 1e9)) for t in msg.time_s]
            self._emit(topic, fields, self.times[b])
            for t, f in self.pending.pop(b, []):
                self._emit(t, f, self.times[b])
            for old in [k for k in self.times if k < b - MAX_PENDING_BLOCKS]:
                del self.times[old]
            for old in [k for k in self.pending if k < b - MAX_PENDING_BLOCKS]:
                del self.pending[old]
        elif b in self.times:
            self._emit(topic, fields, self.times[b])
        else:
            self.pending.setdefault(b, []).append((topic, fields))

    def _emit(self, topic: str, fields: dict, times_ns: list) -> None:
        names = list(fields)
        for i, t in enumerate(times_ns):
            if i >= len(next(iter(fields.values()))):
                break
            self.emit(LIVE_PREFIX + topic, {k: float(fields[k][i]) for k in names}, t)


class LiveView(Node):
    """Discovers the bench topics and forwards them to a Foxglove WebSocket server (see the module doc)."""

    def __init__(self, **kwargs) -> None:
        super().__init__("live_view", **kwargs)
        import foxglove

        self.declare_parameter("port", DEFAULT_PORT)
        self.declare_parameter("host", "127.0.0.1")
        self.declare_parameter("topics", [""])
        self.declare_parameter("flatten", True)
        self.declare_parameter("depth", 100)
        self.declare_parameter("backlog", 4096)
        wanted = [t for t in self.get_parameter("topics").value if t]
        self.wanted = {t if t.startswith("/") else "/" + t for t in wanted} or None
        self.depth = int(self.get_parameter("depth").value)
        self.fox_context = foxglove.Context()
        self.server = foxglove.start_server(name="virtual-test-bench", host=self.get_parameter("host").value,
                                            port=int(self.get_parameter("port").value), context=self.fox_context,
                                            message_backlog_size=int(self.get_parameter("backlog").value))
        self.port = self.server.port
        self.channels: dict = {}
        self.json_channels: dict = {}
        self._subs: dict = {}
        self.messages_forwarded = 0
        self.flattener = Flattener(self._log_json) if self.get_parameter("flatten").value else None
        self.create_timer(0.5, self.discover)
        self.discover()
        print(f"live_view: Foxglove WebSocket server on ws://{self.get_parameter('host').value}:{self.port}",
              flush=True)

    def _selected(self, topic: str) -> bool:
        if self.wanted is not None:
            return topic in self.wanted
        return not any(part.startswith("_") for part in topic.split("/")) and not topic.startswith(LIVE_PREFIX)

    def discover(self) -> None:
        import foxglove

        from bench_nodes.recorder import message_class

        for topic, types in self.get_topic_names_and_types():
            if topic in self._subs or not self._selected(topic):
                continue
            infos = self.get_publishers_info_by_topic(topic)
            cls = message_class(types[0]) if infos else None
            if cls is None:
                continue
            type_name = types[0]
            try:
                definition = fmt.full_definition(type_name)
            except (FileNotFoundError, ValueError):
                definition = ""
            schema = foxglove.Schema(name=type_name, encoding=fmt.SCHEMA_ENCODING, data=definition.encode())
            self.channels[topic] = foxglove.Channel(topic, schema=schema, message_encoding="cdr",
                                                    context=self.fox_context)
            stamped = bag_order.is_stamped(type_name)
            flat = self.flattener is not None and topic in BLOCK_TOPICS
            self._subs[topic] = self.create_subscription(
                cls, topic, lambda raw, t=topic, n=type_name, s=stamped, f=flat: self.on_message(t, n, raw, s, f),
                live_qos([i.qos_profile for i in infos], self.depth), raw=True)

    def on_message(self, topic: str, type_name: str, raw: bytes, stamped: bool, flat: bool) -> None:
        t = bag_order.stamp_ns(raw) if stamped else None
        if t is None:
            t = self.get_clock().now().nanoseconds
        self.channels[topic].log(bytes(raw), log_time=t)
        self.messages_forwarded += 1
        if flat:
            self.flattener.feed(topic, type_name, raw)

    def _log_json(self, topic: str, sample: dict, t_ns: int) -> None:
        import foxglove

        ch = self.json_channels.get(topic)
        if ch is None:
            schema = {"type": "object", "properties": {k: {"type": "number"} for k in sample}}
            ch = self.json_channels[topic] = foxglove.Channel(topic, schema=schema, context=self.fox_context)
        ch.log(sample, log_time=t_ns)

    def close(self) -> None:
        self.server.stop()


def main(argv=None) -> int:
    rclpy.init(args=["live_view", *(sys.argv[1:] if argv is None else argv)])
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    node = LiveView()
    executor = make_executor("single")
    executor.add_node(node)
    try:
        while not stop.is_set() and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    finally:
        print(f"live_view: {node.messages_forwarded} messages forwarded", flush=True)
        node.close()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
