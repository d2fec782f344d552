"""The set-up promise: after one `make test` or `make demo`, nothing in the set-up is out of date."""
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.skipif(shutil.which("make") is None, reason="make is not installed")
def test_setup_is_up_to_date_after_bootstrap():
    # `make -q` exits 0 only when every set-up target is current, i.e. a second run does no set-up work.
    proc = subprocess.run(["make", "-q", "setup"], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, "make setup would redo work:\n" + subprocess.run(
        ["make", "-n", "setup"], cwd=ROOT, capture_output=True, text=True).stdout


def test_interface_package_imports_from_the_venv_without_environment():
    env = {"PATH": "/usr/bin:/bin"}
    proc = subprocess.run([str(ROOT / ".venv" / "bin" / "python"), "-c",
                           "import bench_msgs.msg, rclpy; print(bench_msgs.msg.CylinderState.__name__)"],
                          env=env, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "CylinderState"
