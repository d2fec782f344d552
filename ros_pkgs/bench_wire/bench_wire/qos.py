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
