"""bench_bringup.graph: the graph spec and what follows from it (no ROS needed)."""
from pathlib import Path

from bench_bringup import graph, launcher
from bench_wire import topics


def _counts(nodes):
    return graph.subscriber_counts(nodes)


def test_the_physics_follow_the_jacobi_schedule_of_docs_components():
    nodes = {n.name: n for n in graph.physics_nodes()}
    assert sorted(nodes) == sorted(["dyno", "fuel_pump", "turbocharger"] + [f"cylinder_{i}" for i in range(1, 7)])
    assert set(nodes["dyno"].subscribes) == {*topics.CYLINDERS, topics.DIAGNOSTICS}   # + the others' alarms
    assert topics.SHAFT in nodes["fuel_pump"].subscribes
    for i in range(1, 7):
        cyl = nodes[f"cylinder_{i}"]
        assert cyl.publishes == (topics.cylinder_state(i), topics.DIAGNOSTICS) and cyl.parameters == {"index": i}
        assert {topics.SHAFT, topics.AIRPATH, topics.PUMP} <= set(cyl.subscribes)
    # every lock-step output has a physics reader, every physics input a publisher
    published = {t for n in nodes.values() for t in n.publishes}
    for n in nodes.values():
        assert set(n.subscribes) <= published, n.name


def test_subscriber_counts_are_derived_from_who_subscribes():
    nodes = graph.bench_graph(record=True)
    c = _counts(nodes)
    # shaft: pump, turbocharger, 6 cylinders, analyser (plant balance), daq, the recorder twice (+ its lag probe)
    assert c[topics.SHAFT] == 12
    # air path: 6 cylinders, analyser, daq, recorder
    assert c[topics.AIRPATH] == 9
    # a cylinder's state: dyno, turbocharger, analyser, daq, recorder
    assert all(c[t] == 5 for t in topics.CYLINDERS)
    # /clock: 8 followers, the recorder twice (raw + its sim-time clock)
    assert c[topics.CLOCK] == 10
    # /bench/status: 8 followers, the console, the recorder
    assert c[topics.STATUS] == 10
    assert c[topics.ANALYSER_RATES] == 1 and c[topics.DAQ_CYCLE] == 1
    # /diagnostics (the limit reports): the dyno and the fuel pump (the reactions), the recorder
    assert c[topics.DIAGNOSTICS] == 3
    without = _counts(graph.bench_graph(record=False))
    assert without[topics.SHAFT] == 10 and without[topics.ANALYSER_RATES] == 0 and without[topics.CLOCK] == 8


def test_node_parameters_carry_the_gate_the_snapshot_and_the_run_length(tmp_path):
    nodes = graph.bench_graph(record=True)
    by = {n.name: n for n in nodes}
    snap = tmp_path / "snapshot.pkl"
    dyno = launcher.node_parameters(by["dyno"], nodes, snap, 42)
    assert dyno["snapshot"] == str(snap) and dyno["stop_after_blocks"] == 42
    assert dyno["expected_subscribers"] == [f"{topics.SHAFT}=12", f"{topics.BRAKE}=3", f"{topics.CLOCK}=10",
                                           f"{topics.STATUS}=10", f"{topics.DIAGNOSTICS}=3"]
    daq = launcher.node_parameters(by["daq"], nodes, snap, 42)
    assert daq["snapshot"] == str(snap) and "stop_after_blocks" not in daq
    analyser = launcher.node_parameters(by["analyser"], nodes, snap, 42, external={topics.ANALYSER_RATES: 2})
    assert analyser["expected_subscribers"] == [f"{topics.ANALYSER_RATES}=3", f"{topics.ANALYSER_CYCLE}=1",
                                                f"{topics.ANALYSER_PLANT_CYCLE}=1", f"{topics.DIAGNOSTICS}=3"]
    assert analyser["snapshot"] == str(snap)
    assert "expected_subscribers" not in launcher.node_parameters(by["bench_console"], nodes, snap, 42)


def test_the_live_view_is_the_recorders_when_it_records_everything_and_never_gates_the_graph():
    plain, live = graph.bench_graph(), graph.bench_graph(live_port=9001)
    assert _counts(plain) == _counts(live)
    assert not any(n.role == "viewer" for n in live)
    args = launcher.recorder_arguments(live, launcher.Recording(Path("/b"), {}))
    assert args[-2:] == ["--live", "9001"] and "--live" not in launcher.recorder_arguments(
        plain, launcher.Recording(Path("/b"), {}))
    for nodes in (graph.bench_graph(live_port=9001, profile="lab"), graph.bench_graph(record=False, live_port=9001)):
        viewer = next(n for n in nodes if n.role == "viewer")   # no recorder of the block topics: a node of its own
        assert viewer.executable == "live_view" and viewer.parameters["port"] == 9001 and not viewer.subscribes
        assert _counts(nodes) == _counts([n for n in nodes if n.role != "viewer"])


