"""One bench per ROS domain and namespace on this host: ``bench up`` holds its slot for the whole run.

Two benches in one domain and namespace meet: the second one's console sees the first one's /bench/status and
sends its load-ramp goal to the first one's dyno (the action server it finds first), and its own dyno then
waits for that goal until its start timeout (120 s), with every partner reporting the dyno as late. So a
second ``bench up`` with the same (domain, namespace) is refused at once, naming the bench that holds it.

The slot is an exclusive ``fcntl.flock`` on a file in the temporary directory, named after the domain and the
namespace; the kernel drops it when the holder ends, however it ends, so no slot is ever left stale. The file
holds a line about its holder (pid, start, bag) for the refusal message. Discovery is on this host only
(bench_wire.qos.bench_environment), so a bench on another host cannot meet this one unless its discovery range
is widened; this check does not see such a bench.
"""
from __future__ import annotations

import fcntl
import os
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

from sim_core.config import ConfigError


MAX_DOMAIN_ID = 232
"""The largest ROS domain id (Fast DDS's port mapping leaves room for 0..232)."""


class BenchBusy(ConfigError):
    """Another bench runs in this ROS domain and namespace on this host."""


def domain_of(domain: int | None, env=os.environ) -> int:
    """The ROS domain a bench runs in: ``domain`` (--domain) if given, else ROS_DOMAIN_ID (empty or unset: 0)."""
    if domain is not None:
        return int(domain)
    text = env.get("ROS_DOMAIN_ID", "").strip()
    if not text:
        return 0
    if not text.isdigit() or int(text) > MAX_DOMAIN_ID:
        raise ConfigError(f"ROS_DOMAIN_ID = {text!r}: must be a ROS domain id in 0..{MAX_DOMAIN_ID}")
    return int(text)


def slot_path(domain: int, namespace: str, lock_dir: Path | None = None) -> Path:
    ns = namespace.strip("/")
    return Path(lock_dir or tempfile.gettempdir()) / f"vtb-bench-domain{domain}{'-' + ns if ns else ''}.lock"


def _where(domain: int, namespace: str) -> str:
    ns = namespace.strip("/")
    return f"ROS domain {domain}" + (f", namespace /{ns}" if ns else " (no namespace)")


@contextmanager
def bench_slot(domain: int, namespace: str = "", about: str = "", lock_dir: Path | None = None):
    """Hold the (domain, namespace) slot while the block runs; BenchBusy if another process holds it.
    ``about``: what the holder's line says of this run (e.g. its bag)."""
    path = slot_path(domain, namespace, lock_dir)
    f = open(path, "a+")
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        f.seek(0)
        holder = f.read().strip() or "a process that has not said what it runs"
        f.close()
        raise BenchBusy(f"{_where(domain, namespace)} already has a bench running on this host ({holder}): the two "
                        f"would meet (its status, its dyno's load-ramp action). Stop it, or give this one "
                        f"--domain N or --namespace NAME (lock {path})") from None
    try:
        f.truncate(0)
        f.write(f"pid {os.getpid()}, since {time.strftime('%Y-%m-%d %H:%M:%S')}{', ' + about if about else ''}\n")
        f.flush()
        yield path
    finally:
        f.truncate(0)
        f.close()   # closing the file drops the lock
