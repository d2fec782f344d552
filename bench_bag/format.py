"""Facts of the rosbag2 (Jazzy) MCAP bag layout, as plain Python: no ROS import.

What rosbag2 writes, and therefore what we write so that ``ros2 bag info/play`` reads our bags
(checked against the ros2/rosbag2 jazzy sources: rosbag2_storage_mcap/src/mcap_storage.cpp,
rosbag2_storage/{yaml.hpp,qos.cpp}, rosbag2_cpp/.../sequential_writer.cpp and
local_message_definition_source.cpp):

* a bag is a folder ``NAME/`` holding ``NAME_0.mcap`` and ``metadata.yaml``;
* the MCAP header profile is ``ros2``; messages are ``cdr``; one schema per type, named
  ``pkg/msg/Name``, encoding ``ros2msg``, data = the .msg text followed, for every dependency (depth
  first, each once, sorted per level), by ``"\\n" + "=" * 80 + "\\nMSG: pkg/Name\\n" + its text``;
* channel metadata ``offered_qos_profiles`` (a YAML list of QoS maps, version-9 style with policy
  names as strings) and ``topic_type_hash`` (``RIHS01_<hex>``);
* MCAP metadata records named ``rosbag2`` with one key ``serialized_metadata`` (the bag info
  YAML, without the ``rosbag2_bagfile_information`` wrapper); readers take the last one;
* ``metadata.yaml`` = ``{rosbag2_bagfile_information: <bag info>}``, version 9.
"""
from __future__ import annotations

import json
import os
import re
import sys
from pathlib import Path

import yaml

METADATA_VERSION = 9
PROFILE = "ros2"
MESSAGE_ENCODING = "cdr"
SCHEMA_ENCODING = "ros2msg"
STORAGE_ID = "mcap"
ROS_DISTRO = "jazzy"
ROSBAG2_METADATA_NAME = "rosbag2"
DELIMITER = "=" * 80 + "\n"
INFINITE_NS = 9223372036854775807  # RMW_DURATION_INFINITE: {sec: 9223372036, nsec: 854775807}

_PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
               "int32", "uint32", "int64", "uint64", "string"}
# The first token of each line (the field type), as rosbag2's definition source finds dependencies.
_FIELD_TYPE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+")
_TYPE_NAME = re.compile(r"^([a-zA-Z0-9_]+)/(?:msg/)?([a-zA-Z0-9_]+)$")


def mcap_file_name(bag_dir: Path | str) -> str:
    """``NAME_0.mcap`` for the bag folder ``.../NAME`` (rosbag2's first storage file)."""
    return f"{Path(bag_dir).resolve().name}_0.mcap"


