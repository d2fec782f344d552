"""The ``live_view`` node: a Foxglove WebSocket server (``foxglove-sdk``) that serves the bench topics live.

* **An observer that never holds up the physics.** Every selected topic is subscribed raw (``raw=True``, the
  CDR bytes are forwarded as received, never deserialized for the raw channels) and **best effort, keep
  last** (``depth``): a best-effort reader sends no acknowledgements, so a slow live view loses samples
  instead of applying the lock-step topics' keep-all back-pressure.  It is not one of the graph's expected
  subscribers, so the physics never waits for it to appear either; the server's own queue per client
  (``backlog`` messages) drops the oldest data when a client is slow; the process runs at a lower CPU
  priority (``NICE``), so on a busy machine the physics processes get the cores first.
* **Raw channels.** Each topic becomes a Foxglove channel of the same name, message encoding ``cdr``,
  schema = the ``ros2msg`` definition rosbag2 stores (``bench_bag.format.full_definition``: the .msg text and
  its dependencies), so the Foxglove app decodes them like a ROS 2 bag.  Log time: the message's simulation
  stamp for stamped types (``bench_bag.order``), else the live view's clock.
* **Per-degree channels** (``flatten``, default on).  A block message carries K samples per field; Foxglove's
  Plot would only show its first sample per message.  For the block topics (shaft, brake, air path, pump,
  cylinders) the live view also publishes ``/live<topic>`` (``/live/cylinder_1/state`` ...): one small CDR
  message per degree (schema ``bench_live/msg/<Topic>Degree``: ``time_s`` and the fields of ``FLAT_FIELDS``
  in plotting units -- rpm, bar, K, mm, N m), stamped with the shaft's simulation time of that degree (the
  shaft block of the same block index), so the per-degree pressures plot as time series.

Parameters: ``port`` (8765; 0 = any free port, printed), ``host`` (127.0.0.1), ``topics`` (default: every
non-hidden topic discovered), ``flatten`` (true), ``depth`` (100), ``backlog`` (4096).
Wiring into a graph: ``process(port)`` gives the ``(command, name)`` that ``launch_graph(..., extra=[...])``
starts and stops with the others (docs/live.md).
"""
from __future__ import annotations

import functools
import math
import signal
import sys

import numpy as np
import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from bench_bag import format as fmt
from bench_bag import order as bag_order
from bench_nodes import parameters
from bench_nodes.child_process import stop_process  # noqa: F401 (bench up / replay stop the live view with it)
from bench_nodes.lockstep import make_executor
from bench_nodes.stop_flag import StopFlag
from bench_wire import topics

DEFAULT_PORT = 8765
LIVE_PREFIX = "/live"
MAX_PENDING_BLOCKS = 64


def process(port: int = DEFAULT_PORT, host: str = "127.0.0.1", name: str = "live_view",
            flatten: bool = True) -> tuple[list[str], str]:
    """``(command, name)`` of a live-view process outside a graph (``start_process``; in a graph the launcher
    starts ``bench_bringup.graph.live_view_node``)."""
    return ([sys.executable, "-m", "bench_nodes", "live_view", "--ros-args", "-r", f"__node:={name}",
             "-p", f"port:={int(port)}", "-p", f"host:={host}", "-p", f"flatten:={'true' if flatten else 'false'}"],
            name)


def start_process(port: int = DEFAULT_PORT, host: str = "127.0.0.1", flatten: bool = True,
                  timeout_s: float = 60.0, log=None):
    """Start a live-view process and wait until its server listens; returns the ``Popen`` (stop it with
    ``stop_process``). Its output goes to ``log`` (a file; default: inherited)."""
    import subprocess
    import time

    cmd, _ = process(port, host, flatten=flatten)
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=log, text=True, start_new_session=True)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        if "Foxglove WebSocket server on" in line:
            print(line.rstrip(), file=sys.stderr, flush=True)
            return proc
    stop_process(proc)
    raise RuntimeError(f"live_view did not start its server on {host}:{port} (exit code {proc.returncode})")


