"""Removing the Fast DDS shared-memory files of node processes that are gone.

A Fast DDS participant keeps a shared-memory segment ``/dev/shm/fastrtps_<id>`` and a port segment
``fastrtps_port<N>`` (with a named semaphore ``sem.fastrtps_port<N>_mutex``), each beside a lock file
``<name>_el`` that its process holds with ``flock`` while it lives. A clean DDS teardown removes them; the bench's
node processes end without it (bench_nodes.process_end, a Fast DDS teardown deadlock), as a killed process does,
so their files stay behind: about 0.6 MB per participant (measured: 99 segments of 549 408 bytes and 139 port
segments of 52 400 bytes after a day of test runs here, 60 MB of /dev/shm). ``remove_dead_segments`` deletes the
segment files of every participant whose lock file is not locked any more (ports are left alone: several
processes use one). The bench's own processes use no shared memory any more (UDPv4 only:
``bench_wire.qos.bench_environment``); this clears what earlier runs and other ROS programs left. A lock file younger than ``min_age_s`` is left alone (its participant may be starting: it creates the
file, then locks it).
"""
from __future__ import annotations

import fcntl
import os
import time
from pathlib import Path

SHM_DIR = Path("/dev/shm")
PREFIX = "fastrtps_"
LOCK_SUFFIX = "_el"


def _unlocked(lock_file: Path) -> bool:
    """True when no process holds ``lock_file`` (we could take its exclusive flock, and then released it)."""
    try:
        fd = os.open(lock_file, os.O_RDONLY)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        return False
    finally:
        os.close(fd)   # closing releases a lock we took
    return True


def remove_dead_segments(shm_dir: Path = SHM_DIR, min_age_s: float = 5.0) -> int:
    """Delete the shared-memory files of the Fast DDS participants that are gone; the number of files removed."""
    removed = 0
    now = time.time()
    try:
        locks = sorted(shm_dir.glob(f"{PREFIX}*{LOCK_SUFFIX}"))
    except OSError:
        return 0
    for lock in locks:
        if lock.name.startswith(f"{PREFIX}port"):
            continue   # a port is shared by the processes that send to it: its lock file does not say it is dead
        try:
            if now - lock.stat().st_mtime < min_age_s or not _unlocked(lock):
                continue
        except OSError:
            continue
        base = lock.name[: -len(LOCK_SUFFIX)]
        for path in (shm_dir / base, lock):
            try:
                path.unlink()
                removed += 1
            except FileNotFoundError:
                pass
            except OSError:
                break   # not ours to remove (another user's): leave the rest of this participant too
    return removed
