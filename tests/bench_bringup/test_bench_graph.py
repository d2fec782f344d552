"""The virtual bench end to end: `bench up` (every node its own process, the LoadRamp action, recorder,
analyser, daq) -> a bag that independent readers open; replay through a fresh analyser; bad commands."""
import math
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml
from bench_up import ROOT, SCENARIO, bench, up_in_background, wait_for_status

from bench_bag.typestore import typestore
from bench_wire import topics

pytestmark = pytest.mark.ros
START_S, STALL_S = 300.0, 120.0   # no first / next message for this long: the producer has stopped, not slowed


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench") / "ramp_bag"
    # 6 cycles: the load follows the brake's water fill (dead time 0.1 s, lag 0.68 s), 3 barely move the engine
    proc = bench("up", SCENARIO, "--set", "transient_cycles=6", "--out", str(out), "-q")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "LoadRamp: ramp complete" in proc.stderr
    return out, proc


def test_bag_opens_with_rosbags_and_mcap_with_counts_of_metadata(bag):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from rosbags.highlevel import AnyReader

    path, _ = bag
    meta = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    expected = {t["topic_metadata"]["name"]: t["message_count"] for t in meta["topics_with_message_count"]}
    for topic in (topics.SHAFT, topics.AIRPATH, topics.PUMP, *topics.CYLINDERS, topics.DAQ_CYCLE,
                  topics.ANALYSER_RATES, topics.ANALYSER_CYCLE, topics.CLOCK):
        assert expected.get(topic, 0) > 0, topic
    counts = {}
    with AnyReader([path], default_typestore=typestore()) as reader:
        for conn, _, raw in reader.messages():
            reader.deserialize(raw, conn.msgtype)
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
    assert counts == {t: n for t, n in expected.items() if n}
    mcap_counts = {}
    with open(path / meta["relative_file_paths"][0], "rb") as f:
        for _, channel, _, decoded in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
            mcap_counts[channel.topic] = mcap_counts.get(channel.topic, 0) + 1
            assert decoded is not None
    assert mcap_counts == counts
    assert sum(counts.values()) == meta["message_count"]


def test_graph_blocks_are_contiguous_and_ramp_moves_the_engine(bag):
    from bench_bringup.report import read_topics

    path, _ = bag
    data = read_topics(path, [topics.SHAFT, topics.BRAKE, topics.DAQ_CYCLE, *topics.CYLINDERS])
    for topic in (topics.SHAFT, topics.BRAKE, *topics.CYLINDERS):
        assert [m.header.block_index for m in data[topic]] == list(range(len(data[topic]))), topic
    lever = np.concatenate([np.asarray(m.brake_lever) for m in data[topics.BRAKE]])
    fill = np.concatenate([np.asarray(m.brake_fill) for m in data[topics.BRAKE]])
    assert lever[-1] > lever[0] + 0.3                          # the lever went to the 75 % position ...
    assert fill[-1] > fill[0] + 0.05 and fill[-1] < lever[-1]  # ... the water fill follows it, late and slowly
    cycles = data[topics.DAQ_CYCLE]
    assert cycles[-1].load_pct > cycles[0].load_pct + 5.0      # the brake took up load
    assert cycles[-1].speed_rpm < cycles[0].speed_rpm - 3.0    # and the engine slowed under it


def _raw(path, wanted):
    from rosbags.highlevel import AnyReader

    out = {}
    with AnyReader([path], default_typestore=typestore()) as reader:
        conns = [c for c in reader.connections if c.topic in wanted]
        for conn, _, raw in reader.messages(connections=conns):
            out.setdefault(conn.topic, []).append(bytes(raw))
    return out


