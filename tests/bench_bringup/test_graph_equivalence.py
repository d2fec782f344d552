"""The node graph (each node its own process, real DDS) reproduces the in-process plant bit for bit: every
physical block record, and the availability terms and the plant-wide balance of the analyser node."""
import copy
import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest
import rclpy
from graph_observer import GraphObserver

from bench_wire import convert, topics
from sim_core.records import AirPathOutput, CylinderOutput, ShaftOutput

pytestmark = pytest.mark.ros
ROOT = Path(__file__).resolve().parents[2]


def _plant(block_deg):
    from sim_core.run.scenario_config import load_scenario
    from sim_core.run.scenarios import build_plant

    loaded = load_scenario(ROOT / "config/scenarios/steady.yaml", [f"block_deg={block_deg}"])
    plant = build_plant(loaded.engine, loaded.scenario)
    plant.run_blocks(720 // block_deg)  # one engine cycle in-process first
    return plant


def _assert_record_equal(got, want, where):
    for f in dataclasses.fields(want):
        w = getattr(want, f.name)
        if isinstance(w, np.ndarray):
            np.testing.assert_array_equal(getattr(got, f.name), w, err_msg=f"{where}.{f.name}")


@pytest.mark.parametrize("block_deg, cycles, single", [(10, 5, False), (1, 5, False), (10, 2, True)])
def test_graph_equals_in_process(tmp_path, block_deg, cycles, single):
    from bench_bringup import graph
    from bench_bringup.launcher import launch_graph
    from sim_core.run import snapshot

    plant = _plant(block_deg)
    snap_path = snapshot.save(snapshot.take(plant), tmp_path / "snapshot.pkl")
    reference = copy.deepcopy(plant)
    n_blocks = cycles * 720 // block_deg
    outs = [reference.step() for _ in range(n_blocks)]
    # the analyser node runs in the graph too; it holds its output until our observer listens
    nodes = graph.physics_nodes() + [n for n in graph.observer_nodes() if n.name == "analyser"]
    rclpy.init()
    try:
        with GraphObserver() as obs:
            run = launch_graph(nodes, snap_path, n_blocks, external=GraphObserver.subscriptions, log_dir=tmp_path,
                               single_process=single)
    finally:
        rclpy.shutdown()
    assert run.ok, {n: (rc, run.stderr[n][-2000:]) for n, rc in run.returncodes.items() if rc}
    received = obs.msgs
    for topic in (topics.SHAFT, topics.AIRPATH, topics.PUMP) + topics.CYLINDERS:
        assert [m.header.block_index for m in received[topic]] == list(range(n_blocks + 1)), topic
    # compare block by block, so that a failure names the first divergence
    for b in range(n_blocks):
        want = outs[b]
        for i, topic in enumerate(topics.CYLINDERS):
            got = convert.msgs_to_record(CylinderOutput, received[topic][b + 1], cylinder=i + 1)
            _assert_record_equal(got, want.cylinders[i], f"block {b} {topic}")
        _assert_record_equal(convert.msgs_to_record(AirPathOutput, received[topics.AIRPATH][b + 1]), want.air,
                             f"block {b} airpath")
        shaft = convert.msgs_to_record(ShaftOutput, received[topics.SHAFT][b + 1], received[topics.BRAKE][b + 1])
        _assert_record_equal(shaft, want.shaft, f"block {b} shaft")
        pump = received[topics.PUMP][b + 1]
        np.testing.assert_array_equal(np.frombuffer(pump.rack_mm), want.pump.rack_mm, err_msg=f"block {b} rack")
        assert [convert.msg_to_command(c) for c in pump.commands] == list(want.pump.commands), f"block {b}"

    # availability terms: the graph's analyser node == sim_core.second_law.availability on the in-process records
    from sim_core.second_law.availability import AvailabilityAnalyser

    got = {}
    for m in received[topics.ANALYSER_RATES]:
        got.setdefault(m.cylinder, []).append(m)
    for i in range(6):
        ref = AvailabilityAnalyser(initial=plant.prev.cylinders[i])
        msgs = got[i + 1]
        assert len(msgs) == n_blocks, f"cylinder {i + 1}: {len(msgs)} rate blocks"
        for b, msg in enumerate(msgs):
            rates, _ = ref.feed(outs[b].cylinders[i])
            for name in ("work", "heat", "fuel", "control_volume", "irreversibility", "irreversibility_entropy"):
                np.testing.assert_array_equal(np.frombuffer(getattr(msg.main, f"{name}_j")), getattr(rates.main, name),
                                              err_msg=f"cylinder {i + 1} block {b} main.{name}")
                if name != "work":
                    np.testing.assert_array_equal(np.frombuffer(getattr(msg.pre, f"{name}_j")),
                                                  getattr(rates.pre, name), err_msg=f"cylinder {i + 1} block {b} pre.{name}")
            for name, value in (("intake_flow", rates.intake_flow), ("exhaust_flow", rates.exhaust_flow),
                                ("throat_flow", rates.throat_flow)):
                np.testing.assert_array_equal(np.frombuffer(getattr(msg.main, f"{name}_j")), value)
            # the prechamber's work and flow arrays are left empty: they carry nothing (zero work, no valves,
            # its throat term the main's negative), so main + pre is the whole cylinder
            assert not np.any(rates.pre.work), f"cylinder {i + 1} block {b}: prechamber work"
            assert not any(len(getattr(msg.pre, f"{n}_j")) for n in ("work", "intake_flow", "exhaust_flow", "throat_flow"))

    # the plant-wide balance: the analyser node (from /airpath/state, /shaft/state, /brake/state and the
    # cylinders) == sim_core.second_law.plant_balance on the in-process blocks; the first engine cycle only
    # leads in (the snapshot's block gives no duration of its first degree), the others are all reported
    from sim_core.run.engine_config import EngineConfig
    from sim_core.second_law.plant_balance import PlantBalanceParams, balance_blocks

    want_plant = balance_blocks(outs, PlantBalanceParams.from_engine(EngineConfig.load()), prev=plant.prev)
    got_plant = received[topics.ANALYSER_PLANT_CYCLE]
    assert len(want_plant) == cycles - 1 and len(got_plant) == len(want_plant)
    for msg, want in zip(got_plant, want_plant):
        assert (msg.start_deg, msg.end_deg) == (want["start_deg"], want["end_deg"])
        assert dict(zip(msg.names, msg.values_j)) == {k[:-2]: v for k, v in want.items() if k.endswith("_j")}
        assert msg.closure_pct == want["closure_pct"] and abs(msg.closure_pct) < 0.1
        assert msg.exhaust_to_ambient_pct == want["exhaust_to_ambient_pct"]


def test_bench_up_of_a_load_ramp_equals_bench_run(tmp_path):
    """The scripted scenario end to end: `bench up` (every node its own process, the recorder on, the ramp
    sent through the LoadRamp action) records the same shaft speed and cylinder pressures, bit for bit, as
    `bench run` of the same scenario computes in-process."""
    import math
    import subprocess

    from bench_bringup.report import read_topics
    from sim_core.run.scenario_config import load_scenario
    from sim_core.run.scenarios import run_scenario

    scenario = ROOT / "config" / "scenarios" / "load_ramp.yaml"
    overrides = ["block_deg=10", "ramp_start_cycle=1", "ramp_time_s=0.1", "transient_cycles=3"]
    trace = run_scenario(load_scenario(scenario, overrides)).plant.trace()
    bag = tmp_path / "bag"
    proc = subprocess.run([sys.executable, "-m", "bench", "up", str(scenario), *sum((["--set", o] for o in overrides),
                                                                                   []),
                           "--cycles", "3", "--out", str(bag), "-q"], cwd=ROOT, capture_output=True, text=True,
                          timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "LoadRamp: ramp complete" in proc.stderr, proc.stderr[-3000:]
    msgs = read_topics(bag, [topics.SHAFT, topics.CYLINDERS[0]])

    def joined(topic, get):
        return np.concatenate([get(m) for m in msgs[topic] if m.header.block_index >= 1])

    speed_rpm = joined(topics.SHAFT, lambda m: m.speed_rad_s) * (30.0 / math.pi)
    assert len(speed_rpm) == 3 * 720 == len(trace["speed_rpm"])
    np.testing.assert_array_equal(speed_rpm, trace["speed_rpm"])
    np.testing.assert_array_equal(joined(topics.CYLINDERS[0], lambda m: m.main.p_pa) * 1e-5, trace["p_main_bar_1"])
    # the ramp loaded the engine inside the compared window: the brake's water fill (0.1 s dead time, 0.68 s
    # lag) has built ~2 points of load by the 3rd cycle, the speed has fallen ~2.5 rpm (issue 11)
    assert speed_rpm.min() < speed_rpm[0] - 2.0
    brake = read_topics(bag, [topics.BRAKE])[topics.BRAKE]
    fill = np.concatenate([np.asarray(m.brake_fill) for m in brake if m.header.block_index >= 1])
    assert fill[-1] > fill[0] + 0.02 and np.array_equal(fill, trace["brake_fill"])
