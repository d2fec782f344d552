"""The ``live_view`` node: serves the bench topics live to the Foxglove app (``bench_nodes.live_server``: a raw
channel per topic and the per-degree channel) from best-effort subscriptions of its own, beside any running graph
(and in ``bench up --live --profile lab``). ``bench up --live`` lets the recorder serve them, ``bench replay
--live`` the player (``--live``: the messages they take or publish anyway; docs/live.md).

* **An observer that never holds up the physics.** Every selected topic is subscribed raw (``raw=True``, the
  CDR bytes are forwarded as received, never deserialized for the raw channels) and **best effort, keep
  last** (``depth``): a best-effort reader sends no acknowledgements, so a slow live view loses samples
  instead of applying the lock-step topics' keep-all back-pressure.  It is not one of the graph's expected
  subscribers, so the physics never waits for it to appear either; the process runs under SCHED_IDLE
  (``yield_the_cpu``), so on a busy machine the physics processes get the cores first.
* **Polled, not woken per message.**  The subscriptions belong to a callback group the executor never waits on
  (``PolledGroup``); every ``poll_period_s`` (0.05 s) the node takes what each reader holds (at most ``depth``
  per topic) and forwards it: a reader woken per message costs the graph more RTF than DDS delivering to it
  (measured in docs/performance.md). The executor, in a thread of its own, serves only the parameter services.
* ``use_sim_time`` is forced off: rclpy's /clock subscription would wake the process for every sample (the
  server times unstamped messages by the stamps it forwards).

Parameters: ``port`` (8765; 0 = any free port, printed), ``host`` (127.0.0.1), ``topics`` (default: every
non-hidden topic discovered), ``flatten`` (true), ``depth`` (100), ``backlog`` (4096), ``poll_period_s`` (0.05).
Wiring into a graph: ``bench_bringup.graph.live_view_node(port)``; beside one:
``python -m bench_nodes live_view --ros-args -p port:=8765`` (= ``ros2 run bench_nodes live_view``).
"""
from __future__ import annotations

import functools
import signal
import sys
import threading
import time

import rclpy
from rclpy.callback_groups import CallbackGroup
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from bench_nodes import parameters
from bench_nodes.live_server import LIVE_PREFIX, SERVER_LINE, LiveServer
from bench_nodes.lockstep import make_executor, take_pending
from bench_nodes.options import LIVE_PORT
from bench_nodes.stop_flag import StopFlag



def live_qos(offered: list, depth: int) -> QoSProfile:
    """Best effort, keep last ``depth``; transient local only if every publisher offers it (latched status)."""
    latched = bool(offered) and all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offered)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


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
        # simulation time comes from the stamps the server forwards instead (LiveServer.forward)
        overrides = [*kwargs.pop("parameter_overrides", []), Parameter("use_sim_time", value=False)]
        super().__init__("live_view", parameter_overrides=overrides, **kwargs)
        declare = functools.partial(parameters.declare, self, read_only=True)
        declare("port", LIVE_PORT, "TCP port of the Foxglove WebSocket server (0: any free port)", min_value=0,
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
        self.live = LiveServer(self.get_parameter("host").value, int(self.get_parameter("port").value),
                               int(self.get_parameter("backlog").value), bool(self.get_parameter("flatten").value))
        self.port = self.live.port
        self._subs: dict = {}
        self._polled = PolledGroup()
        self._readers: dict = {}      # subscription -> callback, taken by poll()
        self.poll_period_s = float(self.get_parameter("poll_period_s").value)
        self.discover()   # and every DISCOVERY_PERIOD_S (main's loop)
        print(f"live_view: {SERVER_LINE} {self.live.url}", flush=True)

    def _selected(self, topic: str) -> bool:
        if self.wanted is not None:
            return topic in self.wanted
        return not any(part.startswith("_") for part in topic.split("/")) and not topic.startswith(LIVE_PREFIX)

    def discover(self) -> None:
        from bench_wire.messages import rclpy_class

        for topic, types in self.get_topic_names_and_types():
            if topic in self._subs or not self._selected(topic):
                continue
            infos = self.get_publishers_info_by_topic(topic)
            cls = rclpy_class(types[0], missing_ok=True) if infos else None
            if cls is None:
                continue
            self.live.add_topic(topic, types[0], cls)
            callback = functools.partial(self.live.forward, topic)
            self._subs[topic] = self.create_subscription(cls, topic, callback, live_qos([i.qos_profile for i in infos],
                                                         self.depth), raw=True, callback_group=self._polled)
            self._readers[self._subs[topic]] = callback

    def poll(self) -> int:
        """Take and forward what every reader holds; the number of messages."""
        return take_pending(self, self._readers)

    def close(self) -> None:
        self.live.close()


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
        print(f"live_view: {node.live.summary()} (process CPU {time.process_time():.2f} s)", flush=True)
        executor.shutdown(timeout_sec=5.0)
        services.join(timeout=5.0)
        node.close()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
