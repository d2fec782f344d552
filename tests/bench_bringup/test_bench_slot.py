"""One bench per ROS domain and namespace on a host (bench_bringup.bench_slot): a second `bench up` in the same
domain and namespace is refused at once, naming the bench that holds the slot; a slot is free again as soon as
its holder ends, however it ends. No DDS: the refusal comes before the graph."""
import os
import subprocess
import sys
import time

import pytest
from bench_up import ROOT, SCENARIO

from bench_bringup.bench_slot import BenchBusy, bench_slot, domain_of, slot_path
from sim_core.config import ConfigError

HOLDER = r"""
import sys, time
from pathlib import Path
from bench_bringup.bench_slot import bench_slot
with bench_slot(int(sys.argv[1]), sys.argv[2], "the holder of the test", Path(sys.argv[3])):
    print("holding", flush=True)
    time.sleep(600)
"""


def _hold(domain: int, namespace: str, lock_dir) -> subprocess.Popen:
    proc = subprocess.Popen([sys.executable, "-c", HOLDER, str(domain), namespace, str(lock_dir)], cwd=ROOT,
                            stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "holding"
    return proc


def test_a_held_slot_is_refused_naming_its_holder_and_free_once_the_holder_is_killed(tmp_path):
    holder = _hold(41, "", tmp_path)
    try:
        with pytest.raises(BenchBusy) as info:
            with bench_slot(41, "", lock_dir=tmp_path):
                pass
        text = str(info.value)
        assert f"pid {holder.pid}" in text and "the holder of the test" in text, text
        assert "ROS domain 41" in text and "--domain" in text and "--namespace" in text, text
        # another namespace or another domain is another slot
        with bench_slot(41, "second", lock_dir=tmp_path), bench_slot(42, "", lock_dir=tmp_path):
            pass
    finally:
        holder.kill()
        holder.wait()
    with bench_slot(41, "", lock_dir=tmp_path) as path:   # SIGKILL left nothing stale
        assert path == slot_path(41, "", tmp_path)


def test_a_slot_is_held_only_while_its_block_runs(tmp_path):
    with bench_slot(7, "a", lock_dir=tmp_path):
        with pytest.raises(BenchBusy):
            with bench_slot(7, "/a/", lock_dir=tmp_path):   # the same namespace, spelled with slashes
                pass
    with bench_slot(7, "a", lock_dir=tmp_path):
        pass


def test_the_domain_is_the_option_else_ros_domain_id_else_zero():
    assert domain_of(5, {"ROS_DOMAIN_ID": "9"}) == 5
    assert domain_of(None, {"ROS_DOMAIN_ID": "9"}) == 9
    assert domain_of(None, {"ROS_DOMAIN_ID": ""}) == 0
    assert domain_of(None, {}) == 0
    with pytest.raises(ConfigError, match="ROS_DOMAIN_ID = 'x1'"):
        domain_of(None, {"ROS_DOMAIN_ID": "x1"})


def test_bench_up_in_a_held_domain_is_refused_before_its_warm_up(tmp_path):
    """`bench up` with the domain a running bench holds (here a holder of its slot) exits with 2 at once and says
    who holds it; the slot's file lives in the temporary directory, here the test's own (TMPDIR)."""
    env = dict(os.environ, TMPDIR=str(tmp_path))
    holder = _hold(domain_of(None), "", tmp_path)
    try:
        t0 = time.monotonic()
        proc = subprocess.run([sys.executable, "-m", "bench", "up", SCENARIO, "--cycles", "1", "--no-record"],
                              cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
        assert proc.returncode == 2, proc.stderr[-2000:]
        assert "already has a bench running" in proc.stderr and f"pid {holder.pid}" in proc.stderr, proc.stderr
        assert "warm-up cycle" not in proc.stderr, "refused only after the warm-up"
        print(f"refused after {time.monotonic() - t0:.1f} s")
    finally:
        holder.kill()
        holder.wait()
