"""The virtual dyno test on the node graph, the ROS way:

    ros2 launch bench_bringup bench.launch.py scenario:=config/scenarios/load_ramp.yaml
    ros2 launch bench_bringup bench.launch.py scenario:=config/scenarios/steady.yaml set:="speed_rpm=1250 load_pct=50" cycles:=5

Arguments: scenario, set, cycles, record, bag, send_ramp (bench_bringup.launch_description.ARGUMENTS). At launch
the scenario's initial state is solved once (sim_core.run.initial_state.prepare) and written into the run folder;
then every node of the graph spec (bench_bringup.graph, the same spec `bench up` runs) starts with
config/nodes.yaml plus its per-run parameters. The console sends the ramp; the physics nodes end by themselves
after the run's last block, and then the launch shuts the observers and the recorder down (the bag closes).
To change the graph, change the spec, or list your own Nodes here.
"""
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch_ros.actions import Node

from bench_bringup import launcher
from bench_bringup.launch_description import ARGUMENTS, is_true, prepare_run
from sim_core.config import CONFIG_DIR


def bench_nodes(context):
    arg = {name: context.launch_configurations[name] for name in ARGUMENTS}
    plan = prepare_run(arg["scenario"], arg["set"], int(arg["cycles"]), is_true(arg["record"]), arg["bag"])
    actions = []
    physics = {spec.name for spec in plan.nodes if spec.role == "physics"}
    running = set(physics)

    def finished(name):
        running.discard(name)
        if not running:  # the run is over: stop the observers, the live view and the recorder
            return [EmitEvent(event=Shutdown(reason="run complete"))]

    for spec in plan.nodes:
        if spec.role == "console":
            params = {"snapshot": str(plan.snapshot_path), "send_ramp": is_true(arg["send_ramp"])}
        else:
            params = launcher.node_parameters(spec, plan.nodes, plan.snapshot_path, plan.snapshot.run_blocks)
        arguments = launcher.recorder_arguments(plan.nodes, plan.recording) if spec.role == "recorder" else []
        node = Node(package=spec.package, executable=spec.executable, name=spec.name, output="screen",
                    parameters=[str(CONFIG_DIR / "nodes.yaml"), params], arguments=arguments)
        actions.append(node)
        if spec.name in physics:
            actions.append(RegisterEventHandler(OnProcessExit(
                target_action=node, on_exit=lambda event, context, name=spec.name: finished(name))))
    return actions


def generate_launch_description():
    declared = [DeclareLaunchArgument(name, default_value=default, description=text)
                for name, (default, text) in ARGUMENTS.items()]
    return LaunchDescription([*declared, OpaqueFunction(function=bench_nodes)])
