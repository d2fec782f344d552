"""The ``live_view`` node: a Foxglove WebSocket server (``foxglove-sdk``) that serves the bench topics live.

* **An observer that never holds up the physics.** Every selected topic is subscribed raw (``raw=True``, the
  CDR bytes are forwarded as received, never deserialized for the raw channels) and **best effort, keep
  last** (``depth``): a best-effort reader sends no acknowledgements, so a slow live view loses samples
  instead of applying the lock-step topics' keep-all back-pressure.  It is not one of the graph's expected
  subscribers, so the physics never waits for it to appear either; the server's own queue per client
  (``backlog`` messages) drops the oldest data when a client is slow; the process runs under SCHED_IDLE
  (``yield_the_cpu``), so on a busy machine the physics processes get the cores first.
* **Polled, not woken per message.**  The subscriptions belong to a callback group the executor never waits on
  (``PolledGroup``); every ``poll_period_s`` (0.05 s) the node takes what each reader holds (at most ``depth``
  per topic) and forwards it: a reader woken per message costs the graph more RTF than DDS delivering to it
  (measured in docs/performance.md). The executor, in a thread of its own, serves only the parameter services.
* **Raw channels.** Each topic becomes a Foxglove channel of the same name, message encoding ``cdr``,
  schema = the ``ros2msg`` definition rosbag2 stores (``bench_bag.format.full_definition``: the .msg text and
  its dependencies), so the Foxglove app decodes them like a ROS 2 bag.  Log time: the message's simulation
  stamp for stamped types (``bench_bag.order``, /clock included), else the last such stamp forwarded (the wall
  clock before the first). ``use_sim_time`` is forced off: rclpy's /clock subscription would wake the process
  for every sample.
* **The per-degree channel** (``flatten``, default on).  A block message carries K samples per field; Foxglove's
  Plot would only show its first sample per message.  From the block topics (shaft, brake, air path, pump,
  cylinders) the live view also publishes ``/live/degrees``: one small CDR message per degree for the whole
  bench (schema ``bench_live/msg/Degree``: ``time_s`` and the fields of ``FLAT_FIELDS`` in plotting units --
  rpm, bar, K, mm, N m; the cylinders' prefixed ``cyl<i>_``), stamped with the shaft's simulation time of that
  degree (the shaft block of the same block index), so the per-degree pressures plot as time series.  One
  channel, not one per topic: a client subscribed to it gets K frames a block instead of 10 K.

Parameters: ``port`` (8765; 0 = any free port, printed), ``host`` (127.0.0.1), ``topics`` (default: every
non-hidden topic discovered), ``flatten`` (true), ``depth`` (100), ``backlog`` (4096), ``poll_period_s`` (0.05).
Wiring into a graph: ``process(port)`` gives the ``(command, name)`` that ``launch_graph(..., extra=[...])``
starts and stops with the others (docs/live.md).
"""
from __future__ import annotations

import functools
import math
import signal
import sys
import threading
import time

import numpy as np
import rclpy
from rclpy.callback_groups import CallbackGroup
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from bench_bag import format as fmt
from bench_bag import order as bag_order
from bench_nodes import parameters
from bench_nodes.child_process import stop_process  # noqa: F401 (bench up / replay stop the live view with it)
from bench_nodes.lockstep import make_executor, take_pending
from bench_nodes.stop_flag import StopFlag
from bench_wire import topics
from bench_wire.header import read_header

DEFAULT_PORT = 8765
LIVE_PREFIX = "/live"
MAX_PENDING_BLOCKS = 64
NEW_RUN_BLOCKS = 4 * MAX_PENDING_BLOCKS   # a block index this far below the last one sent starts a new run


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
# the per-degree channel's fields: topic -> [(channel field, message field, scale)]; time_s comes from the shaft
CYLINDER_FIELDS = [("crank_angle_deg", "crank_angle_deg", 1.0), ("main_p_bar", "main.p_pa", 1e-5),
                   ("pre_p_bar", "pre.p_pa", 1e-5), ("main_t_k", "main.t_k", 1.0), ("pre_t_k", "pre.t_k", 1.0)]
