"""Test-wide set-up: keep DDS traffic on this machine and away from other runs."""
import os

import pytest

# Loopback-only discovery, and a domain of our own so parallel runs on the machine do not meet.
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("ROS_DOMAIN_ID", str(10 + os.getpid() % 80))
os.environ.setdefault("MPLBACKEND", "Agg")



@pytest.fixture
def node(request):
    """An rclpy node of its own context for one test, named after the test module."""
    import rclpy
    from rclpy.node import Node

    rclpy.init()
    n = Node(request.module.__name__.rpartition(".")[2] + "_node")
    yield n
    n.destroy_node()
    rclpy.shutdown()
