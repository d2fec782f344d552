"""The Fast DDS shared-memory files of a segment or port whose owner is gone are removed (a port's mutex too:
a dead owner can leave it locked, and the next participant on that port would spin for ever); a live or
starting one's stay."""
import fcntl
import os
import time

from bench_bringup.shm_cleanup import remove_dead_segments


def _files(d, base, age_s, lock="_el", sem=False):
    files = [d / base, d / f"{base}{lock}"] + ([d / f"sem.{base}_mutex"] if sem else [])
    for f in files:
        f.write_bytes(b"x")
        os.utime(f, (time.time() - age_s, time.time() - age_s))
    return files


def test_only_the_files_whose_locks_are_all_free_are_removed(tmp_path):
    dead = _files(tmp_path, "fastrtps_00aa11bb22cc33dd", 600)
    dead_port = _files(tmp_path, "fastrtps_port7413", 600, sem=True)
    dead_shared_port = _files(tmp_path, "fastrtps_port7000", 600, lock="_sl", sem=True)
    live = _files(tmp_path, "fastrtps_44ee55ff66aa77bb", 600)
    live_port = _files(tmp_path, "fastrtps_port7415", 600, sem=True)
    starting = _files(tmp_path, "fastrtps_8899aabbccddeeff", 0)
    other = tmp_path / "some_other_file"
    other.write_bytes(b"y")
    fds = [os.open(f[1], os.O_RDONLY) for f in (live, live_port)]   # live owners hold their lock files
    try:
        for fd in fds:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        assert remove_dead_segments(tmp_path) == len(dead + dead_port + dead_shared_port)
    finally:
        for fd in fds:
            os.close(fd)
    assert not any(f.exists() for f in dead + dead_port + dead_shared_port)
    assert all(f.exists() for f in live + live_port + starting) and other.exists()