FLAT_FIELDS = {
    topics.SHAFT: [("speed_rpm", "speed_rad_s", RPM), ("engine_torque_nm", "engine_torque_nm", 1.0),
                   ("friction_torque_nm", "friction_torque_nm", 1.0)],
    topics.BRAKE: [("brake_lever", "brake_lever", 1.0), ("load_torque_nm", "load_torque_nm", 1.0),
                   ("load_pct", "load_pct", 1.0), ("brake_fill", "brake_fill", 1.0),
                   ("measured_torque_nm", "measured_torque_nm", 1.0)],
    topics.AIRPATH: [("boost_bar", "intake_p_pa", 1e-5), ("intake_t_k", "intake_t_k", 1.0),
                     ("exhaust_bar", "exhaust_p_pa", 1e-5), ("tc_speed_rpm", "tc_speed_rad_s", RPM)],
    topics.PUMP: [("rack_mm", "rack_mm", 1.0)],
    **{topics.cylinder_state(i): [(f"cyl{i}_{name}", m, k) for name, m, k in CYLINDER_FIELDS] for i in range(1, 7)},
}
DEGREES = LIVE_PREFIX + "/degrees"   # the per-degree channel
CDR_LE = b"\x00\x01\x00\x00"


def flat_schema() -> tuple[str, str]:
    """``(name, ros2msg text)`` of the per-degree channel: float64 fields, time_s first, then every topic's."""
    lines = ["float64 time_s  # simulation time at the end of the degree [s]"]
    lines += [f"float64 {name}" for spec in FLAT_FIELDS.values() for name, _, _ in spec]
    return "bench_live/msg/Degree", "\n".join(lines) + "\n"


class Flattener:
    """One CDR message per degree (``DEGREES``) with the samples of every block topic of ``FLAT_FIELDS`` for that
    degree, timed by the shaft's ``time_s`` of the same block index. A block is sent once every topic of it has
    arrived, in block order (what arrives late of a block older than one sent is dropped; a block index far
    below is a new run); a block that some topic never delivered (a best-effort loss) is sent with NaN in that
    topic's fields once it is ``MAX_PENDING_BLOCKS`` behind the newest, and dropped if the shaft's is missing.
    One message per degree for the whole bench, not one per topic: a client gets a tenth of the frames.

    Cheap per message: ``feed`` reads only the block index and keeps the bytes; a block is decoded once, when
    it goes, straight into one (K, fields) array with a column plan per topic and message layout (bench_wire's
    codec: the offsets of each field for the message's sequence lengths, read as numpy views)."""

    def __init__(self, emit, classes: dict):
        from bench_wire.codec import MessageCodec

        self.emit = emit                     # emit(cdr bytes, log_time_ns)
        self.codecs = {t: MessageCodec(cls) for t, cls in classes.items() if t in FLAT_FIELDS}
        self.first_column, col, scales = {}, 1, [1.0]   # column 0: time_s
        for topic, spec in FLAT_FIELDS.items():
            self.first_column[topic], col = col, col + len(spec)
            scales += [k for _, _, k in spec]
        self.n_columns, self.scales = col, np.array(scales)
        self.blocks: dict[int, dict[str, bytes]] = {}   # block index -> {topic: wire bytes}, not yet sent
        self._plans: dict = {}               # (topic, layout) -> [(column, view id, slice)]
        self.newest = 0
        self.last_sent = 0
        self.incomplete = 0                  # blocks sent with a topic missing

    def feed(self, topic: str, raw) -> None:
        if topic not in self.codecs:
            return
        b = read_header(raw).block_index
        if b == 0:                           # the initial state: not a block of degrees
            return
        if b <= self.last_sent:
            if b + NEW_RUN_BLOCKS >= self.last_sent:
                return                       # late: a later block went already, and the channel's times increase
            self.blocks.clear()              # far behind: a new run (a replay started again), counted from 1
            self.newest = self.last_sent = 0
        got = self.blocks.setdefault(b, {})
        got[topic] = bytes(raw)
        if b > self.newest:
            self.newest = b
        elif len(got) < len(self.codecs):
            return                           # nothing can have become ready
        self._send_ready()

    def _send_ready(self) -> None:
        for b in sorted(self.blocks):
            expired = b < self.newest - MAX_PENDING_BLOCKS
            if len(self.blocks[b]) < len(self.codecs) and not expired:
                return                       # wait for the rest of it (and keep the blocks after it in order)
            raws = self.blocks.pop(b)
            self.last_sent = b
            if topics.SHAFT in raws:
                self.incomplete += len(raws) < len(self.codecs)
                self._emit(raws)

    def _plan(self, topic: str, lay) -> list:
        plan = self._plans.get((topic, lay))
        if plan is None:
            if len(self._plans) > 16 * len(FLAT_FIELDS):
                self._plans.clear()
            col = self.first_column[topic]
            plan = [(col + j, *lay.index[m][:2]) for j, (_, m, _) in enumerate(FLAT_FIELDS[topic])]
            if topic == topics.SHAFT:
                plan.append((0, *lay.index["time_s"][:2]))
            plan = self._plans[(topic, lay)] = plan
        return plan

    def _emit(self, raws: dict) -> None:
        n = read_header(raws[topics.SHAFT]).n_deg
        columns = np.full((self.n_columns, n), np.nan)   # a field per row: each copy is contiguous
        for topic, raw in raws.items():
            lay = self.codecs[topic].match(raw)
            views = lay.make_views(raw)
            for col, vid, sl in self._plan(topic, lay):
                v = views[vid][sl][:n]
                columns[col, :len(v)] = v
        rows = np.multiply(columns.T, self.scales, order="C")   # plotting units; one row per degree
        stamps = np.rint(columns[0] * 1e9).astype(np.int64).tolist()
        for row, t in zip(rows, stamps):
            self.emit(CDR_LE + row.tobytes(), t)


