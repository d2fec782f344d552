"""Fixtures of the ROS tests."""
import pytest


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
