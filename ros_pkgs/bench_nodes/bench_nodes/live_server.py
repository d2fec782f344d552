"""What the live view serves, whoever takes the messages: a Foxglove WebSocket server (``foxglove-sdk``) with a
raw channel per bench topic and the per-degree channel, fed with the CDR bytes of each message as received.

Three hosts hand it the messages (docs/live.md): the recorder (``--live PORT``: the messages it takes for the
bag anyway, so the graph delivers nothing more; what ``bench up --live`` uses when it records every topic), the
player (``bench replay --live``: the messages it publishes, none missed while a subscriber would discover the
topics) and the ``live_view`` node (its own best-effort subscriptions, beside any running graph).

* **Raw channels.** Each topic becomes a Foxglove channel of the same name, message encoding ``cdr``,
  schema = the ``ros2msg`` definition rosbag2 stores (``bench_bag.format.full_definition``: the .msg text and
  its dependencies), so the Foxglove app decodes them like a ROS 2 bag.  Log time: the message's simulation
  stamp for stamped types (``bench_bag.order``, /clock included), else the last such stamp forwarded (the wall
  clock before the first).
* **The per-degree channel** (``flatten``, default on).  A block message carries K samples per field; Foxglove's
  Plot would only show its first sample per message.  From the block topics (shaft, brake, air path, pump,
  cylinders) the server also publishes ``/live/degrees``: one small CDR message per degree for the whole
  bench (schema ``bench_live/msg/Degree``: ``time_s`` and the fields of ``FLAT_FIELDS`` in plotting units --
  rpm, bar, K, mm, N m; the cylinders' prefixed ``cyl<i>_``), stamped with the shaft's simulation time of that
  degree (the shaft block of the same block index), so the per-degree pressures plot as time series.  One
  channel, not one per topic: a client subscribed to it gets K frames a block instead of 10 K.
* The server's queue per client (``backlog`` messages) drops the oldest data when a client is slow.
* **Batches** (``queue`` + ``flush``, what the recorder and the player use): the server's sender thread wakes
  once a batch instead of once a message (~4 000 a second at K = 10).
* **It never ends its host**: ``start`` reports a server that cannot start (a port in use) and returns None;
  a queued call that fails later is reported once and ends the live view only.
"""
from __future__ import annotations

import math
import sys
import time

import numpy as np

from bench_bag import format as fmt
from bench_bag import order as bag_order
from bench_nodes.options import LIVE_PORT
from bench_wire import topics
from bench_wire.header import read_header

LIVE_PREFIX = "/live"
MAX_PENDING_BLOCKS = 64
NEW_RUN_BLOCKS = 4 * MAX_PENDING_BLOCKS   # a block index this far below the last one sent starts a new run
SERVER_LINE = "Foxglove WebSocket server on"   # the line a host prints once the server listens
BATCH_PERIOD_S = 0.05   # wall seconds between two batches a host hands over (``flush``)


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


SERVER_THREADS = "tokio-rt-worker"   # the name of the foxglove-sdk server's threads


def in_idle_thread(start):
    """``start()`` called in a short-lived thread under SCHED_IDLE (nice + 19 where that is refused), so the
    threads it spawns, the server's, inherit the policy: on a busy machine they get a core only when no physics
    process wants one (foxglove-sdk starts its threads with the server). The caller's thread keeps its own."""
    import os
    import threading

    got: list = []

    def run():
        try:
            os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))
        except (AttributeError, OSError):
            try:
                os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), 19)   # this thread only (Linux)
            except OSError:
                pass
        try:
            got.append(start())
        except BaseException as exc:   # re-raised in the caller
            got.append(exc)

    thread = threading.Thread(target=run, name="live server start")
    thread.start()
    thread.join()
    if isinstance(got[0], BaseException):
        raise got[0]
    return got[0]


