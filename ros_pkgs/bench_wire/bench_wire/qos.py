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


def fast_ack_profile_path(heartbeat_ms: float):
    """dds_profile_path() with the writers' heartbeat period set to ``heartbeat_ms``, written once into the
    temporary directory (named after its content) for a process whose publishers wait for acknowledgements in
    their loop: the player. A reliable reader acknowledges only in answer to a heartbeat, so each such wait takes
    up to a heartbeat period: with the graph's 100 ms a 12-cycle full bag replayed in 5.2 s, with 2 ms in 0.9 s
    (docs/performance.md). The graph keeps 100 ms: its writers would otherwise send a heartbeat every few ms while
    their samples are unacknowledged. Without a writable temporary directory: dds_profile_path() itself."""
    import hashlib
    import os
    import re
    import tempfile
    from pathlib import Path

    text = dds_profile_path().read_text()
    period = f"<heartbeatPeriod><sec>0</sec><nanosec>{int(heartbeat_ms * 1e6)}</nanosec></heartbeatPeriod>"
    text, n = re.subn(r"<heartbeatPeriod>.*?</heartbeatPeriod>", period, text, flags=re.S)
    if n != 1:
        raise ValueError(f"{dds_profile_path()}: {n} heartbeatPeriod elements, expected 1 (the default writer's)")
    path = Path(tempfile.gettempdir()) / f"bench_dds_profile_{hashlib.sha256(text.encode()).hexdigest()[:16]}.xml"
    try:
        if not path.is_file() or path.read_text() != text:
            tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
            tmp.write_text(text)
            tmp.replace(path)
    except OSError:   # no writable temporary directory: the bench's own profile (slower waits, same result)
        return dds_profile_path()
    return path


RANGE_ENV = "ROS_AUTOMATIC_DISCOVERY_RANGE"


def bench_environment(env: dict, profile=None) -> dict:
    """``env`` with the bench's DDS defaults filled in where the caller has not set them: discovery on this
    host only and the XML profile of dds_profile_path() (timing, and UDPv4 on 127.0.0.1 without shared memory).

    rmw_fastrtps's ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST replaces a profile's transports with its own shared
    memory + UDPv4 pair, so the bench's "this host only" is the profile's loopback transport under
    SYSTEM_DEFAULT (rmw then leaves the participant to the profile). No shared memory because a node process
    ends without the DDS teardown (bench_nodes.process_end): one that ended while a Fast DDS thread held the
    interprocess mutex of a shared-memory port left it locked for good, and the next participant to open that
    port spun in ``SharedMemGlobal::open_port_internal`` for ever (a recorder that never came up, seen in a
    fresh-clone run). A caller's own profile file or another discovery range is kept as it is (Fast DDS
    defaults then, shared memory included). Peers with the plain LOCALHOST setting (the ros2 CLI, the tests'
    own process) talk to the bench over loopback UDP. ``profile``: another XML file than dds_profile_path()
    (fast_ack_profile_path() for the player)."""
    if PROFILES_ENV not in env and env.get(RANGE_ENV, "LOCALHOST") in ("LOCALHOST", ""):
        env[RANGE_ENV] = "SYSTEM_DEFAULT"
        env[PROFILES_ENV] = str(profile or dds_profile_path())
    env.setdefault(RANGE_ENV, "LOCALHOST")
    return env