def test_replay_through_a_fresh_analyser_reproduces_the_recorded_availability(bag):
    import rclpy
    from bench_msgs.msg import AvailabilityCycle, AvailabilityRates
    from rclpy.node import Node

    from bench_wire.qos import LOCKSTEP_QOS

    path, _ = bag
    want = _raw(path, [topics.ANALYSER_RATES, topics.ANALYSER_CYCLE])
    rclpy.init()
    node = Node("replay_test_listener")
    got = {topics.ANALYSER_RATES: [], topics.ANALYSER_CYCLE: []}
    for topic, cls in ((topics.ANALYSER_RATES, AvailabilityRates), (topics.ANALYSER_CYCLE, AvailabilityCycle)):
        node.create_subscription(cls, topic, lambda raw, t=topic: got[t].append(bytes(raw)), LOCKSTEP_QOS, raw=True)
    an = subprocess.Popen([sys.executable, "-m", "bench_nodes", "analyser", "--ros-args", "-p",
                           f"expected_subscribers:=['{topics.ANALYSER_RATES}=1','{topics.ANALYSER_CYCLE}=1']"],
                          cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    try:
        # the player waits for the analyser's subscriptions, then replays only the cylinder topics
        play = subprocess.Popen([sys.executable, "-m", "bench", "replay", str(path), "--rate", "0",
                                 "--wait-for-subscribers", "60", "--topics", *topics.CYLINDERS], cwd=ROOT,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        # the analyser's pace on a loaded machine has no wall-clock bound (a run of the loops beside other
        # work took > 300 s here): wait while its output keeps coming; give up after START_S without a first
        # message (start-up, discovery) or STALL_S without a next one
        count = lambda: sum(len(v) for v in got.values())  # noqa: E731
        last, last_change = count(), time.monotonic()
        while any(len(got[t]) < len(want[t]) for t in want) and \
                time.monotonic() - last_change < (STALL_S if last else START_S):
            rclpy.spin_once(node, timeout_sec=0.1)
            if count() != last:
                last, last_change = count(), time.monotonic()
        _, perr = play.communicate(timeout=120)
        assert play.returncode == 0, perr[-2000:]
    finally:
        an.send_signal(signal.SIGINT)
        an.wait(timeout=120)
        node.destroy_node()
        rclpy.shutdown()
    for topic in want:
        assert len(got[topic]) == len(want[topic]), topic
        assert sorted(got[topic]) == sorted(want[topic]), topic   # cylinders interleave freely; bytes exact



def _running_bench(tmp_path):
    """`bench up` (recording, no ramp, long) in the background, once it has done 40 blocks."""
    import rclpy
    from rclpy.node import Node

    proc, bag_dir = up_in_background(tmp_path, "--cycles", "400")
    rclpy.init()
    node = Node("bench_test_watcher")
    try:
        assert wait_for_status(node, min_block=40) is not None, "bench did not come up"
    finally:
        node.destroy_node()
        rclpy.shutdown()
    return proc, bag_dir


def test_bad_ramp_commands_are_refused_and_change_nothing(tmp_path):
    import rclpy
    from bench_msgs.action import LoadRamp
    from bench_msgs.msg import BrakeState
    from bench_msgs.srv import Hold, Stop
    from rclpy.action import ActionClient
    from rclpy.node import Node

    from bench_wire.qos import LOCKSTEP_QOS

    proc, _ = up_in_background(tmp_path, "--cycles", "400", "--no-record")
    rclpy.init()
    node = Node("bad_commands_test")
    try:
        assert wait_for_status(node) is not None, "bench did not come up"
        levers = []
        node.create_subscription(BrakeState, topics.BRAKE, lambda m: levers.extend(m.brake_lever), LOCKSTEP_QOS)
        client = ActionClient(node, LoadRamp, topics.LOAD_RAMP)
        assert client.wait_for_server(timeout_sec=30)
        refused_fields = []
        for target, duration, start, ref, field in [
                (-5.0, 0.2, 0.0, 0.0, "target_load_pct"), (120.0, 0.2, 0.0, 0.0, "target_load_pct"),
                (math.nan, 0.2, 0.0, 0.0, "target_load_pct"), (75.0, 0.0, 0.0, 0.0, "duration_s"),
                (75.0, -1.0, 0.0, 0.0, "duration_s"), (75.0, math.nan, 0.0, 0.0, "duration_s"),
                (75.0, 0.2, -1.0, 0.0, "start_time_s"), (75.0, 0.2, math.nan, 0.0, "start_time_s"),
                (75.0, 0.2, 0.0, -1.0, "reference_speed_rpm"), (75.0, 0.2, 0.0, math.nan, "reference_speed_rpm"),
                (100.0, 0.2, 0.0, 300.0, "target_load_pct")]:  # beyond the brake at 300 rpm
            fut = client.send_goal_async(LoadRamp.Goal(target_load_pct=target, duration_s=duration,
                                                       start_time_s=start, reference_speed_rpm=ref))
            rclpy.spin_until_future_complete(node, fut, timeout_sec=30)
            # rejected when it arrives (never accepted then aborted); the dyno's log names the field
            assert fut.result() is not None and not fut.result().accepted, (target, duration, start, ref)
            refused_fields.append(field)
        # wait for 30 more brake blocks after the last refusal (an event; the deadline only bounds the test)
        seen = len(levers)
        deadline = time.monotonic() + 120.0
        while len(levers) < seen + 30 * 10 and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.1)
        assert len(levers) >= seen + 300, "the brake stopped publishing"
        assert len(set(levers)) == 1, "a refused command moved the brake lever"
        # a ramp armed for later, then /dyno/hold: the goal ends (not succeeded) and the lever stays
        fut = client.send_goal_async(LoadRamp.Goal(target_load_pct=60.0, duration_s=0.1, start_time_s=1.0e4))
        rclpy.spin_until_future_complete(node, fut, timeout_sec=30)
        assert fut.result().accepted
        res_fut = fut.result().get_result_async()
        hold = node.create_client(Hold, topics.HOLD)
        assert hold.wait_for_service(timeout_sec=10)
        hold_fut = hold.call_async(Hold.Request())
        rclpy.spin_until_future_complete(node, hold_fut, timeout_sec=10)
        assert hold_fut.result().success
        rclpy.spin_until_future_complete(node, res_fut, timeout_sec=30)
        res = res_fut.result().result
        assert not res.success and "hold" in res.message, res.message
        assert len(set(levers)) == 1, "the held ramp moved the brake lever"
        stop = node.create_client(Stop, topics.STOP)
        assert stop.wait_for_service(timeout_sec=10)
        fut = stop.call_async(Stop.Request(reason="test done"))
        rclpy.spin_until_future_complete(node, fut, timeout_sec=10)
        assert fut.result().success
    finally:
        node.destroy_node()
        rclpy.shutdown()
        try:
            proc.wait(timeout=60)
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGINT)
            proc.wait(timeout=30)
    assert proc.returncode == 0, proc.stderr[-3000:]
    rejected = [line for line in (tmp_path / "bag_run" / "dyno.log").read_text().splitlines()
                if "LoadRamp goal rejected" in line]
    assert len(rejected) == len(refused_fields), rejected
    for line, field in zip(rejected, refused_fields):
        assert field in line, (field, line)


