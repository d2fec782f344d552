"""Limit monitoring on the running graph (bench_nodes.limits, config/limits.yaml; docs/reliability.md).

Each test runs `bench up` with a limit table of its own (the shipped levels are far from the 10 % load point of
load_ramp.yaml, so the tests put one level just past it and say which):

* pmax: main_pmax_bar alarm at 30 bar (the engine fires at ~60 bar), reaction hold: ALARM naming the cylinder,
  the lever held, a LoadRamp goal REJECTED; then `bench estop` from the CLI: STOPPED, the bag closed;
* overspeed: a brake release (a LoadRamp to 0 %) past a warning 2 rpm and an alarm 4 rpm above the start speed,
  reaction fuel_cut: the WARN (/diagnostics, /bench/status) first, then ALARM naming the speed, the fuel pump's
  governor lever to 0, the rack falls;
* NaN: the test hook ``fault_nan_at_block`` of cylinder_3 (a parameter set at run time), reaction stop: the
  dyno stops the bench two blocks later in ALARM, the bag is closed and holds the ERROR.
"""
import signal
import subprocess
import time

import pytest
import yaml
from bench_up import bench, up_in_background, wait_for_status

from bench_nodes import limits
from bench_wire import topics

pytestmark = pytest.mark.ros


def _limits_file(tmp_path, **changes) -> str:
    data = yaml.safe_load(limits.DEFAULT_PATH.read_text())
    for name, value in changes.items():
        data[name] = value
    path = tmp_path / "limits.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


def _statuses(node, until, timeout_s: float = 300.0) -> list:
    """/bench/status messages until ``until(list)`` holds (the deadline only bounds the test)."""
    import rclpy
    from bench_msgs.msg import BenchStatus

    from bench_wire.qos import LATCHED

    seen = []
    sub = node.create_subscription(BenchStatus, topics.STATUS, seen.append, LATCHED)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and not until(seen):
        rclpy.spin_once(node, timeout_sec=0.1)
    node.destroy_subscription(sub)
    return seen


def _finish(proc, timeout_s: float = 300.0):
    try:
        out, err = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    return out, err


def _level(status) -> int:
    """DiagnosticStatus.level as a number (rclpy gives bytes, the bag reader an int)."""
    return status.level[0] if isinstance(status.level, bytes) else int(status.level)


def _bag_diagnostics(bag_dir):
    from bench_bringup.report import read_topics

    return [s for arr in read_topics(bag_dir, [topics.DIAGNOSTICS])[topics.DIAGNOSTICS] for s in arr.status]


