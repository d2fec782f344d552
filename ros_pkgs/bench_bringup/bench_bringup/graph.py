"""The bench graph as data: which nodes run, what each publishes and subscribes, and what follows from it
(the subscriber counts each publisher waits for before its first message, the recorder's topics).

One spec serves both ways of starting the graph: ``bench up`` (bench_bringup.launcher) and the launch file
``ros2 launch bench_bringup bench.launch.py``. The Jacobi schedule of docs/components.md is the physics part.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from bench_wire import topics

PHYSICAL = (topics.SHAFT, topics.BRAKE, topics.AIRPATH, topics.PUMP, *topics.CYLINDERS)
# every physics node but the clock owner runs on /clock (use_sim_time) and ends on /bench/status STOPPED
FOLLOW = (topics.CLOCK, topics.STATUS)


@dataclass(frozen=True)
class NodeSpec:
    """One node of the graph: ``ros2 run <package> <executable> --ros-args -r __node:=<name>``."""

    name: str
    executable: str
    role: str                                  # physics | observer | recorder | viewer | console
    package: str = "bench_nodes"
    parameters: dict = field(default_factory=dict)   # fixed per-node ROS parameters (e.g. index)
    publishes: tuple = ()
    subscribes: tuple = ()                     # a topic twice = two subscriptions (the recorder's /clock)
    arguments: tuple = ()                      # command-line options before --ros-args (the recorder's --live)


def physics_nodes() -> list[NodeSpec]:
    """dyno (brake + shaft, owns /clock and /bench/status), fuel_pump, turbocharger, cylinder_1..6."""
    diag = topics.DIAGNOSTICS   # limit reports: every physics node publishes them, the dyno and the pump react
    nodes = [
        NodeSpec("dyno", "dyno", "physics",
                 publishes=(topics.SHAFT, topics.BRAKE, topics.CLOCK, topics.STATUS, diag),
                 subscribes=(*topics.CYLINDERS, diag)),
        NodeSpec("fuel_pump", "fuel_pump", "physics", publishes=(topics.PUMP, diag),
                 subscribes=(topics.SHAFT, *FOLLOW, diag)),
        NodeSpec("turbocharger", "turbocharger", "physics", publishes=(topics.AIRPATH, diag),
                 subscribes=(topics.SHAFT, *topics.CYLINDERS, *FOLLOW)),
    ]
    nodes += [NodeSpec(f"cylinder_{i}", "cylinder", "physics", parameters={"index": i},
                       publishes=(topics.cylinder_state(i), diag),
                       subscribes=(topics.SHAFT, topics.AIRPATH, topics.PUMP, *FOLLOW)) for i in range(1, 7)]
    return nodes


def with_limits(nodes: list[NodeSpec], path) -> list[NodeSpec]:
    """``nodes`` with parameter ``limits`` (the limit table file) on the physics nodes and the observers."""
    import dataclasses

    return [dataclasses.replace(n, parameters={**n.parameters, "limits": str(path)})
            if n.role in ("physics", "observer") else n for n in nodes]


def observer_nodes(daq_parameters: dict | None = None) -> list[NodeSpec]:
    """analyser (second law from the cylinder states; the plant-wide balance also from the air path, shaft and
    brake states) and daq (measured channels, cycle summary; its driver and
    file in ``daq_parameters``, docs/daq.md)."""
    return [
        NodeSpec("analyser", "analyser", "observer",
                 publishes=(topics.ANALYSER_RATES, topics.ANALYSER_CYCLE, topics.ANALYSER_PLANT_CYCLE,
                            topics.DIAGNOSTICS),
                 subscribes=(*topics.CYLINDERS, topics.SHAFT, topics.BRAKE, topics.AIRPATH)),
        NodeSpec("daq", "daq", "observer", parameters=dict(daq_parameters or {}),
                 publishes=(topics.DAQ_CRANK, topics.DAQ_TIME, topics.DAQ_CYCLE, topics.DIAGNOSTICS),
                 subscribes=PHYSICAL),
    ]


# what a lab keeps: the measured channels, the cycle summaries, the status, the analyser's cycles
LAB_TOPICS = (topics.DAQ_CRANK, topics.DAQ_TIME, topics.DAQ_CYCLE, topics.STATUS, topics.ANALYSER_CYCLE,
              topics.ANALYSER_PLANT_CYCLE,
              topics.DIAGNOSTICS, topics.CLOCK)
PROFILES = ("full", "lab")


def recorder_node(observers: list[NodeSpec], profile: str = "full", live_port: int | None = None) -> NodeSpec:
    """The recorder. Profile ``full``: every physical topic, /clock, the status, diagnostics and whatever the
    observers publish; ``lab``: LAB_TOPICS only. It subscribes to /clock once more for its sim-time clock, and to
    /shaft/state once more when it records it: its lag probe (bench_nodes.recorder_lag), which the dyno's start
    gate must count too. ``live_port``: it also serves what it records to the Foxglove app (``--live``)."""
    if profile not in PROFILES:
        raise ValueError(f"profile = {profile!r}: must be one of {', '.join(PROFILES)}")
    recorded = (*PHYSICAL, topics.CLOCK, topics.STATUS, topics.DIAGNOSTICS, *(t for o in observers for t in o.publishes))
    recorded = tuple(dict.fromkeys(recorded))   # each once (the daq publishes /diagnostics too)
    if profile == "lab":
        recorded = tuple(t for t in recorded if t in LAB_TOPICS)
    probe = (topics.SHAFT,) if topics.SHAFT in recorded else ()
    live = ("--live", str(int(live_port))) if live_port is not None else ()
    return NodeSpec("recorder", "recorder", "recorder", subscribes=(*recorded, topics.CLOCK, *probe), arguments=live)


def live_view_node(port: int, flatten: bool = True) -> NodeSpec:
    """The Foxglove live view as a node of its own (bench_nodes.live_view): best-effort subscriptions of its own,
    so it subscribes to nothing the start gates count and never holds the graph up (docs/live.md)."""
    return NodeSpec("live_view", "live_view", "viewer", parameters={"port": int(port), "host": "127.0.0.1",
                                                                    "flatten": bool(flatten)})


CONSOLE = NodeSpec("bench_console", "console", "console", package="bench_bringup", subscribes=(topics.STATUS,))


def bench_graph(record: bool = True, observers: bool = True, console: bool = True,
                profile: str = "full", live_port: int | None = None,
                daq_parameters: dict | None = None) -> list[NodeSpec]:
    """The nodes of a bench run: physics, the observers, the recorder (``profile``), the live view (on
    ``live_port``) and the console. The live view is the recorder's when it records the block topics (profile
    full: the messages it takes anyway, so the graph delivers nothing more for it), else a node of its own."""
    obs = observer_nodes(daq_parameters) if observers else []
    nodes = physics_nodes() + obs
    hosted = live_port is not None and record and profile == "full"
    if record:
        nodes.append(recorder_node(obs, profile, live_port if hosted else None))
    if live_port is not None and not hosted:
        nodes.append(live_view_node(live_port))
    if console:
        nodes.append(CONSOLE)
    return nodes


def subscriber_counts(nodes: list[NodeSpec]) -> Counter:
    return Counter(t for n in nodes for t in n.subscribes)


def expected_subscribers(node: NodeSpec, nodes: list[NodeSpec]) -> list[str]:
    """'topic=count' for each topic ``node`` publishes (its start gate: parameter expected_subscribers)."""
    counts = subscriber_counts(nodes)
    return [f"{t}={counts[t]}" for t in node.publishes]


def recorded_topics(nodes: list[NodeSpec]) -> list[str]:
    """The recorder's --topics (each once, in spec order)."""
    rec = next((n for n in nodes if n.role == "recorder"), None)
    return list(dict.fromkeys(rec.subscribes)) if rec else []
