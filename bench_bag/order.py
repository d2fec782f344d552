"""What makes a bag independent of arrival timing: message stamps and the canonical message order.

No ROS import (used by the recorder, the bag writer and ``bag_recover``).

* Stamp: the types in ``STAMPED`` start with a ``builtin_interfaces/Time`` (``sec`` int32,
  ``nanosec`` uint32), directly or as the ``stamp`` of a ``bench_msgs/BlockHeader``, so the stamp sits
  right after the 4-byte CDR encapsulation header and is read without deserialising (the layout of
  ``bench_wire.header.read_header``'s first two fields).  The table goes by type name, never by looking at the
  bytes; ``std_msgs/Header`` types (``/diagnostics``) are left out on purpose: their stamp is whatever
  clock the publisher used.
* Order: messages sorted by (log time, topic name, cylinder, arrival).  ``cylinder`` is the
  ``uint8 cylinder`` field that follows the stamp in the analyser's types (one message per cylinder and
  stamp on one topic, published in the order the cylinder blocks happened to arrive); 0 for the other
  types.  ``/diagnostics`` carries the reports of every node, several with one stamp: they are ordered by
  their bytes (the status names the node).  Among equal keys the arrival order stays (DDS keeps it per
  publisher).
"""
from __future__ import annotations

import struct
from itertools import groupby

# type name -> byte offset of its ``uint8 cylinder`` field (after the stamp), or None
STAMPED: dict[str, int | None] = {
    "rosgraph_msgs/msg/Clock": None,
    "bench_msgs/msg/AirPathState": None,
    "bench_msgs/msg/AvailabilityCycle": 12,   # Time (8 bytes), then cylinder
    "bench_msgs/msg/AvailabilityRates": 32,   # BlockHeader (28 bytes), then cylinder
    "bench_msgs/msg/BenchStatus": None,
    "bench_msgs/msg/BlockHeader": None,
    "bench_msgs/msg/BrakeState": None,
    "bench_msgs/msg/CycleSummary": None,
    "bench_msgs/msg/CylinderState": None,     # one topic per cylinder
    "bench_msgs/msg/DaqCrankChannels": None,
    "bench_msgs/msg/DaqTimeChannels": None,
    "bench_msgs/msg/PlantAvailabilityCycle": None,
    "bench_msgs/msg/PressureCycle": 12,       # Time (8 bytes), then cylinder
    "bench_msgs/msg/PumpState": None,
    "bench_msgs/msg/ShaftState": None,
    "diagnostic_msgs/msg/DiagnosticArray": None,
}
# types whose messages of one topic and stamp come from several publishers: ordered by their bytes
BYTES_TIE = frozenset({"diagnostic_msgs/msg/DiagnosticArray"})
_STAMP = {True: struct.Struct("<4xiI"), False: struct.Struct(">4xiI")}


def is_stamped(type_name: str) -> bool:
    """True when messages of ``type_name`` start with their own simulation stamp."""
    return type_name in STAMPED


def stamp_ns(data) -> int | None:
    """The leading stamp of a message of a ``STAMPED`` type in nanoseconds (None: too short or negative)."""
    if len(data) < 12:
        return None
    sec, nanosec = _STAMP[data[1] & 1 == 1].unpack_from(data)  # encapsulation: odd = little endian
    return sec * 1_000_000_000 + nanosec if sec >= 0 and nanosec < 1_000_000_000 else None


def tie_key(type_name: str, data) -> int | bytes:
    """The second-level key among messages of one topic with one log time (the cylinder, the bytes, or 0)."""
    if type_name in BYTES_TIE:
        return bytes(data)
    offset = STAMPED.get(type_name)
    return data[offset] if offset is not None and len(data) > offset else 0


def sort_key(log_time_ns: int, topic: str, type_name: str, data) -> tuple:
    """The canonical sort key of one message (arrival breaks the remaining ties)."""
    return log_time_ns, topic, tie_key(type_name, data)


def canonical(messages, type_of: dict[str, str]):
    """Yield ``(topic, data, log_time, publish_time)`` in canonical order from the same tuples given
    in log-time order with ties in arrival order (what an indexed MCAP reader yields for a file written
    in arrival order). Only one log time's messages are held at once."""
    for _, group in groupby(messages, key=lambda m: m[2]):
        yield from sorted(group, key=lambda m: (m[0], tie_key(type_of[m[0]], m[1])))  # stable