def live_qos(offered: list, depth: int) -> QoSProfile:
    """Best effort, keep last ``depth``; transient local only if every publisher offers it (latched status)."""
    latched = bool(offered) and all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offered)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


RPM = 30.0 / math.pi
# per-degree channels: topic -> [(channel field, message field, scale)]; time_s comes from the shaft
FLAT_FIELDS = {
    topics.SHAFT: [("speed_rpm", "speed_rad_s", RPM), ("engine_torque_nm", "engine_torque_nm", 1.0),
                   ("friction_torque_nm", "friction_torque_nm", 1.0)],
    topics.BRAKE: [("brake_lever", "brake_lever", 1.0), ("load_torque_nm", "load_torque_nm", 1.0),
                   ("load_pct", "load_pct", 1.0), ("brake_fill", "brake_fill", 1.0),
                   ("measured_torque_nm", "measured_torque_nm", 1.0)],
    topics.AIRPATH: [("boost_bar", "intake_p_pa", 1e-5), ("intake_t_k", "intake_t_k", 1.0),
                     ("exhaust_bar", "exhaust_p_pa", 1e-5), ("tc_speed_rpm", "tc_speed_rad_s", RPM)],
    topics.PUMP: [("rack_mm", "rack_mm", 1.0)],
    **{t: [("crank_angle_deg", "crank_angle_deg", 1.0), ("main_p_bar", "main.p_pa", 1e-5),
           ("pre_p_bar", "pre.p_pa", 1e-5), ("main_t_k", "main.t_k", 1.0), ("pre_t_k", "pre.t_k", 1.0)]
       for t in topics.CYLINDERS},
}
CDR_LE = b"\x00\x01\x00\x00"


def flat_schema(topic: str) -> tuple[str, str]:
    """``(name, ros2msg text)`` of the per-degree channel of ``topic``: float64 fields, time_s first."""
    stem = "".join(w.capitalize() for w in topic.strip("/").replace("/", "_").split("_"))
    lines = ["float64 time_s  # simulation time at the end of the degree [s]"]
    lines += [f"float64 {name}" for name, _, _ in FLAT_FIELDS[topic]]
    return f"bench_live/msg/{stem}Degree", "\n".join(lines) + "\n"


class Flattener:
    """Per-degree samples of the block topics (``FLAT_FIELDS``), timed by the shaft's ``time_s`` of the same
    block index: one small CDR message (float64 fields) per degree. Decoding uses bench_wire's fast codec
    (numpy views on the received bytes), so a block costs a few microseconds per degree."""

    def __init__(self, emit, classes: dict):
        from bench_wire.codec import MessageCodec

        self.emit = emit                     # emit(topic, cdr bytes, log_time_ns)
        self.codecs = {t: MessageCodec(cls) for t, cls in classes.items() if t in FLAT_FIELDS}
        self.times: dict[int, np.ndarray] = {}     # block index -> shaft time_s per degree
        self.pending: dict[int, list] = {}         # block index -> [(topic, columns)] waiting for the shaft

    def feed(self, topic: str, raw) -> None:
        from bench_wire.codec import aligned_copy
        from bench_wire.header import read_header

        codec = self.codecs.get(topic)
        if codec is None:
            return
        header = read_header(raw)
        if header.block_index == 0:          # the initial state: not a block of degrees
            return
        b = int(header.block_index)
        data = aligned_copy(raw)
        spec = FLAT_FIELDS[topic]
        want = [m for _, m, _ in spec] + (["time_s"] if topic == topics.SHAFT else [])
        arrays = codec.decode_fields(data, want)
        cols = [np.asarray(arrays[m], dtype=np.float64) * k for _, m, k in spec]
        if topic == topics.SHAFT:
            self.times[b] = np.asarray(arrays["time_s"], dtype=np.float64).copy()
            self._emit(topic, cols, self.times[b])
            for t, c in self.pending.pop(b, []):
                self._emit(t, c, self.times[b])
            for old in [k for k in self.times if k < b - MAX_PENDING_BLOCKS]:
                del self.times[old]
            for old in [k for k in self.pending if k < b - MAX_PENDING_BLOCKS]:
                del self.pending[old]
        elif b in self.times:
            self._emit(topic, cols, self.times[b])
        else:
            self.pending.setdefault(b, []).append((topic, cols))

    def _emit(self, topic: str, cols: list, times_s: np.ndarray) -> None:
        n = min(len(times_s), *(len(c) for c in cols))
        rows = np.column_stack([times_s[:n], *(c[:n] for c in cols)])
        stamps = np.rint(times_s[:n] * 1e9).astype(np.int64)
        for row, t in zip(rows, stamps):
            self.emit(LIVE_PREFIX + topic, CDR_LE + row.tobytes(), int(t))