class PolledGroup(CallbackGroup):
    """A callback group the executor never waits on or runs (``can_execute`` is False): its subscriptions are
    taken by ``LiveView.poll`` instead, so a message does not wake the process."""

    def can_execute(self, entity) -> bool:
        return False

    def beginning_execution(self, entity) -> bool:
        return False

    def ending_execution(self, entity) -> None:
        pass


class LiveView(Node):
    """Discovers the bench topics and forwards them to a Foxglove WebSocket server (see the module doc)."""

    def __init__(self, **kwargs) -> None:
        # use_sim_time off: rclpy's own /clock subscription would wake the executor for every /clock sample; the
        # simulation time comes from the stamps the node forwards instead (``on_message``)
        overrides = [*kwargs.pop("parameter_overrides", []), Parameter("use_sim_time", value=False)]
        super().__init__("live_view", parameter_overrides=overrides, **kwargs)
        self.sim_time_ns: int | None = None   # the last simulation stamp forwarded (/clock, block stamps)
        import foxglove

        declare = functools.partial(parameters.declare, self, read_only=True)
        declare("port", DEFAULT_PORT, "TCP port of the Foxglove WebSocket server (0: any free port)", min_value=0,
                max_value=65535)
        declare("host", "127.0.0.1", "address the server listens on (127.0.0.1: this host only)")
        declare("topics", [""], "topics to serve (empty: every bench topic)")
        declare("flatten", True, "also serve the per-degree channel /live/degrees (docs/live.md)")
        declare("depth", 100, "queue depth of each best-effort subscription", min_value=1, max_value=100000)
        declare("poll_period_s", 0.05, "wall seconds between two takes of what the readers hold (at most depth "
                "messages a topic per take: a live view loses samples, never the physics time)", min_value=0.001,
                max_value=10.0)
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
        self.degrees_channel = None   # /live/degrees, made with the flattener
        self._subs: dict = {}
        self._polled = PolledGroup()
        self._readers: dict = {}      # subscription -> callback, taken by poll()
        self.poll_period_s = float(self.get_parameter("poll_period_s").value)
        self.messages_forwarded = 0
        self.flatten = bool(self.get_parameter("flatten").value)
        self.flattener = None
        self.discover()   # and every DISCOVERY_PERIOD_S (main's loop)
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
            callback = functools.partial(self.on_message, topic, type_name, stamped=stamped, flat=flat)
            self._subs[topic] = self.create_subscription(cls, topic, callback, live_qos([i.qos_profile for i in infos],
                                                         self.depth), raw=True, callback_group=self._polled)
            self._readers[self._subs[topic]] = callback

    def poll(self) -> int:
        """Take and forward what every reader holds; the number of messages."""
        return take_pending(self, self._readers)

    def on_message(self, topic: str, type_name: str, raw: bytes, *, stamped: bool, flat: bool) -> None:
        t = bag_order.stamp_ns(raw) if stamped else None
        if t is not None:
            self.sim_time_ns = t
        else:                 # not stamped: at the last simulation stamp forwarded, else the wall clock
            t = self.sim_time_ns if self.sim_time_ns is not None else self.get_clock().now().nanoseconds
        self.channels[topic].log(bytes(raw), log_time=t)
        self.messages_forwarded += 1
        if flat:
            self.flattener.feed(topic, raw)

    def _flat_channel(self, topic: str, cls) -> None:
        import foxglove

        from bench_wire.codec import MessageCodec

        if self.flattener is None:
            name, text = flat_schema()
            schema = foxglove.Schema(name=name, encoding=fmt.SCHEMA_ENCODING, data=text.encode())
            self.degrees_channel = channel = foxglove.Channel(DEGREES, schema=schema, message_encoding="cdr",
                                                              context=self.fox_context)
            self.flattener = Flattener(lambda data, t_ns: channel.log(data, log_time=t_ns), {})
        self.flattener.codecs[topic] = MessageCodec(cls)

    def close(self) -> None:
        self.server.stop()