def ament_prefixes() -> list[Path]:
    """Install prefixes searched for interface files: ``AMENT_PREFIX_PATH``, then this venv."""
    found = [Path(p) for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    return found + [Path(sys.prefix)]


def _share_file(pkg: str, stem: str, ext: str) -> Path:
    for prefix in ament_prefixes():
        path = prefix / "share" / pkg / "msg" / f"{stem}{ext}"
        if path.is_file():
            return path
    raise FileNotFoundError(f"no installed msg/{stem}{ext} for package {pkg!r}")


def _split(type_name: str) -> tuple[str, str]:
    match = _TYPE_NAME.match(type_name)
    if not match:
        raise ValueError(f"type name = {type_name!r}: expected pkg/msg/Name")
    return match.group(1), match.group(2)


def msg_text(type_name: str) -> str:
    """The installed ``.msg`` text of ``pkg/msg/Name`` (or ``pkg/Name``)."""
    pkg, stem = _split(type_name)
    return _share_file(pkg, stem, ".msg").read_text()


def dependencies(text: str, package: str) -> list[str]:
    """Non-primitive field types of a .msg text as ``pkg/Name``, sorted (rosbag2's rule)."""
    deps = set()
    for match in _FIELD_TYPE.finditer(text):
        kind = match.group(1)
        if kind in _PRIMITIVES:
            continue
        deps.add(kind if "/" in kind else f"{package}/{kind}")
    return sorted(deps)


def full_definition(type_name: str, text_of=msg_text) -> str:
    """The ``ros2msg`` schema text rosbag2 stores for a message type: the type's .msg text and,
    depth first, each dependency once behind a ``====...`` / ``MSG: pkg/Name`` delimiter."""
    seen: set[str] = set()

    def expand(name: str) -> str:
        out = text_of(name)
        for dep in dependencies(out, _split(name)[0]):
            if dep not in seen:
                seen.add(dep)
                out += "\n" + DELIMITER + f"MSG: {dep}\n" + expand(dep)
        return out

    return expand(type_name)


def installed_type_hash(type_name: str) -> str:
    """The RIHS01 hash rosidl generated for an installed type ('' when unknown)."""
    pkg, stem = _split(type_name)
    try:
        data = json.loads(_share_file(pkg, stem, ".json").read_text())
    except FileNotFoundError:
        return ""
    full = f"{pkg}/msg/{stem}"
    return next((e["hash_string"] for e in data.get("type_hashes", []) if e["type_name"] == full), "")


# ---- QoS -----------------------------------------------------------------------------------------

def _duration(ns: int) -> dict:
    ns = INFINITE_NS if ns is None or ns >= INFINITE_NS else int(ns)
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def qos_dict(history: str = "keep_last", depth: int = 10, reliability: str = "reliable",
             durability: str = "volatile", deadline_ns: int = 0, lifespan_ns: int = 0,
             liveliness: str = "automatic", liveliness_lease_ns: int = 0,
             avoid_ros_namespace_conventions: bool = False) -> dict:
    """One offered QoS profile in rosbag2's version-9 form (policy names as rmw strings:
    keep_last/keep_all/unknown, reliable/best_effort, volatile/transient_local, automatic/...;
    durations as {sec, nsec}; 0 = unspecified, >= 2**63-1 = infinite)."""
    return {"history": history, "depth": int(depth), "reliability": reliability,
            "durability": durability, "deadline": _duration(deadline_ns),
            "lifespan": _duration(lifespan_ns), "liveliness": liveliness,
            "liveliness_lease_duration": _duration(liveliness_lease_ns),
            "avoid_ros_namespace_conventions": bool(avoid_ros_namespace_conventions)}


def duration_ns(d: dict) -> int:
    """Nanoseconds of a {sec, nsec} QoS duration (INFINITE_NS for rmw's infinite)."""
    ns = int(d.get("sec", 0)) * 1_000_000_000 + int(d.get("nsec", 0))
    return min(ns, INFINITE_NS)


def dump_yaml(data) -> str:
    """Block-style YAML, keys in insertion order (stable bytes for the same data)."""
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=False, allow_unicode=True, width=1 << 20)


def qos_yaml(profiles: list[dict]) -> str:
    """The channel-metadata string ``offered_qos_profiles``: a YAML list of QoS maps."""
    return dump_yaml(list(profiles)) if profiles else ""


def parse_qos_yaml(text: str) -> list[dict]:
    return list(yaml.safe_load(text) or []) if text else []


# ---- bag info (metadata.yaml and the "rosbag2" metadata record) ----------------------------------

def bag_info(file_name: str, topics: list[dict], custom_data: dict[str, str],
             ros_distro: str = ROS_DISTRO) -> dict:
    """rosbag2's BagMetadata (version 9) for one storage file.

    ``topics``: dicts with name, type, offered_qos_profiles (list), type_description_hash,
    message_count, start_ns, end_ns (log times; None when the topic has no message); listed sorted by
    name, so that the order in which topics were discovered does not show."""
    topics = sorted(topics, key=lambda t: t["name"])
    starts = [t["start_ns"] for t in topics if t["message_count"]]
    ends = [t["end_ns"] for t in topics if t["message_count"]]
    start = min(starts) if starts else 0
    duration = (max(ends) - start) if ends else 0
    count = sum(t["message_count"] for t in topics)
    return {
        "version": METADATA_VERSION,
        "storage_identifier": STORAGE_ID,
        "duration": {"nanoseconds": duration},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": count,
        "topics_with_message_count": [
            {"topic_metadata": {"name": t["name"], "type": t["type"],
                                "serialization_format": MESSAGE_ENCODING,
                                "offered_qos_profiles": list(t["offered_qos_profiles"]),
                                "type_description_hash": t["type_description_hash"]},
             "message_count": t["message_count"]} for t in topics],
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [file_name],
        "files": [{"path": file_name, "starting_time": {"nanoseconds_since_epoch": start},
                   "duration": {"nanoseconds": duration}, "message_count": count}],
        "custom_data": {str(k): str(v) for k, v in custom_data.items()} or None,
        "ros_distro": ros_distro,
    }


def metadata_yaml(info: dict) -> str:
    """The text of ``metadata.yaml``."""
    return dump_yaml({"rosbag2_bagfile_information": info})
