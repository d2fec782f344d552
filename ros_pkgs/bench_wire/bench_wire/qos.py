"""The bench's QoS profiles (docs/interfaces.md), one definition each."""
from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# block topics: nothing lost, a slow reader slows the graph down (keep-all back-pressure)
LOCKSTEP_QOS = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)
# /bench/status: the latest state, also for late joiners
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
# The dyno's /bench/status writer: latched like LATCHED, but with a history of 100. A reliable keep-last-1 writer
# replaces a status that the transport has not delivered yet (a recorder far behind on the block topics fills the
# buffers) with the next one, so the bag lost a state change now and then (a single-process bag once had no
# RUNNING between RAMPING and STOPPED). Readers keep their own depth (LATCHED: the latest one).
STATUS_WRITER_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                               durability=DurabilityPolicy.TRANSIENT_LOCAL)
DIAGNOSTICS_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)

# Fast DDS timing that ROS QoS does not set (participant lease, heartbeat and NACK delays): config/dds_profile.xml
PROFILES_ENV = "FASTRTPS_DEFAULT_PROFILES_FILE"


def dds_profile_path():
    """The bench's Fast DDS XML profile (config/dds_profile.xml)."""
    from sim_core.config import CONFIG_DIR

    return CONFIG_DIR / "dds_profile.xml"


TRANSPORTS_ENV = "FASTDDS_BUILTIN_TRANSPORTS"


def bench_environment(env: dict) -> dict:
    """``env`` with the bench's DDS defaults filled in where the caller has not set them: discovery on this
    host only (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST), the XML profile of dds_profile_path(), and Fast DDS's
    UDPv4 transport only (``FASTDDS_BUILTIN_TRANSPORTS``, no shared memory): a node process ends without the DDS
    teardown (bench_nodes.process_end), and one that ended while a Fast DDS thread held the interprocess mutex of
    a shared-memory port left it locked for good; the next participant to open that port spun in
    ``SharedMemGlobal::open_port_internal`` for ever (a recorder that never came up, seen in a fresh-clone run)."""
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env.setdefault(PROFILES_ENV, str(dds_profile_path()))
    env.setdefault(TRANSPORTS_ENV, "UDPv4")
    return env