NICE = 10   # where SCHED_IDLE is refused: the os.nice increment
DISCOVERY_PERIOD_S = 0.5  # wall seconds between two looks for new topics


def yield_the_cpu() -> str:
    """Run this process (and every thread it starts later: DDS, the server) under SCHED_IDLE: it gets a core
    only when no physics process wants one, and a physics process that wakes up takes the core at once, which
    nice + 10 alone does not guarantee (a waking task preempts a niced one only past the wakeup granularity).
    Falls back to nice + NICE where the policy is refused, or when the environment says
    ``BENCH_LIVE_VIEW_SCHED=nice`` (for an A/B in benchmarks/bench_live_view.py). Returns the policy used."""
    import os

    if os.environ.get("BENCH_LIVE_VIEW_SCHED", "idle") == "idle":
        try:
            os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))
            return "SCHED_IDLE"
        except (AttributeError, OSError):
            pass
    os.nice(NICE)
    return f"nice +{NICE}"


def main(argv=None) -> int:
    import os

    policy = yield_the_cpu()
    rclpy.init(args=["live_view", *(sys.argv[1:] if argv is None else argv)])
    stop = StopFlag()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    node = LiveView()
    print(f"live_view: runs under {policy} (yields the cores to the physics)", flush=True)
    # the executor serves only the parameter services, in a thread of its own that sleeps until a request
    # comes (an rclpy spin builds its wait set anew, ~1 ms of CPU: too dear for every poll); discovery and the
    # polls run in the main thread
    executor = make_executor("single")
    executor.add_node(node)
    services = threading.Thread(target=executor.spin, name="live_view services", daemon=True)
    services.start()

    def loop():
        next_discovery = 0.0
        while not stop.is_set() and rclpy.ok():
            if time.monotonic() >= next_discovery:
                node.discover()
                next_discovery = time.monotonic() + DISCOVERY_PERIOD_S
            node.poll()
            time.sleep(node.poll_period_s)

    try:
        prof_dir = os.environ.get("BENCH_PROFILE_DIR")   # as the physics nodes (bench_nodes.run)
        if prof_dir:
            import cProfile

            prof = cProfile.Profile(time.thread_time)
            prof.runcall(loop)
            prof.dump_stats(f"{prof_dir}/live_view.prof")
        else:
            loop()
        print(f"live_view: main thread CPU {time.thread_time():.2f} s", flush=True)
    finally:
        flat = node.flattener
        print(f"live_view: {node.messages_forwarded} messages forwarded"
              + (f", {flat.incomplete} degree blocks with a topic lost" if flat is not None else "")
              + f" (process CPU {time.process_time():.2f} s)", flush=True)
        executor.shutdown(timeout_sec=5.0)
        services.join(timeout=5.0)
        node.close()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
