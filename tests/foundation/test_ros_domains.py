"""The per-module ROS domain of tests/conftest.py: exclusive across processes, inside Fast DDS's port range,
outside the ephemeral ports and the domains other runs on this machine use, never a preset one."""
import os
import subprocess
import sys
import importlib.util
import textwrap
from pathlib import Path

# tests/conftest.py itself (a bare `import conftest` finds whichever conftest.py pytest put on sys.path first)
_spec = importlib.util.spec_from_file_location("tests_conftest", Path(__file__).resolve().parents[1] / "conftest.py")
conftest = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(conftest)
import pytest

TESTS = Path(__file__).resolve().parents[1]


def test_the_module_runs_in_its_own_domain_and_only_on_this_host(ros_domain):
    assert os.environ["ROS_DOMAIN_ID"] == str(ros_domain)
    assert ros_domain in conftest.DOMAIN_POOL
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"


def test_pool_ports_fit_and_avoid_the_ephemeral_range_and_other_users():
    lo, hi = (int(x) for x in Path("/proc/sys/net/ipv4/ip_local_port_range").read_text().split())
    for d in conftest.DOMAIN_POOL:
        assert 0 <= d <= 232
        first, last = conftest._port_base(d), conftest._port_base(d) + 11 + 2 * 60   # 60 participants
        assert last < 65536
        assert last < lo or first > hi, (d, first, last, lo, hi)
        assert not 10 <= d <= 89          # 10 + pid % 80 of the old conftest, and fixed ids 61-79
    assert len(conftest.DOMAIN_POOL) >= 20


def test_a_domain_held_by_another_process_is_not_handed_out(tmp_path):
    """A child process takes the first free domain of a private pool and holds it; we must get another, and
    the one it held once it has exited (the kernel drops the lock with the process)."""
    pool = (301, 302, 303)   # private ids: lock files only, no DDS traffic
    child = subprocess.Popen([sys.executable, "-c", textwrap.dedent(f"""
        import sys; sys.path.insert(0, {str(TESTS)!r})
        import conftest
        d, f = conftest.acquire_domain(pool={pool!r}, used=[])
        print(d, flush=True)
        sys.stdin.read()
        """)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        held = int(child.stdout.readline())
        used: list[int] = []
        mine, lock = conftest.acquire_domain(pool=pool, used=used)
        assert mine != held
        second, lock2 = conftest.acquire_domain(pool=pool, used=used)     # this run's next: not reused
        assert second not in (held, mine)
        with pytest.raises(RuntimeError, match="held by another run"):
            conftest.acquire_domain(pool=pool, used=used)
    finally:
        child.stdin.close()
        child.wait(timeout=60)
    again, lock3 = conftest.acquire_domain(pool=pool, used=used)
    assert again == held
    for f in (lock, lock2, lock3):
        f.close()


def test_a_preset_domain_is_not_inherited():
    """ROS_DOMAIN_ID=0 in the shell: the conftest's fixture still hands the module a pool domain."""
    env = dict(os.environ, ROS_DOMAIN_ID="0")
    out = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                          str(Path(__file__)) + "::test_the_module_runs_in_its_own_domain_and_only_on_this_host"],
                         env=env, capture_output=True, text=True, timeout=300, cwd=TESTS.parent)
    assert out.returncode == 0, out.stdout[-2000:]
