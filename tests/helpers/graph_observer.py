"""A test-side node that records every lock-step topic of the graph in its own thread: it stores the raw
bytes (so it keeps up with the graph) and deserializes them when the test reads ``msgs``."""
import threading

from bench_msgs.msg import (
    AirPathState,
    AvailabilityRates,
    BrakeState,
    CylinderState,
    PlantAvailabilityCycle,
    PumpState,
    ShaftState,
)
from rclpy.node import Node
from rclpy.serialization import deserialize_message

from bench_nodes.lockstep import make_executor
from bench_wire import topics
from bench_wire.qos import LOCKSTEP_QOS

TYPES = {topics.SHAFT: ShaftState, topics.BRAKE: BrakeState, topics.AIRPATH: AirPathState,
         topics.PUMP: PumpState, **{t: CylinderState for t in topics.CYLINDERS},
         topics.ANALYSER_RATES: AvailabilityRates, topics.ANALYSER_PLANT_CYCLE: PlantAvailabilityCycle}


class GraphObserver:
    def __init__(self):
        self.node = Node("graph_observer")
        self.raw = {t: [] for t in TYPES}
        for topic, cls in TYPES.items():
            self.node.create_subscription(cls, topic, lambda m, t=topic: self.raw[t].append(m), LOCKSTEP_QOS,
                                          raw=True)
        self.executor = make_executor("single")
        self.executor.add_node(self.node)
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._spin, daemon=True)

    # one subscriber on each topic it records, for launch_graph(external=...)
    subscriptions = {t: 1 for t in TYPES}

    @property
    def msgs(self) -> dict:
        return {t: [deserialize_message(r, TYPES[t]) for r in raws] for t, raws in self.raw.items()}

    def _spin(self):
        while not self._stop.is_set():
            self.executor.spin_once(timeout_sec=0.05)

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        # take what DDS already delivered (acknowledged to the publishers, not yet through the callbacks):
        # spin on until nothing new arrived for a second (at most 60 s) before stopping
        import time

        end, last, quiet_since = time.monotonic() + 60.0, -1, time.monotonic()
        while time.monotonic() < end:
            n = sum(len(v) for v in self.raw.values())
            if n != last:
                last, quiet_since = n, time.monotonic()
            elif time.monotonic() - quiet_since > 1.0:
                break
            time.sleep(0.1)
        self._stop.set()
        self.thread.join()
        self.node.destroy_node()