def _kill_watching_the_shaft(pid: int, watch_s: float = 1.5, timeout_s: float = 120.0) -> int | None:
    """SIGKILL ``pid`` once /shaft/state has been watched for ``watch_s`` (best effort: the watcher holds nothing
    back); the newest shaft block this process received at least 1 s before the kill (None: none seen)."""
    import rclpy
    from bench_msgs.msg import ShaftState
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    rclpy.init()
    node = Node("bench_test_shaft_watcher")
    seen: list[tuple[float, int]] = []
    node.create_subscription(ShaftState, topics.SHAFT, lambda m: seen.append((time.monotonic(), m.header.block_index)),
                             QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT))
    try:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and not (seen and time.monotonic() - seen[0][0] >= watch_s):
            rclpy.spin_once(node, timeout_sec=0.05)
        killed_at = time.monotonic()
        os.kill(pid, signal.SIGKILL)
    finally:
        node.destroy_node()
        rclpy.shutdown()
    early = [block for t, block in seen if t <= killed_at - 1.0]
    return max(early) if early else None


def test_kill_of_a_physics_node_stops_the_others_naming_it(tmp_path):
    proc, bag_dir = _running_bench(tmp_path)
    run_dir = bag_dir.with_name(bag_dir.name + "_run")
    pid = int(subprocess.run(["pgrep", "-f", f"__node:=cylinder_3 .*{run_dir}"], capture_output=True,
                             text=True).stdout.split()[0])
    shaft_a_second_before = _kill_watching_the_shaft(pid)
    _, err = proc.communicate(timeout=300)
    logs = {name: (run_dir / f"{name}.log").read_text() for name in ("dyno", "turbocharger")}
    for name, log in logs.items():
        assert "timeout" in log or "lost its publisher" in log, (name, log[-1500:])
        assert re.search(r"\[ERROR\] \[\d+\.\d+\]", log), (name, log[-1500:])   # reported as an error
    # a partner still waiting for the dead node names it; one whose input from it had arrived (a SIGKILL can cut
    # a sample's delivery to some of its readers) waits for a partner that stopped because of it, and names that
    assert any("cylinder_3" in log for log in logs.values()), {n: log[-1500:] for n, log in logs.items()}
    for name, log in logs.items():
        assert "cylinder_3" in log or any(other in log for other in logs if other != name), (name, log[-1500:])
    assert proc.returncode != 0
    assert "the first node to fail: cylinder_3" in err, err[-3000:]
    # every block recorded before the fault is in the bag, contiguous from the initial state
    rec = bench("recover", str(bag_dir))
    assert rec.returncode == 0, rec.stderr
    from bench_bringup.report import read_topics

    data = read_topics(bag_dir, [topics.SHAFT, topics.CYLINDERS[2], topics.CYLINDERS[0]])
    for topic, msgs in data.items():
        assert [m.header.block_index for m in msgs] == list(range(len(msgs))), topic
    # what the dead node published before its last second is in the bag: shaft block n needs cylinder block
    # n - 1, so cylinder_3 had published blocks 0 .. n - 1 before this process saw shaft block n, a second or
    # more before the kill (its very last samples may have reached only some readers: docs/reliability.md)
    assert shaft_a_second_before is not None, "no /shaft/state block seen a second before the kill"
    assert len(data[topics.CYLINDERS[2]]) >= shaft_a_second_before, (len(data[topics.CYLINDERS[2]]),
                                                                      shaft_a_second_before)
    assert len(data[topics.SHAFT]) > shaft_a_second_before


