"""The bench_msgs interface set as data: names, definitions, rclpy classes (the rosbags type store of the same
messages, ROS-free: ``bench_bag.typestore``).

Used by the recorder (schemas with their dependencies) and by the tests that check our generated
interfaces against rosbags' independent implementation of CDR and RIHS01 type hashes.
"""
from __future__ import annotations

import importlib
import json
import sys
from pathlib import Path

from sim_core.config import REPO_ROOT

PACKAGE = "bench_msgs"
SOURCE_DIR = REPO_ROOT / "msgs" / PACKAGE


def message_names() -> list[str]:
    """Every message type of the package as 'bench_msgs/msg/Name', sorted."""
    return sorted(f"{PACKAGE}/msg/{p.stem}" for p in (SOURCE_DIR / "msg").glob("*.msg"))


def service_names() -> list[str]:
    return sorted(f"{PACKAGE}/srv/{p.stem}" for p in (SOURCE_DIR / "srv").glob("*.srv"))


def action_names() -> list[str]:
    return sorted(f"{PACKAGE}/action/{p.stem}" for p in (SOURCE_DIR / "action").glob("*.action"))


def definition(name: str) -> str:
    """The .msg text of 'bench_msgs/msg/Name'."""
    pkg, kind, stem = name.split("/")
    if pkg != PACKAGE or kind != "msg":
        raise ValueError(f"type name = {name!r}: not a {PACKAGE} message")
    return (SOURCE_DIR / "msg" / f"{stem}.msg").read_text()


def rclpy_class(name: str, missing_ok: bool = False):
    """The generated Python class of 'pkg/msg/Name' (or srv/action; 'pkg/Name' as field types write it);
    with ``missing_ok``, None when the type is not installed here."""
    parts = name.split("/")
    pkg, kind, stem = (parts[0], "msg", parts[1]) if len(parts) == 2 else parts
    try:
        return getattr(importlib.import_module(f"{pkg}.{kind}"), stem)
    except (ValueError, ImportError, AttributeError):
        if missing_ok:
            return None
        raise


def generated_type_hash(name: str) -> str:
    """RIHS01 hash that rosidl generated for our type (from the installed type description)."""
    pkg, kind, stem = name.split("/")
    share = Path(sys.prefix) / "share" / pkg  # the interface package is installed into the venv prefix
    data = json.loads((share / kind / f"{stem}.json").read_text())
    for entry in data["type_hashes"]:
        if entry["type_name"] == name:
            return entry["hash_string"]
    raise KeyError(name)
