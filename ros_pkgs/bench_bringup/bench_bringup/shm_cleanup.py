"""Removing the Fast DDS shared-memory files of participants that are gone.

A Fast DDS participant with the shared-memory transport keeps a segment ``/dev/shm/fastrtps_<id>`` and listens
on a port segment ``fastrtps_port<N>`` (with a named semaphore ``sem.fastrtps_port<N>_mutex``), each beside a
lock file (``<name>_el``, a port listened to by several processes ``<name>_sl``) that the owner holds with
``flock`` while it lives. A clean DDS teardown removes them; a killed process, or one that ends without the
teardown, leaves them: about 0.6 MB per participant (measured: 99 segments of 549 408 bytes and 139 port
segments of 52 400 bytes after a day of test runs here, 60 MB of /dev/shm). Worse, a port whose mutex a dead
process held stays locked, and the next participant that opens that port (the same domain and participant
index) spins in ``SharedMemGlobal::open_port_internal`` for ever: a recorder and a cylinder that never came up
in fresh-clone runs. ``remove_dead_segments`` deletes the files of every segment and port whose lock files are
all free; senders that still map a removed port keep their mapping, and the next listener creates a new one.
The bench's own processes use no shared memory (bench_wire.qos.bench_environment); this clears what killed
runs, the tests' own processes and other ROS programs left. A lock file younger than ``min_age_s`` is left
alone (its participant may be starting: it creates the file, then locks it).
"""
from __future__ import annotations

import fcntl
import os
import time
from pathlib import Path

SHM_DIR = Path("/dev/shm")
PREFIX = "fastrtps_"
LOCK_SUFFIXES = ("_el", "_sl")   # exclusive / shared listener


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


def _dead_bases(shm_dir: Path, min_age_s: float) -> list[str]:
    """The segment and port names whose lock files (``_el``, ``_sl``) are all free and old enough."""
    now = time.time()
    locks: dict[str, list[Path]] = {}
    for suffix in LOCK_SUFFIXES:
        for lock in shm_dir.glob(f"{PREFIX}*{suffix}"):
            locks.setdefault(lock.name[: -len(suffix)], []).append(lock)
    dead = []
    for base, files in sorted(locks.items()):
        try:
            if all(now - f.stat().st_mtime >= min_age_s and _unlocked(f) for f in files):
                dead.append(base)
        except OSError:
            continue
    return dead


def remove_dead_segments(shm_dir: Path = SHM_DIR, min_age_s: float = 5.0) -> int:
    """Delete the shared-memory files of the Fast DDS segments and ports that are gone; the number removed."""
    removed = 0
    try:
        dead = _dead_bases(shm_dir, min_age_s)
    except OSError:
        return 0
    for base in dead:
        for path in (shm_dir / base, shm_dir / f"sem.{base}_mutex",
                     *(shm_dir / f"{base}{suffix}" for suffix in LOCK_SUFFIXES)):
            try:
                path.unlink()
                removed += 1
            except FileNotFoundError:
                pass
            except OSError:
                break   # not ours to remove (another user's): leave the rest of it too
    return removed
