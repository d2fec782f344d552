"""The bench's DDS environment (bench_wire.qos.bench_environment) keeps its processes off Fast DDS shared memory:
a process that ends without the DDS teardown can leave a shared-memory port's mutex locked, and the next
participant on that port hangs for ever (docs/reliability.md). Checked on the files a real participant maps; the
same probe under the plain LOCALHOST setting does map them (the probe can see what it looks for)."""
import ast
import os
import subprocess
import sys

from bench_wire.qos import PROFILES_ENV, RANGE_ENV, bench_environment, dds_profile_path, fast_ack_profile_path

PROBE = """
import rclpy
from std_msgs.msg import String
rclpy.init()
node = rclpy.create_node("shm_probe")
node.create_publisher(String, "/shm_probe", 10)
print(sorted({line.split()[-1] for line in open("/proc/self/maps") if "/dev/shm/fastrtps" in line}))
node.destroy_node()
rclpy.shutdown()
"""


def _mapped_shm(env, before: str = ""):
    out = subprocess.run([sys.executable, "-c", before + PROBE], env=env, capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    return ast.literal_eval(out.stdout.strip().splitlines()[-1])   # the list the probe printed


def _base_env():
    env = {k: v for k, v in os.environ.items() if k not in (PROFILES_ENV, RANGE_ENV)}
    env["ROS_DOMAIN_ID"] = os.environ.get("ROS_DOMAIN_ID", "0")
    return env


def test_the_default_is_this_host_through_the_profile_and_a_callers_choice_is_kept():
    env = bench_environment({})
    assert env == {RANGE_ENV: "SYSTEM_DEFAULT", PROFILES_ENV: str(dds_profile_path())}
    assert bench_environment({RANGE_ENV: "LOCALHOST"}) == env
    assert bench_environment({RANGE_ENV: "SUBNET"}) == {RANGE_ENV: "SUBNET"}
    assert bench_environment({PROFILES_ENV: "/my.xml"}) == {PROFILES_ENV: "/my.xml", RANGE_ENV: "LOCALHOST"}
    assert bench_environment(dict(env)) == env   # a child of a bench process keeps it


def test_a_bench_process_maps_no_shared_memory_while_a_plain_localhost_one_does():
    plain = dict(_base_env(), **{RANGE_ENV: "LOCALHOST"})
    assert any("fastrtps_port" in f for f in _mapped_shm(plain))
    assert _mapped_shm(bench_environment(_base_env())) == []


def test_the_players_profile_is_the_benchs_with_a_2_ms_heartbeat_and_fast_dds_reads_it():
    """bench_nodes.player's profile: the same file but the writers' heartbeat period; a profile Fast DDS could
    not read would leave the process on its defaults, shared memory included, which the probe would see."""
    import re

    path = fast_ack_profile_path(2.0)
    assert fast_ack_profile_path(2.0) == path   # written once, named after its content
    period = re.compile(r"<heartbeatPeriod>.*?</heartbeatPeriod>", re.S)
    ours, theirs = dds_profile_path().read_text(), path.read_text()
    assert period.sub("", ours) == period.sub("", theirs)
    assert period.findall(theirs) == ["<heartbeatPeriod><sec>0</sec><nanosec>2000000</nanosec></heartbeatPeriod>"]
    assert period.findall(ours) != period.findall(theirs)
    assert _mapped_shm(bench_environment(_base_env(), path)) == []


def test_without_a_writable_temporary_directory_the_player_gets_the_benchs_profile(tmp_path, monkeypatch):
    import tempfile

    not_a_dir = tmp_path / "file"
    not_a_dir.write_text("")
    monkeypatch.setattr(tempfile, "gettempdir", lambda: str(not_a_dir))
    assert fast_ack_profile_path(2.0) == dds_profile_path()


def test_a_node_started_by_hand_gets_the_bench_environment():
    """``ros2 run bench_nodes NAME`` and ``python -m bench_nodes NAME`` go through executables.entry: under the
    plain LOCALHOST setting of a user's shell, the process still maps no shared memory."""
    plain = dict(_base_env(), **{RANGE_ENV: "LOCALHOST"})
    assert _mapped_shm(plain, "from bench_nodes.executables import entry\nentry('daq')\n") == []


def test_a_keep_all_writer_waits_for_a_reader_400_samples_behind():
    """The bench's history limits (config/dds_profile.xml: 200 samples per writer and per reader) bound how far
    an observer can fall behind before the graph waits for it: a writer absorbs exactly 400 samples into a
    reader that takes none (Fast DDS defaults: 10 000). Publishing retries for up to 5 s after a refusal, so
    the count does not depend on how fast the reader's acknowledgements come."""
    code = (
        "import subprocess, sys, time\n"
        "import rclpy\n"
        "from rclpy._rclpy_pybind11 import RCLError\n"
        "from std_msgs.msg import Float64MultiArray\n"
        "from bench_wire.qos import LOCKSTEP_QOS\n"
        "reader = sys.argv[1:] == ['reader']\n"
        "rclpy.init()\n"
        "node = rclpy.create_node('history_probe_' + ('reader' if reader else 'writer'))\n"
        "if reader:\n"
        "    node.create_subscription(Float64MultiArray, '/history_probe', lambda m: None, LOCKSTEP_QOS)\n"
        "    time.sleep(300)\n"
        "    sys.exit(0)\n"
        "child = subprocess.Popen([sys.executable, '-c', CODE, 'reader'])\n"
        "pub = node.create_publisher(Float64MultiArray, '/history_probe', LOCKSTEP_QOS)\n"
        "while pub.get_subscription_count() < 1:\n"
        "    time.sleep(0.05)\n"
        "msg, n, refused_since = Float64MultiArray(data=[0.0] * 100), 0, None\n"
        "while n < 20000:\n"
        "    try:\n"
        "        pub.publish(msg)\n"
        "        n, refused_since = n + 1, None\n"
        "    except RCLError:\n"
        "        refused_since = refused_since or time.monotonic()\n"
        "        if time.monotonic() - refused_since > 5.0:\n"
        "            break\n"
        "child.kill()\n"
        "print(n)\n"
    )
    env = bench_environment(_base_env())
    out = subprocess.run([sys.executable, "-c", f"CODE = {code!r}\n" + code], env=env, capture_output=True,
                         text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert int(out.stdout.strip().splitlines()[-1]) == 400