def test_pmax_alarm_holds_rejects_goals_and_the_cli_estop_stops_with_the_bag_closed(tmp_path):
    import rclpy
    from bench_msgs.action import LoadRamp
    from bench_msgs.msg import BrakeState
    from rclpy.action import ActionClient
    from rclpy.node import Node

    from bench_wire.qos import LOCKSTEP_QOS

    table = _limits_file(tmp_path, main_pmax_bar={"warn_high": 25.0, "alarm_high": 30.0, "reaction": "hold"})
    proc, bag_dir = up_in_background(tmp_path, "--cycles", "2000", "--limits", table)
    rclpy.init()
    node = Node("limits_pmax_test")
    try:
        seen = _statuses(node, lambda s: any(m.state == "ALARM" for m in s))
        alarm = next((m for m in seen if m.state == "ALARM"), None)
        assert alarm is not None, [m.state for m in seen]
        assert "main_pmax_bar (cylinder" in alarm.message and "alarm level 30" in alarm.message, alarm.message
        assert "reaction hold" in alarm.message
        # held: the lever stays where it is, and a LoadRamp goal is rejected when it arrives (not accepted)
        levers = []
        node.create_subscription(BrakeState, topics.BRAKE, lambda m: levers.extend(m.brake_lever), LOCKSTEP_QOS)
        client = ActionClient(node, LoadRamp, topics.LOAD_RAMP)
        assert client.wait_for_server(timeout_sec=60)
        fut = client.send_goal_async(LoadRamp.Goal(target_load_pct=50.0, duration_s=0.1))
        rclpy.spin_until_future_complete(node, fut, timeout_sec=60)
        assert fut.result() is not None and not fut.result().accepted
        deadline = time.monotonic() + 120
        while len(levers) < 200 and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.1)
        assert len(levers) >= 200 and len(set(levers)) == 1, "the brake lever moved in ALARM"
        # the emergency stop from the command line
        estop = bench("estop", "--reason", "limits test", timeout=120)
        assert estop.returncode == 0, estop.stdout + estop.stderr
        assert "emergency stop: limits test" in estop.stdout
    finally:
        node.destroy_node()
        rclpy.shutdown()
    _, err = _finish(proc)
    assert proc.returncode == 1 and "ended in ALARM" in err, err[-3000:]
    run_dir = bag_dir.with_name(bag_dir.name + "_run")
    assert "LoadRamp goal rejected: the bench is in ALARM" in (run_dir / "dyno.log").read_text()
    # the bag is closed (metadata written) and holds the ALARM, then STOPPED, and both ERRORs
    meta = yaml.safe_load((bag_dir / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["message_count"] > 0
    from bench_bringup.report import read_topics

    states = [m.state for m in read_topics(bag_dir, [topics.STATUS])[topics.STATUS]]
    assert "ALARM" in states and states[-1] == "STOPPED", states
    assert "RUNNING" not in states[states.index("ALARM"):], states
    errors = [s for s in _bag_diagnostics(bag_dir) if _level(s) == 2]
    assert any("main_pmax_bar" in s.message and s.name == "/dyno" for s in errors), [s.message for s in errors]
    assert any(s.message == "emergency stop: limits test" for s in errors)


def test_overspeed_by_a_brake_release_cuts_the_fuel_through_the_governor_lever(tmp_path):
    import rclpy
    from bench_msgs.msg import PumpState
    from bench_msgs.srv import Stop
    from rclpy.node import Node

    from bench_wire.qos import LOCKSTEP_QOS

    # the start speed of load_ramp.yaml is its 1180 rpm equilibrium; a release to 0 % speeds the engine up by
    # ~10 rpm (the governor's droop): the alarm 4 rpm above the start
    start_rpm = 1180.0
    table = _limits_file(tmp_path, engine_overspeed_rpm={"warn_high": start_rpm + 2.0,
                                                         "alarm_high": start_rpm + 4.0, "reaction": "fuel_cut"})
    proc, bag_dir = up_in_background(tmp_path, "--cycles", "2000", "--limits", table)
    rclpy.init()
    node = Node("limits_overspeed_test")
    racks = []
    try:
        first = wait_for_status(node)
        assert first is not None and first.state == "RUNNING", "bench did not come up"
        assert abs(first.speed_rpm - start_rpm) < 1.0, first.speed_rpm
        node.create_subscription(PumpState, topics.PUMP, lambda m: racks.append((m.header.block_index,
                                                                                 list(m.rack_mm))), LOCKSTEP_QOS)
        release = bench("ramp", "--to", "0", "--over", "0.05", "--timeout", "300", timeout=400)
        assert release.returncode in (0, 1), release.stderr   # 1: the alarm interrupted the ramp
        seen = _statuses(node, lambda s: any(m.state == "ALARM" for m in s))
        alarm = next((m for m in seen if m.state == "ALARM"), None)
        assert alarm is not None, [m.state for m in seen]
        assert "engine_overspeed_rpm" in alarm.message and "reaction fuel_cut" in alarm.message, alarm.message
        assert alarm.speed_rpm > start_rpm + 4.0 - 10.0
        deadline = time.monotonic() + 120
        while (not racks or racks[-1][0] < alarm.block_index + 40) and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.1)
        stop = node.create_client(Stop, topics.STOP)
        assert stop.wait_for_service(timeout_sec=30)
        fut = stop.call_async(Stop.Request(reason="test done"))
        rclpy.spin_until_future_complete(node, fut, timeout_sec=30)
    finally:
        node.destroy_node()
        rclpy.shutdown()
    _, err = _finish(proc)
    run_dir = tmp_path / "bag_run"
    pump_log = (run_dir / "fuel_pump.log").read_text()
    assert "fuel cut from block" in pump_log and "engine_overspeed_rpm" in pump_log, pump_log[-2000:]
    cut_at = int(pump_log.split("fuel cut from block ")[1].split(":")[0])
    before = [r for b, rs in racks if b < cut_at for r in rs]
    after = [r for b, rs in racks if b >= cut_at + 20 for r in rs]
    assert before and after, (len(racks), cut_at)
    # lever 0: the governor pulls the rack towards the idle stop
    assert max(after) < min(before[-10:]) - 0.5, (before[-10:], after[:10])
    assert proc.returncode == 1 and "ended in ALARM" in err, err[-3000:]
    # the warning came first: a WARN on /diagnostics naming the value and the level, shown in /bench/status
    from bench_bringup.report import read_topics

    statuses = read_topics(bag_dir, [topics.STATUS])[topics.STATUS]
    first_alarm = next(i for i, m in enumerate(statuses) if m.state == "ALARM")
    warned = [m for m in statuses[:first_alarm] if m.message.startswith("WARN ")]
    assert warned and "engine_overspeed_rpm" in warned[0].message and "warn level 1182" in warned[0].message, \
        [(m.state, m.message) for m in statuses[:first_alarm + 1]]
    warns = [s for s in _bag_diagnostics(bag_dir) if _level(s) == 1 and s.name == "/dyno"]
    assert warns and "engine_overspeed_rpm = 118" in warns[0].message and "warn level 1182" in warns[0].message


def test_nan_injected_into_a_cylinder_stops_the_bench_in_alarm(tmp_path):
    import rclpy
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient

    proc, bag_dir = up_in_background(tmp_path, "--cycles", "2000")
    rclpy.init()
    node = Node("limits_nan_test")
    try:
        status = wait_for_status(node, min_block=5)
        assert status is not None, "bench did not come up"
        client = AsyncParameterClient(node, "cylinder_3")
        assert client.wait_for_services(timeout_sec=60)
        at = int(status.block_index) + 150   # ahead of the graph when the parameter arrives
        fut = client.set_parameters([Parameter("fault_nan_at_block", value=at)])
        rclpy.spin_until_future_complete(node, fut, timeout_sec=60)
        assert fut.result().results[0].successful, fut.result().results[0].reason
    finally:
        node.destroy_node()
        rclpy.shutdown()
    _, err = _finish(proc)
    assert proc.returncode == 1 and "ended in ALARM" in err, err[-3000:]
    from bench_bringup.report import read_topics

    data = read_topics(bag_dir, [topics.STATUS, topics.CYLINDERS[2]])
    statuses = data[topics.STATUS]
    alarm = next(m for m in statuses if m.state == "ALARM")
    assert "/cylinder_3/state (main_p_pa) is not finite" in alarm.message, alarm.message
    assert statuses[-1].state == "STOPPED"
    # a cylinder's alarm takes effect two blocks after the block it was found in; the stop one block later
    assert alarm.block_index == at + 2 and statuses[-1].block_index == at + 3, (alarm, statuses[-1])
    cyl3 = data[topics.CYLINDERS[2]]
    nan_block = next(m for m in cyl3 if m.header.block_index == at)
    assert nan_block.main.p_pa[-1] != nan_block.main.p_pa[-1]   # the NaN is in the bag, as published
    errors = [s for s in _bag_diagnostics(bag_dir) if _level(s) == 2 and s.name == "/cylinder_3"]
    assert errors and "not finite" in errors[0].message
    assert {v.key: v.value for v in errors[0].values}["apply_at_block"] == str(at + 2)


def test_bench_estop_without_a_bench_says_so():
    out = bench("estop", "--timeout", "3", timeout=120)
    assert out.returncode == 1 and "no bench answers on /bench/emergency_stop" in out.stderr, out.stderr