class LiveView(Node):
    """Discovers the bench topics and forwards them to a Foxglove WebSocket server (see the module doc)."""

    def __init__(self, **kwargs) -> None:
        super().__init__("live_view", **kwargs)
        import foxglove

        declare = functools.partial(parameters.declare, self, read_only=True)
        declare("port", DEFAULT_PORT, "TCP port of the Foxglove WebSocket server", min_value=1, max_value=65535)
        declare("host", "127.0.0.1", "address the server listens on (127.0.0.1: this host only)")
        declare("topics", [""], "topics to serve (empty: every bench topic)")
        declare("flatten", True, "also serve per-degree JSON channels /live<topic> (docs/live.md)")
        declare("depth", 100, "queue depth of each best-effort subscription", min_value=1, max_value=100000)
        declare("backlog", 4096, "messages the server queues per client before dropping the oldest", min_value=1,
                max_value=1000000)
        wanted = [t for t in self.get_parameter("topics").value if t]
        self.wanted = {t if t.startswith("/") else "/" + t for t in wanted} or None
        self.depth = int(self.get_parameter("depth").value)
        self.fox_context = foxglove.Context()
        self.server = foxglove.start_server(name="virtual-test-bench", host=self.get_parameter("host").value,
                                            port=int(self.get_parameter("port").value), context=self.fox_context,
                                            message_backlog_size=int(self.get_parameter("backlog").value))
        self.port = self.server.port
        self.channels: dict = {}
        self.flat_channels: dict = {}
        self._subs: dict = {}
        self.messages_forwarded = 0
        self.flatten = bool(self.get_parameter("flatten").value)
        self.flattener = None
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

        from bench_wire.messages import rclpy_class

        for topic, types in self.get_topic_names_and_types():
            if topic in self._subs or not self._selected(topic):
                continue
            infos = self.get_publishers_info_by_topic(topic)
            cls = rclpy_class(types[0], missing_ok=True) if infos else None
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
            flat = self.flatten and topic in FLAT_FIELDS
            if flat:
                self._flat_channel(topic, cls)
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
            self.flattener.feed(topic, raw)

    def _flat_channel(self, topic: str, cls) -> None:
        import foxglove

        name, text = flat_schema(topic)
        schema = foxglove.Schema(name=name, encoding=fmt.SCHEMA_ENCODING, data=text.encode())
        self.flat_channels[LIVE_PREFIX + topic] = foxglove.Channel(LIVE_PREFIX + topic, schema=schema,
                                                                   message_encoding="cdr", context=self.fox_context)
        if self.flattener is None:
            self.flattener = Flattener(self._log_flat, {})
        from bench_wire.codec import MessageCodec

        self.flattener.codecs[topic] = MessageCodec(cls)

    def _log_flat(self, topic: str, data: bytes, t_ns: int) -> None:
        self.flat_channels[topic].log(data, log_time=t_ns)

    def close(self) -> None:
        self.server.stop()


NICE = 10   # the live view yields the CPU to the physics processes (os.nice increment)


def main(argv=None) -> int:
    import os

    os.nice(NICE)
    rclpy.init(args=["live_view", *(sys.argv[1:] if argv is None else argv)])
    stop = StopFlag()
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