def test_ctrl_c_stops_every_node_cleanly_and_closes_the_bag(tmp_path):
    proc, bag_dir = _running_bench(tmp_path)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err[-2000:]
    assert "interrupted" in err
    run_dir = bag_dir.with_name(bag_dir.name + "_run")
    left = subprocess.run(["pgrep", "-f", str(run_dir)], capture_output=True, text=True).stdout.split()
    assert not left, f"processes left running: {left}"
    meta = yaml.safe_load((bag_dir / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["message_count"] > 0
    from bench_bringup.report import read_topics

    shaft = read_topics(bag_dir, [topics.SHAFT])[topics.SHAFT]
    assert [m.header.block_index for m in shaft] == list(range(len(shaft)))


def test_set_overrides_reach_the_daq_and_the_status_names_the_scenario(tmp_path):
    """`--set engine.bore_m` reaches /daq/cycle (the daq reads the engine of the run's initial state, not
    config/engine.yaml), BenchStatus names the scenario, and no status field is NaN."""
    from bench_bringup.report import read_topics
    from sim_core.run.scenario_config import load_scenario

    out = tmp_path / "bore_bag"
    proc = bench("up", SCENARIO, "--set", "engine.bore_m=0.150", "--cycles", "2", "--no-ramp", "--out", str(out),
                 "-q")
    assert proc.returncode == 0, proc.stderr[-3000:]
    vd = load_scenario(SCENARIO, ["engine.bore_m=0.150"]).engine.engine.swept_volume_m3
    vd_default = load_scenario(SCENARIO).engine.engine.swept_volume_m3
    assert vd / vd_default > 1.1
    got = read_topics(out, [topics.DAQ_CYCLE, topics.STATUS])
    cycles, statuses = got[topics.DAQ_CYCLE], got[topics.STATUS]
    assert len(cycles) == 2 and statuses
    for c in cycles:  # bmep = 4 pi T / (6 V_d): the daq used the overridden swept volume
        assert math.isclose(c.bmep_bar * 1e5 * 6 * vd, c.torque_nm * 4 * math.pi, rel_tol=1e-9), (c.bmep_bar, c.torque_nm)
    for s in statuses:
        assert s.scenario == "load_ramp"
        for name in ("speed_rpm", "load_pct", "target_load_pct"):
            assert math.isfinite(getattr(s, name)), (name, s)
    # without a ramp the target is the load the brake was set to in the warm-up (10 %)
    assert abs(statuses[0].target_load_pct - statuses[-1].load_pct) < 1.0
