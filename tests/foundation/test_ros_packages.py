"""The ROS packages of ros_pkgs/ are real ament_python packages (package.xml, setup.py, setup.cfg, marker), the
make set-up registers them in the venv's ament index, and setup.bash gives upstream tools what they need."""
import ast
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from bench_nodes.executables import EXECUTABLES

ROOT = Path(__file__).resolve().parents[2]
VENV = ROOT / ".venv"
PACKAGES = ("bench_wire", "bench_nodes", "bench_bringup")


def _imported_top_names(folder: Path) -> set[str]:
    names = set()
    for f in folder.rglob("*.py"):
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.Import):
                names |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names.add(node.module.split(".")[0])
    return names


def _venv_ament_packages() -> set[str]:
    return {p.name for p in (VENV / "share/ament_index/resource_index/packages").iterdir()}


@pytest.mark.parametrize("pkg", PACKAGES)
def test_package_xml_is_format_3_ament_python_and_depends_on_every_ros_package_it_imports(pkg):
    root = ET.parse(ROOT / "ros_pkgs" / pkg / "package.xml").getroot()
    assert root.tag == "package" and root.get("format") == "3"
    assert root.findtext("name") == pkg
    assert root.findtext("export/build_type") == "ament_python"
    for tag in ("version", "description", "license"):
        assert (root.findtext(tag) or "").strip(), tag
    assert root.find("maintainer").get("email")
    depends = {e.text for e in root if e.tag in ("exec_depend", "depend")}
    # every import that is a ROS package (in the venv's ament index, or one of ours) must be an exec_depend
    ros = (_venv_ament_packages() | set(PACKAGES)) - {pkg}
    imported = _imported_top_names(ROOT / "ros_pkgs" / pkg) & ros
    assert imported, pkg
    assert imported <= depends, sorted(imported - depends)


@pytest.mark.parametrize("pkg", PACKAGES)
def test_setup_cfg_puts_the_scripts_in_lib_of_the_package(pkg):
    text = (ROOT / "ros_pkgs" / pkg / "setup.cfg").read_text()
    assert re.search(rf"\[develop\]\s*script_dir\s*=\s*\$base/lib/{pkg}\b", text)
    assert re.search(rf"\[install\]\s*install_scripts\s*=\s*\$base/lib/{pkg}\b", text)
    assert (ROOT / "ros_pkgs" / pkg / "resource" / pkg).is_file()