def server_threads_cpu_s() -> float:
    """CPU seconds of this process's ``SERVER_THREADS`` so far (Linux /proc; 0 where unreadable)."""
    import os

    total, tick = 0, os.sysconf("SC_CLK_TCK")
    try:
        for task in os.listdir("/proc/self/task"):
            with open(f"/proc/self/task/{task}/comm") as f:
                if f.read().strip() != SERVER_THREADS:
                    continue
            with open(f"/proc/self/task/{task}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            total += int(fields[11]) + int(fields[12])   # utime, stime
    except OSError:
        return 0.0
    return total / tick


class LiveServer:
    """A Foxglove WebSocket server on ``host``:``port`` (0: any free port; ``self.port`` is the one taken) that
    serves what its host hands to ``forward``: each topic of ``add_topic`` as a raw channel and, with
    ``flatten``, the block topics of ``FLAT_FIELDS`` also per degree (``Flattener``). See the module doc."""

    def __init__(self, host: str = "127.0.0.1", port: int = LIVE_PORT, backlog: int = 4096,
                 flatten: bool = True, owner: str = "live_view") -> None:
        import foxglove

        self.owner = owner            # who hosts it, for its messages ("recorder", "player", "live_view")
        self.failed: Exception | None = None
        self._batch: list = []        # (topic, raw) queued since the last flush
        self.next_flush = 0.0         # time.monotonic() when a host's next flush is due
        self.context = foxglove.Context()
        self.server = in_idle_thread(lambda: foxglove.start_server(
            name="virtual-test-bench", host=host, port=int(port), context=self.context,
            message_backlog_size=int(backlog)))
        self.port = self.server.port
        self.url = f"ws://{host}:{self.port}"
        self.flatten = flatten
        self.flattener: Flattener | None = None
        self._channels: dict = {}     # topic -> (foxglove channel, stamped, flattened)
        self.sim_time_ns: int | None = None   # the last simulation stamp forwarded (/clock, block stamps)
        self.messages_forwarded = 0

    def subscribed(self, topic: str) -> bool:
        """Whether a client is subscribed to ``topic``'s channel."""
        return topic in self._channels and self._channels[topic][0].has_sinks()

    def add_topic(self, topic: str, type_name: str, cls) -> None:
        """Serve ``topic`` (messages of ``type_name``, rclpy class ``cls``) from now on."""
        import foxglove

        try:
            definition = fmt.full_definition(type_name)
        except (FileNotFoundError, ValueError):
            definition = ""
        schema = foxglove.Schema(name=type_name, encoding=fmt.SCHEMA_ENCODING, data=definition.encode())
        channel = foxglove.Channel(topic, schema=schema, message_encoding="cdr", context=self.context)
        flat = self.flatten and topic in FLAT_FIELDS
        if flat:
            self._flat_channel(topic, cls)
        self._channels[topic] = (channel, bag_order.is_stamped(type_name), flat)

    def forward(self, topic: str, raw) -> None:
        """Serve one message of a topic of ``add_topic`` (its CDR bytes as received)."""
        channel, stamped, flat = self._channels[topic]
        t = bag_order.stamp_ns(raw) if stamped else None
        if t is not None:
            self.sim_time_ns = t
        else:                 # not stamped: at the last simulation stamp forwarded, else the wall clock
            t = self.sim_time_ns if self.sim_time_ns is not None else time.time_ns()
        channel.log(bytes(raw), log_time=t)
        self.messages_forwarded += 1
        if flat:
            self.flattener.feed(topic, raw)

    def queue(self, topic: str, raw) -> None:
        """Keep a message of a served topic for the next ``flush``."""
        if topic in self._channels and self.failed is None:
            self._batch.append((topic, raw))

    def flush(self) -> None:
        """``forward`` what was queued since the last flush, in one go (see the module doc)."""
        batch, self._batch = self._batch, []
        self.next_flush = time.monotonic() + BATCH_PERIOD_S
        self.guarded(lambda: [self.forward(topic, raw) for topic, raw in batch])

    def guarded(self, action) -> None:
        """Run ``action()``; one that fails ends the live view (one line on stderr), never its host."""
        if self.failed is not None:
            return
        try:
            action()
        except Exception as exc:   # noqa: BLE001 (whatever the server raises, the host's own work comes first)
            self.failed = exc
            self._batch = []
            print(f"{self.owner}: the live view stopped: {exc!r}; the {self.owner} goes on", file=sys.stderr,
                  flush=True)
            self.close()

    def _flat_channel(self, topic: str, cls) -> None:
        import foxglove

        from bench_wire.codec import MessageCodec

        if self.flattener is None:
            name, text = flat_schema()
            schema = foxglove.Schema(name=name, encoding=fmt.SCHEMA_ENCODING, data=text.encode())
            channel = foxglove.Channel(DEGREES, schema=schema, message_encoding="cdr", context=self.context)
            self.flattener = Flattener(lambda data, t_ns: channel.log(data, log_time=t_ns), {})
        self.flattener.codecs[topic] = MessageCodec(cls)

    def summary(self) -> str:
        flat = self.flattener
        return (f"{self.messages_forwarded} messages forwarded"
                + (f", {flat.incomplete} degree blocks with a topic lost" if flat is not None else "")
                + f", server threads CPU {server_threads_cpu_s():.2f} s")

    def close(self) -> None:
        self.server.stop()


def start(port: int | None, host: str, owner: str) -> LiveServer | None:
    """A ``LiveServer`` for ``owner`` on ``host``:``port`` (None: no live view), announced on stderr
    (``SERVER_LINE``); one that cannot start is reported there and None returned: the host goes on without."""
    if port is None:
        return None
    try:
        live = LiveServer(host, port, owner=owner)
    except Exception as exc:   # noqa: BLE001 (a port in use, a missing package: the host's work comes first)
        print(f"{owner}: no live view on {host}:{port}: {exc!r}; going on without it", file=sys.stderr, flush=True)
        return None
    print(f"{owner}: {SERVER_LINE} {live.url}", file=sys.stderr, flush=True)
    return live


def finish(live: LiveServer | None, note: str = "") -> None:
    """A host's end of its live view: its summary line on stderr, then the server closed (nothing for None or
    a live view that failed: it was closed and reported then)."""
    if live is None or live.failed is not None:
        return
    print(f"{live.owner}: live view: {live.summary()}{note}", file=sys.stderr, flush=True)
    live.close()