def test_the_recorder_records_every_topic_once_and_the_observers_outputs():
    nodes = graph.bench_graph(record=True)
    rec = graph.recorded_topics(nodes)
    assert len(rec) == len(set(rec))
    assert set(rec) == {*graph.PHYSICAL, topics.CLOCK, topics.STATUS, topics.DIAGNOSTICS, topics.DAQ_CRANK,
                        topics.DAQ_TIME, topics.DAQ_CYCLE, topics.ANALYSER_RATES, topics.ANALYSER_CYCLE,
                        topics.ANALYSER_PLANT_CYCLE}
    args = launcher.recorder_arguments(nodes, launcher.Recording(Path("/b"), {"a": 1, "b": 2}))
    assert args[:4] == ["--out", "/b", "--use-sim-time", "--topics"]
    assert args[args.index("--meta"):args.index("--block-topics")] == ["--meta", "a=1", "--meta", "b=2"]
    assert set(args[args.index("--block-topics") + 1:args.index("--lag-topic")]) == set(graph.PHYSICAL)   # strays
    assert args[args.index("--lag-topic") + 1:] == ["/recorder/lag"]   # never recorded (not in --topics)
    assert graph.recorded_topics(graph.bench_graph(record=False)) == []


def test_node_commands_run_the_registered_executables():
    spec = next(n for n in graph.physics_nodes() if n.name == "cylinder_3")
    cmd = launcher.node_command(spec, {"index": 3})
    assert cmd[1:4] == ["-m", "bench_nodes", "cylinder"]
    assert cmd[cmd.index("-r") + 1] == "__node:=cylinder_3" and "index:=3" in cmd
    from bench_bringup.executables import EXECUTABLES as BRINGUP
    from bench_nodes.executables import EXECUTABLES
    for n in graph.bench_graph():
        assert n.executable in (EXECUTABLES if n.package == "bench_nodes" else BRINGUP), n.name


def test_each_block_topic_has_the_one_publisher_the_stray_filter_expects():
    nodes = graph.bench_graph(record=True)
    publishers = {t: [n.name for n in nodes if t in n.publishes] for t in graph.PHYSICAL}
    assert publishers == {t: [topics.BLOCK_PUBLISHER[t]] for t in graph.PHYSICAL}


def test_a_namespace_moves_every_node_and_bench_name_and_the_recorded_topics():
    args = launcher.node_ros_args("dyno", {}, "bench_b")
    rules = [args[i + 1] for i, a in enumerate(args) if a == "-r"]
    assert "__ns:=/bench_b" in rules and f"{topics.SHAFT}:=/bench_b{topics.SHAFT}" in rules
    assert f"{topics.LOAD_RAMP}/_action/send_goal:=/bench_b{topics.LOAD_RAMP}/_action/send_goal" in rules
    assert launcher.namespace_args("") == [] and "-r" not in launcher.node_ros_args("dyno", {})[3:]
    nodes = graph.bench_graph(record=True)
    rec = launcher.recorder_arguments(nodes, launcher.Recording(Path("/b"), {}), "bench_b")
    topics_given = rec[rec.index("--topics") + 1:rec.index("--block-topics")]
    assert topics_given and all(t.startswith("/bench_b/") for t in topics_given)
    assert rec[rec.index("--lag-topic") + 1] == "/bench_b/recorder/lag"


def test_start_timeouts_name_the_expected_subscriber_nodes(tmp_path):
    nodes = graph.bench_graph(record=True)
    dyno = launcher.node_parameters(next(n for n in nodes if n.name == "dyno"), nodes, tmp_path / "s.pkl", 42,
                                    overrides={"dyno": {"await_goals": 1}})
    entry = next(e for e in dyno["expected_subscriber_nodes"] if e.startswith(topics.SHAFT + "="))
    assert set(entry.split("=")[1].split(",")) == {"fuel_pump", "turbocharger", "daq", "analyser", "recorder",
                                                   *(f"cylinder_{i}" for i in range(1, 7))}
    assert dyno["await_goals"] == 1