def test_setup_py_installs_the_ament_layout_like_a_colcon_build(tmp_path):
    # what colcon's ament_python build runs in each package folder, into a throw-away prefix
    prefix = tmp_path / "install"
    for pkg in PACKAGES:
        work = tmp_path / pkg
        work.mkdir()
        proc = subprocess.run([sys.executable, "setup.py", "-q", "egg_info", "--egg-base", str(work),
                               "build", "--build-base", str(work / "build"), "install", "--prefix", str(prefix),
                               "--record", str(work / "install.log"), "--single-version-externally-managed"],
                              cwd=ROOT / "ros_pkgs" / pkg, capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        assert (prefix / "share/ament_index/resource_index/packages" / pkg).is_file()
        assert (prefix / "share" / pkg / "package.xml").read_bytes() == (ROOT / "ros_pkgs" / pkg / "package.xml").read_bytes()
    site = next(prefix.glob("lib/python3*/site-packages"))
    for pkg in PACKAGES:
        assert (site / pkg / "__init__.py").is_file(), pkg
    exes = {p.name for p in (prefix / "lib/bench_nodes").iterdir()}
    assert exes == set(EXECUTABLES)
    assert all(os.access(prefix / "lib/bench_nodes" / name, os.X_OK) for name in exes)
    entry_points = next(site.glob("bench_nodes-*.egg-info")).joinpath("entry_points.txt").read_text()
    for name, target in EXECUTABLES.items():
        assert re.search(rf"^{name} = {re.escape(target)}$", entry_points, re.M), name
    share = prefix / "share/bench_bringup"
    launch_src = {p.name for p in (ROOT / "ros_pkgs/bench_bringup/launch").glob("*.launch.*")}
    if launch_src:
        assert {p.name for p in (share / "launch").iterdir()} == launch_src
    assert (share / "config/nodes.yaml").read_bytes() == (ROOT / "config/nodes.yaml").read_bytes()
    assert {p.name for p in (share / "config/scenarios").iterdir()} == {
        p.name for p in (ROOT / "config/scenarios").glob("*.yaml")}
    # nothing of the build was left in the source tree
    assert not list((ROOT / "ros_pkgs").glob("*/build")) and not list((ROOT / "ros_pkgs").glob("*/*.egg-info"))


def test_the_venv_ament_index_holds_the_three_packages_and_the_executables():
    code = ("import json, os\n"
            "from ament_index_python.packages import get_package_prefix, get_package_share_directory\n"
            "out = {}\n"
            "for p in ('bench_wire', 'bench_nodes', 'bench_bringup'):\n"
            "    out[p] = [get_package_prefix(p), get_package_share_directory(p)]\n"
            "lib = os.path.join(get_package_prefix('bench_nodes'), 'lib', 'bench_nodes')\n"
            "out['exes'] = sorted(f for f in os.listdir(lib) if os.access(os.path.join(lib, f), os.X_OK))\n"
            "print(json.dumps(out))\n")
    env = {"PATH": "/usr/bin:/bin", "AMENT_PREFIX_PATH": str(VENV)}
    proc = subprocess.run([str(VENV / "bin/python"), "-c", code], env=env, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    import json

    out = json.loads(proc.stdout)
    for pkg in PACKAGES:
        prefix, share = out[pkg]
        assert Path(prefix) == VENV
        assert (Path(share) / "package.xml").resolve() == (ROOT / "ros_pkgs" / pkg / "package.xml")
    assert out["exes"] == sorted(EXECUTABLES)
    for name in EXECUTABLES:
        first = (VENV / "lib/bench_nodes" / name).read_text().splitlines()[0]
        assert first == f"#!{VENV / 'bin/python'}", name
    launch = VENV / "share/bench_bringup/launch"
    assert launch.is_dir() and not launch.is_symlink()  # ros2 launch does not search symlinked folders
    assert {p.name for p in launch.iterdir()} == {
        p.name for p in (ROOT / "ros_pkgs/bench_bringup/launch").iterdir() if p.is_file() and not p.name.startswith(".")}
    assert (VENV / "share/bench_bringup/config/nodes.yaml").resolve() == ROOT / "config/nodes.yaml"


def test_register_ament_is_idempotent_and_removes_what_left_the_table(tmp_path):
    prefix = tmp_path / "prefix"
    (prefix / "bin").mkdir(parents=True)
    script = [sys.executable, str(ROOT / "scripts/register_ament.py"), "--prefix", str(prefix)]

    def run():
        proc = subprocess.run(script, capture_output=True, text=True, timeout=60)
        assert proc.returncode == 0, proc.stderr
        return proc.stdout

    assert "(0 changes)" not in run()  # "(20 changes)" holds "0 changes"
    stale = prefix / "lib/bench_nodes/old_tool"
    stale.write_text((prefix / "lib/bench_nodes/dyno").read_text().replace("'dyno'", "'old_tool'"))
    mine = prefix / "lib/bench_nodes/not_ours"
    mine.write_text("#!/bin/sh\n")
    assert "(0 changes)" not in run()
    assert not stale.exists() and mine.exists()  # only what the script wrote is removed
    assert "(0 changes)" in run()
    assert {p.name for p in (prefix / "lib/bench_nodes").iterdir()} == set(EXECUTABLES) | {"not_ours"}


def test_an_executable_of_the_index_runs_the_node_and_refuses_bad_parameters(tmp_path):
    # started the way `ros2 run bench_nodes cylinder` starts it: the file in lib/bench_nodes, by its shebang
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    missing = tmp_path / "no_snapshot.pkl"
    proc = subprocess.run([str(VENV / "lib/bench_nodes/cylinder"), "--ros-args", "-p", f"snapshot:={missing}",
                           "-p", "index:=3"], env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert str(missing) in proc.stderr


def _bash(script: str, **extra) -> subprocess.CompletedProcess:
    env = {"PATH": "/usr/bin:/bin", "HOME": str(Path.home()), **extra}
    return subprocess.run(["bash", "-c", script], env=env, cwd="/", capture_output=True, text=True, timeout=120)


def test_setup_bash_exports_what_upstream_tools_need():
    proc = _bash(f"source {ROOT}/setup.bash && source {ROOT}/setup.bash && "
                 "python -c 'import rclpy, os; print(os.environ[\"AMENT_PREFIX_PATH\"])' && "
                 "command -v python && echo \"$LD_LIBRARY_PATH\" && echo \"$ROS_AUTOMATIC_DISCOVERY_RANGE\" && "
                 "echo \"$PATH\"")
    assert proc.returncode == 0, proc.stderr
    ament, python, ld, discovery, path = proc.stdout.split("\n")[:5]
    assert ament.split(":") == [str(VENV)]  # the venv, once although sourced twice
    assert python == str(VENV / "bin/python")
    ld = ld.split(":")
    wheel_libs = sorted(str(p) for p in VENV.glob("lib/python3*/site-packages/ros_*.libs"))
    assert wheel_libs and set(wheel_libs) | {str(VENV / "lib")} == set(ld) and len(ld) == len(set(ld))
    assert discovery == "LOCALHOST"
    assert path.split(":")[0] == str(VENV / "bin") and path.count(str(VENV / "bin")) == 1
    # an existing discovery range and search paths are kept
    kept = _bash(f"source {ROOT}/setup.bash && echo $ROS_AUTOMATIC_DISCOVERY_RANGE $AMENT_PREFIX_PATH",
                 ROS_AUTOMATIC_DISCOVERY_RANGE="SUBNET", AMENT_PREFIX_PATH="/opt/other")
    assert kept.stdout.split() == ["SUBNET", f"{VENV}:/opt/other"]


def test_after_setup_bash_a_foreign_interpreter_loads_the_ros_libraries_and_finds_the_packages():
    # the system python stands in for an upstream tool outside the venv (ros2 CLI, launch): it needs the
    # library path for the ROS shared libraries and AMENT_PREFIX_PATH for the index, both from setup.bash
    system_python = "/usr/bin/python3"
    if not Path(system_python).exists():
        pytest.skip("no system python3 to play the foreign tool")
    code = ("import ctypes, os; ctypes.CDLL('librcl.so'); ctypes.CDLL('librmw_fastrtps_cpp.so'); "
            "prefix = os.environ['AMENT_PREFIX_PATH'].split(':')[0]; "
            "print(sorted(p for p in ('bench_wire', 'bench_nodes', 'bench_bringup') if os.path.isfile("
            "os.path.join(prefix, 'share/ament_index/resource_index/packages', p))))")
    before = _bash(f"{system_python} -c \"{code}\"")
    assert before.returncode != 0  # without it the libraries are not found: the test shows what setup.bash adds
    after = _bash(f"source {ROOT}/setup.bash && {system_python} -c \"{code}\"")
    assert after.returncode == 0, after.stderr
    assert after.stdout.strip() == str(sorted(PACKAGES))
