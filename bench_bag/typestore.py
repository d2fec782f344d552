"""A rosbags type store for ROS 2 Jazzy with the bench_msgs messages registered from their .msg text, and
the units those definitions declare in their comments (``float64[] p_pa  # gas pressure [Pa]``).

ROS-free (no rclpy, no generated classes): what lab-data tools use to decode a bench bag.
"""
from __future__ import annotations

import re
from functools import lru_cache

from sim_core.config import REPO_ROOT

PACKAGE = "bench_msgs"
MSG_DIR = REPO_ROOT / "msgs" / PACKAGE / "msg"
_FIELD = re.compile(r"^\s*([\w/]+)(\[\d*\])?\s+(\w+)\s*(?:#(.*))?$")
_UNIT = re.compile(r"\[([^\[\]]*)\]")


def message_names() -> list[str]:
    return sorted(f"{PACKAGE}/msg/{p.stem}" for p in MSG_DIR.glob("*.msg"))


@lru_cache(maxsize=1)
def typestore():
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for name in message_names():
        types.update(get_types_from_msg((MSG_DIR / f"{name.rsplit('/', 1)[1]}.msg").read_text(), name))
    store.register(types)
    return store


@lru_cache(maxsize=None)
def field_units(msgtype: str) -> dict[str, str]:
    """Field name -> unit text of the last ``[...]`` in its comment (``""`` when none), nested fields as
    ``main.p_pa``; empty for types that are not bench_msgs."""
    pkg, _, stem = msgtype.partition("/msg/")
    path = MSG_DIR / f"{stem}.msg"
    if pkg != PACKAGE or not path.is_file():
        return {}
    out = {}
    for line in path.read_text().splitlines():
        m = _FIELD.match(line)
        if not m:
            continue
        ftype, _, fname, comment = m.groups()
        units = _UNIT.findall(comment or "")
        out[fname] = units[-1].strip() if units and not units[-1].strip().isdigit() else ""
        nested = ftype if "/" in ftype else f"{PACKAGE}/msg/{ftype}"
        for sub, unit in field_units(nested).items() if ftype[0].isupper() or "/" in ftype else ():
            out[f"{fname}.{sub}"] = unit
    return out
