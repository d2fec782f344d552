"""Parameters done the ROS way, over real DDS: a real dyno node (its own process, from an in-process plant
snapshot) is described and set through its parameter services (rclpy's AsyncParameterClient, what
``ros2 param`` uses). Descriptors carry a description and ranges; read-only, wrong-type and out-of-range
sets are refused; writable ones are applied and their effect is observed on the node's topics.

The test plays the dyno's six cylinder partners: every shaft block b it receives is answered with the
cylinders' block b (the snapshot's last cylinder records under a new header), so the dyno advances."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import rclpy
from bench_msgs.msg import BenchStatus, CylinderState, ShaftState
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import ParameterType
from rclpy.node import Node
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from bench_wire import topics
from bench_wire.codec import RecordCodec
from bench_wire.header import Header, read_header
from bench_wire.qos import DIAGNOSTICS_QOS, LOCKSTEP_QOS
from sim_core.records import CylinderOutput

pytestmark = pytest.mark.ros
K = 10
DEADLINE_S = 120.0  # generous: waits end on the event, this only bounds a broken run


@pytest.fixture(scope="module")
def snapshot(tmp_path_factory):
    from sim_core.run import snapshot as snapshots
    from sim_core.run.scenario_config import load_scenario
    from sim_core.run.scenarios import build_plant

    root = Path(__file__).resolve().parents[2]
    loaded = load_scenario(root / "config/scenarios/steady.yaml", [f"block_deg={K}"])
    plant = build_plant(loaded.engine, loaded.scenario)
    plant.run_blocks(1)  # so that the cylinders' last records are whole blocks
    path = tmp_path_factory.mktemp("params") / "snapshot.pkl"
    snapshots.save(snapshots.take(plant), path)
    return path, snapshots.load(path)


def _start(tmp_path, kind, *params):
    log = open(tmp_path / f"{kind}.log", "w+")
    cmd = [sys.executable, "-m", "bench_nodes", kind, "--ros-args"] + sum((["-p", p] for p in params), [])
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE=os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST"))
    return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True), log


def _text(log) -> str:
    log.seek(0)
    return log.read()


class Cylinders:
    """The dyno's partners: answers shaft block b with the six cylinders' block b; records status and clock."""

    def __init__(self, node: Node, snap) -> None:
        self.node = node
        self.records = snap.prev.cylinders
        self.k0 = snap.next_block
        self.codec = RecordCodec(CylinderOutput, CylinderState)
        self.pubs = [node.create_publisher(CylinderState, t, LOCKSTEP_QOS) for t in topics.CYLINDERS]
        self.feeding = True
        self.shaft_blocks = []
        self.statuses = []
        self.clocks = []
        self.diagnostics = []
        self.pending = []  # shaft blocks to answer once every cylinder topic is matched (nothing lost to discovery)
        node.create_subscription(ShaftState, topics.SHAFT, self._on_shaft, LOCKSTEP_QOS, raw=True)
        node.create_timer(0.02, self._pump)
        # the status publisher is latched (depth 1); a deeper history keeps every status this test spins past
        deep_latched = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                                  durability=DurabilityPolicy.TRANSIENT_LOCAL)
        node.create_subscription(BenchStatus, topics.STATUS, lambda m: self.statuses.append(m), deep_latched)
        node.create_subscription(Clock, topics.CLOCK, lambda m: self.clocks.append(m.clock.sec + 1e-9 * m.clock.nanosec),
                                 LOCKSTEP_QOS)
        node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: self.diagnostics.extend(m.status),
                                 DIAGNOSTICS_QOS)

    def _on_shaft(self, raw) -> None:
        b = read_header(raw).block_index
        self.shaft_blocks.append(b)
        if self.feeding:
            self.pending.append(b)
            self._pump()

    def _pump(self) -> None:
        if not self.pending or any(pub.get_subscription_count() < 1 for pub in self.pubs):
            return
        for b in self.pending:
            start_deg = (self.k0 + b - 1) * K if b else self.k0 * K
            header = Header.make(b, start_deg, K if b else 0, 0.0)
            for pub, record in zip(self.pubs, self.records):
                pub.publish(self.codec.encode(record, header))
        self.pending = []


def _spin_until(node, predicate, what: str, timeout_s: float = DEADLINE_S):
    deadline = time.monotonic() + timeout_s
    while not predicate():
        assert time.monotonic() < deadline, f"no {what} within {timeout_s:.0f} s"
        rclpy.spin_once(node, timeout_sec=0.05)


def _call(node, future, what):
    _spin_until(node, future.done, what)
    return future.result()


@pytest.fixture
def bench(tmp_path, snapshot):
    """A running dyno (waiting for its shaft subscriber, the test) + the test's node, client and cylinders."""
    path, snap = snapshot
    proc, log = _start(tmp_path, "dyno", f"snapshot:={path}", "scenario:=parameter_test", "timeout_s:=600.0",
                       f"expected_subscribers:=['{topics.SHAFT}=1']")
    rclpy.init()
    node = Node("parameter_test")
    try:
        cylinders = Cylinders(node, snap)
        client = AsyncParameterClient(node, "dyno")
        deadline = time.monotonic() + DEADLINE_S
        while not client.services_are_ready():
            assert proc.poll() is None, _text(log)
            assert time.monotonic() < deadline, "the dyno's parameter services did not appear"
            rclpy.spin_once(node, timeout_sec=0.1)
        yield node, client, cylinders, proc, log
    finally:
        node.destroy_node()
        rclpy.shutdown()
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGINT)
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
        log.close()


