"""The launch file starts the same graph as `bench up`: ros2 launch bench_bringup bench.launch.py.

``launch`` and ``launch_ros`` are not on PyPI; on a full ROS install (or with them built from source into
the venv, docs/architecture.md) this test runs the launch file through launch's LaunchService."""
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

pytest.importorskip("launch", reason="launch is not installed (not on PyPI): see docs/architecture.md, ros2 launch")
pytest.importorskip("launch_ros", reason="launch_ros is not installed (not on PyPI): see docs/architecture.md")

pytestmark = pytest.mark.ros
ROOT = Path(__file__).resolve().parents[2]
LAUNCH_FILE = ROOT / "ros_pkgs" / "bench_bringup" / "launch" / "bench.launch.py"

RUN = """
import sys
from launch import LaunchService
from launch.actions import IncludeLaunchDescription
from launch.launch_description_sources import PythonLaunchDescriptionSource
service = LaunchService(argv=[])
args = dict(a.split(":=", 1) for a in sys.argv[2:])
service.include_launch_description(IncludeLaunchDescription(PythonLaunchDescriptionSource(sys.argv[1]),
                                                            launch_arguments=args.items()))
sys.exit(service.run())
"""


def test_the_launch_file_runs_the_graph_and_records_the_bag(tmp_path):
    from bench_bringup.report import read_topics
    from bench_wire import topics

    bag = tmp_path / "launch_bag"
    proc = subprocess.run([sys.executable, "-c", RUN, str(LAUNCH_FILE), "cycles:=2", f"bag:={bag}",
                           "set:=transient_cycles=3"], cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-4000:]
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    counts = {t["topic_metadata"]["name"]: t["message_count"] for t in meta["topics_with_message_count"]}
    assert counts[topics.SHAFT] == 2 * 72 + 1 and counts[topics.CYLINDERS[0]] == 2 * 72 + 1
    assert counts[topics.DAQ_CYCLE] == 2
    statuses = read_topics(bag, [topics.STATUS])[topics.STATUS]
    assert statuses[-1].state == "STOPPED" and {s.scenario for s in statuses} == {"load_ramp"}
