"""Test-wide set-up: keep DDS traffic on this machine, and give each test module a ROS domain of its own.

Domains: every test module gets a ``ROS_DOMAIN_ID`` that no other test module of this run and no other
concurrent run of this suite on the machine holds at the same time. A domain is held by an exclusive
``fcntl.flock`` on ``/tmp/vtb-ros-domain-<id>.lock`` (the kernel drops it when the process dies, so a
killed run leaves nothing stale), and a run does not take a domain again until it has used every other one
(so a straggler process of an earlier module never meets a later module). A ``ROS_DOMAIN_ID`` preset in the
shell is not inherited: it is replaced for the module and restored afterwards.

The pool, ``DOMAIN_POOL``: 90-100 and 215-230. Fast DDS (the RTPS port mapping) puts domain d on UDP ports
7400 + 250 d + {0, 1, 10, 11} + 2 p for participant p, so d <= 232 keeps every port below 65536 with up to
~60 participants for d <= 230 (a bench graph has ~15). Linux hands out ephemeral ports from 32768-60999
(``/proc/sys/net/ipv4/ip_local_port_range``), which d = 101-214 reach (with 60 participants); for the pool no
ephemeral socket can take a discovery port. Other users of this machine run on 10-89 (the old
``10 + pid % 80`` of this file) and on fixed ids 61-79, so the pool stays clear of them too.
"""
import fcntl
import os

import pytest

DOMAIN_POOL = tuple(range(90, 101)) + tuple(range(215, 231))
LOCK_DIR = "/tmp"

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"   # never beyond this host, whatever the shell says
os.environ.setdefault("MPLBACKEND", "Agg")

_used_this_run: list[int] = []


def _port_base(domain: int) -> int:
    return 7400 + 250 * domain


def acquire_domain(pool=DOMAIN_POOL, used=_used_this_run):
    """(domain id, open lock file) of a domain no other holder has; prefers ids this run has not used yet."""
    order = [d for d in pool if d not in used] + [d for d in used if d in pool]
    for domain in order:
        f = open(os.path.join(LOCK_DIR, f"vtb-ros-domain-{domain}.lock"), "a+")
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            f.close()
            continue
        if domain in used:
            used.remove(domain)
        used.append(domain)
        f.seek(0)
        f.truncate()
        f.write(f"{os.getpid()}\n")
        f.flush()
        return domain, f
    raise RuntimeError(f"every ROS domain of the test pool {pool[0]}..{pool[-1]} is held by another run")


@pytest.fixture(scope="module", autouse=True)
def ros_domain():
    """This module's ROS domain (an int), set in ROS_DOMAIN_ID for the module's tests and child processes."""
    domain, lock = acquire_domain()
    before = os.environ.get("ROS_DOMAIN_ID")
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    try:
        yield domain
    finally:
        if before is None:
            os.environ.pop("ROS_DOMAIN_ID", None)
        else:
            os.environ["ROS_DOMAIN_ID"] = before
        fcntl.flock(lock, fcntl.LOCK_UN)
        lock.close()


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
