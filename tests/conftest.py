"""Test-wide set-up: keep DDS traffic on this machine and away from other runs."""
import os

# Loopback-only discovery, and a domain of our own so parallel runs on the machine do not meet.
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("ROS_DOMAIN_ID", str(10 + os.getpid() % 80))
os.environ.setdefault("MPLBACKEND", "Agg")
