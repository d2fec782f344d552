<?xml version="1.0"?>
<package format="3">
  <name>bench_bringup</name>
  <version>0.1.0</version>
  <description>Bring-up of the virtual engine test bench: the graph spec, the launcher behind `bench up`, the launch files (launch/) and the node parameters and scenarios (config/).</description>
  <maintainer email="bench@example.com">Virtual test bench engineers</maintainer>
  <license>Apache-2.0</license>

  <!-- sim_core and bench_reports (no ROS) and the pinned Python libraries (requirements.lock: numpy, rosbags, ...) come from
       the repository's own distribution (pyproject.toml at its root), installed into the same Python
       environment; only ROS packages and rosdep keys are listed here. -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>bench_msgs</exec_depend>
  <exec_depend>bench_wire</exec_depend>
  <exec_depend>bench_nodes</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ros2launch</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