WRITABLE = {"timeout_s", "stall_warn_s", "stall_fault_s", "start_timeout_s", "clock_period_s", "status_period_deg",
            "fault_nan_at_block"}
READ_ONLY = {"snapshot", "block_deg", "expected_subscribers", "expected_subscriber_nodes", "stop_after_blocks",
             "scenario", "await_goals", "limits"}
RCLPY_OWN = {"use_sim_time", "start_type_description_service"}  # declared by rclpy itself


def _set(node, client, name, value):
    result = _call(node, client.set_parameters([Parameter(name, value=value)]), f"set {name}").results[0]
    return result.successful, result.reason


def _get(node, client, name):
    return parameter_value_to_python(_call(node, client.get_parameters([name]), f"get {name}").values[0])


def test_descriptors_refusals_and_applied_changes_of_a_running_dyno(bench, snapshot):
    node, client, cylinders, proc, log = bench
    listed = set(_call(node, client.list_parameters(), "list").result.names)
    assert listed - RCLPY_OWN == WRITABLE | READ_ONLY  # every parameter of ours is in one of the two sets
    names = sorted(WRITABLE | READ_ONLY)
    doc = (Path(__file__).resolve().parents[2] / "docs/ros_packages.md").read_text()
    assert all(f"| `{name}` |" in doc for name in names), "docs/ros_packages.md misses a parameter"
    descriptors = {d.name: d for d in _call(node, client.describe_parameters(names), "describe").descriptors}
    assert set(descriptors) == set(names)
    for name, d in descriptors.items():
        assert len(d.description) > 20, name
        assert d.read_only == (name in READ_ONLY), name
    assert descriptors["block_deg"].type == ParameterType.PARAMETER_INTEGER
    r = descriptors["block_deg"].integer_range[0]
    assert (r.from_value, r.to_value) == (1, 720)
    r = descriptors["timeout_s"].floating_point_range[0]
    assert r.from_value == 0.0 and r.to_value >= 600.0   # 0 = a stall is never a fault
    r = descriptors["status_period_deg"].integer_range[0]
    assert r.from_value == 0 and r.to_value >= 720
    assert descriptors["clock_period_s"].floating_point_range[0].from_value == 0.0
    # K is visible and is the snapshot's
    assert _get(node, client, "block_deg") == snapshot[1].block_deg == K
    assert _get(node, client, "scenario") == "parameter_test"

    # read-only, wrong type, out of range: refused with a reason, value unchanged
    ok, reason = _set(node, client, "snapshot", "/elsewhere.pkl")
    assert not ok and "read-only" in reason
    ok, reason = _set(node, client, "block_deg", 5)
    assert not ok and "read-only" in reason
    ok, reason = _set(node, client, "status_period_deg", -90)
    assert not ok and "out of range" in reason
    ok, reason = _set(node, client, "timeout_s", 1e9)
    assert not ok and "out of range" in reason
    ok, reason = _set(node, client, "clock_period_s", "often")
    assert not ok and "type" in reason.lower()
    assert _get(node, client, "status_period_deg") == 720 and _get(node, client, "timeout_s") == 600.0

    # the dyno runs: status once per cycle (720 deg = 72 blocks of K = 10), /clock every 5 ms of sim time
    _spin_until(node, lambda: len(cylinders.statuses) >= 3, "three statuses at the default period")
    first = [s.block_index for s in cylinders.statuses]
    assert first[-1] - first[-2] == 720 // K, first
    assert all(s.scenario == "parameter_test" for s in cylinders.statuses)
    gaps = [b - a for a, b in zip(cylinders.clocks, cylinders.clocks[1:])]
    assert gaps and max(gaps[1:] or gaps) < 0.01, gaps[:5]

    # the start wait is over: start_timeout_s is refused, not ignored
    ok, reason = _set(node, client, "start_timeout_s", 5.0)
    assert not ok and "started" in reason

    # writable: applied, and the node uses the new value
    assert _set(node, client, "status_period_deg", 90) == (True, "")
    assert _set(node, client, "clock_period_s", 0.05) == (True, "")
    assert _get(node, client, "status_period_deg") == 90 and _get(node, client, "clock_period_s") == 0.05
    n_status, n_clock = len(cylinders.statuses), len(cylinders.clocks)
    _spin_until(node, lambda: len(cylinders.statuses) >= n_status + 6 and len(cylinders.clocks) >= n_clock + 6,
                "statuses and clocks at the new periods")
    # (the first one or two after the change may have been on their way already: judge the last four)
    later = [s.block_index for s in cylinders.statuses[-4:]]
    assert [b - a for a, b in zip(later, later[1:])] == [90 // K] * 3, later
    clocks = cylinders.clocks[-4:]
    assert all(0.05 <= b - a < 0.05 + 1.5 * K / (6.0 * 1180.0) for a, b in zip(clocks, clocks[1:])), clocks

    # timeout_s applied at once: starve the dyno, then shorten its timeout from 600 s to 0.5 s
    cylinders.feeding = False
    assert _set(node, client, "timeout_s", 0.5) == (True, "")
    _spin_until(node, lambda: any("after 0.5 s" in d.message for d in cylinders.diagnostics), "the timeout fault")
    assert proc.wait(timeout=DEADLINE_S) == 3
    text = _text(log)
    assert "parameter status_period_deg = 90: applied" in text and "parameter timeout_s = 0.5: applied" in text


def test_start_timeout_change_applies_before_the_start(tmp_path, snapshot):
    # a dyno that waits for 5 shaft subscribers which never come, with a start wait of 10 minutes: shortening
    # it to 1 s makes it give up with its start-timeout fault
    path, _ = snapshot
    proc, log = _start(tmp_path, "dyno", f"snapshot:={path}", "start_timeout_s:=600.0",
                       f"expected_subscribers:=['{topics.SHAFT}=5']")
    rclpy.init()
    node = Node("parameter_test_start")
    try:
        client = AsyncParameterClient(node, "dyno")
        diagnostics = []
        node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: diagnostics.extend(m.status),
                                 DIAGNOSTICS_QOS)
        _spin_until(node, client.services_are_ready, "the dyno's parameter services")
        assert _set(node, client, "start_timeout_s", 1.0) == (True, "")
        _spin_until(node, lambda: any("start timeout" in d.message for d in diagnostics), "the start-timeout fault")
        assert proc.wait(timeout=DEADLINE_S) == 3
    finally:
        node.destroy_node()
        rclpy.shutdown()
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        log.close()


@pytest.mark.parametrize("kind, param, words", [
    ("cylinder", "block_deg:=5", ["block_deg = 5", "block_deg = 10"]),
    ("cylinder", "index:=7", ["index", "out of range", "7"]),
    ("dyno", "status_period_deg:=-1", ["status_period_deg", "out of range"]),
    ("dyno", "timeout_s:=fast", ["timeout_s", "type"]),
    ("fuel_pump", "expected_subscribers:=['/bench/pump']", ["expected_subscribers", "/bench/pump"]),
])
def test_bad_start_parameters_exit_2_naming_them(tmp_path, snapshot, kind, param, words):
    path, _ = snapshot
    proc, log = _start(tmp_path, kind, f"snapshot:={path}", param)
    try:
        assert proc.wait(timeout=DEADLINE_S) == 2
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    text = _text(log)
    for w in words:
        assert w in text, text
