"""The Fast DDS shared-memory files of a participant that is gone are removed; a live or starting one's stay, and
so do ports (shared by several processes)."""
import fcntl
import os
import time

from bench_bringup.shm_cleanup import remove_dead_segments


def _participant(d, base, age_s, sem=False):
    files = [d / base, d / f"{base}_el"] + ([d / f"sem.{base}_mutex"] if sem else [])
    for f in files:
        f.write_bytes(b"x")
        os.utime(f, (time.time() - age_s, time.time() - age_s))
    return files


def test_only_the_files_of_participants_whose_lock_is_free_are_removed(tmp_path):
    dead = _participant(tmp_path, "fastrtps_00aa11bb22cc33dd", 600)
    dead_port = _participant(tmp_path, "fastrtps_port7413", 600, sem=True)
    live = _participant(tmp_path, "fastrtps_44ee55ff66aa77bb", 600)
    starting = _participant(tmp_path, "fastrtps_8899aabbccddeeff", 0)
    other = tmp_path / "some_other_file"
    other.write_bytes(b"y")
    fd = os.open(live[1], os.O_RDONLY)   # a live participant holds its lock file
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        assert remove_dead_segments(tmp_path) == 2
    finally:
        os.close(fd)
    assert not any(f.exists() for f in dead)
    assert all(f.exists() for f in live + starting + dead_port) and other.exists()
