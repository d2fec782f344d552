<?xml version="1.0"?>
<package format="3">
  <name>bench_nodes</name>
  <version>0.1.0</version>
  <description>The nodes of the virtual engine test bench: lock-step physics nodes (dyno, fuel_pump, turbocharger, cylinder), the second-law analyser, the DAQ, the bag recorder and player. Executables: bench_nodes/executables.py.</description>
  <maintainer email="bench@example.com">Virtual test bench engineers</maintainer>
  <license>Apache-2.0</license>

  <!-- sim_core and bench_bag (no ROS) and the pinned Python libraries (requirements.lock: numpy, rosbags, ...) come from
       the repository's own distribution (pyproject.toml at its root), installed into the same Python
       environment; only ROS packages and rosdep keys are listed here. -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>bench_msgs</exec_depend>
  <exec_depend>bench_wire</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
