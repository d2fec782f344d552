"""Register the bench's ROS packages (ros_pkgs/bench_wire, bench_nodes, bench_bringup) in the venv's ament index.

The venv prefix is already an ament prefix (the ROS wheels install share/ and lib/ into it), but the bench's
own Python code is installed editable by the root pyproject.toml, not by colcon. This script adds what a
colcon build of the three ament_python packages would install, so that upstream tools (``ros2 pkg``,
``ros2 run``, ``ros2 launch``) and ament_index_python find them:

  share/ament_index/resource_index/packages/<pkg>   the package marker (empty file)
  share/<pkg>/package.xml                           symlink to ros_pkgs/<pkg>/package.xml
  share/bench_bringup/launch/<file>                 symlinks to ros_pkgs/bench_bringup/launch/* (a real folder:
                                                    ``ros2 launch`` searches the share folder without
                                                    following symlinked folders)
  share/bench_bringup/config                        symlink to the repository's config/
  lib/<pkg>/<executable>                            a script per entry of <pkg>.executables.EXECUTABLES
                                                    (bench_nodes, bench_bringup), run by the venv's python

Idempotent: it rewrites only what differs and removes executables and launch links it made that are no
longer in the tables. Usage: ``.venv/bin/python scripts/register_ament.py [--prefix PREFIX]`` (default:
the prefix of the running interpreter).
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("bench_wire", "bench_nodes", "bench_bringup")
MARK = "# written by scripts/register_ament.py"


EXECUTABLE_PACKAGES = ("bench_nodes", "bench_bringup")   # the packages with an executables table


def wrapper(python: str, pkg: str, name: str) -> str:
    """The lib/<pkg>/<name> script: the entry function of executable ``name`` with the arguments."""
    return (f"#!{python}\n{MARK}: executable {name} of {pkg} ({pkg}/executables.py)\n"
            f"import sys\n\nfrom {pkg}.executables import entry\n\n"
            f"sys.exit(entry({name!r})(sys.argv[1:]))\n")


def _link(path: Path, target: Path, changes: list) -> None:
    if path.is_symlink() and Path(os.readlink(path)) == target:
        return
    if path.is_symlink() or path.is_file():
        path.unlink()
    elif path.exists():
        raise SystemExit(f"register_ament: {path} exists and is not a link: remove it")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.symlink_to(target)
    changes.append(f"link {path} -> {target}")


def _write(path: Path, text: str, mode: int, changes: list) -> None:
    if not (path.is_file() and not path.is_symlink() and path.read_text() == text):
        if path.is_symlink():
            path.unlink()
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        changes.append(f"write {path}")
    if path.stat().st_mode & 0o777 != mode:
        path.chmod(mode)


def register(prefix: Path, python: str) -> list[str]:
    """Make ``prefix`` hold the ament registration of the three packages; returns what was changed."""
    import importlib

    changes: list[str] = []
    share = prefix / "share"
    for pkg in PACKAGES:
        _write(share / "ament_index" / "resource_index" / "packages" / pkg, "", 0o644, changes)
        _link(share / pkg / "package.xml", ROOT / "ros_pkgs" / pkg / "package.xml", changes)

    launch_src = ROOT / "ros_pkgs" / "bench_bringup" / "launch"
    launch_dst = share / "bench_bringup" / "launch"
    if launch_dst.is_symlink():
        launch_dst.unlink()
    launch_dst.mkdir(parents=True, exist_ok=True)
    wanted = {f.name for f in launch_src.iterdir() if f.is_file() and not f.name.startswith(".")} \
        if launch_src.is_dir() else set()
    for name in sorted(wanted):
        _link(launch_dst / name, launch_src / name, changes)
    for old in launch_dst.iterdir():
        if old.is_symlink() and old.name not in wanted and str(os.readlink(old)).startswith(str(launch_src)):
            old.unlink()
            changes.append(f"remove {old}")
    _link(share / "bench_bringup" / "config", ROOT / "config", changes)

    for pkg in EXECUTABLE_PACKAGES:
        table = importlib.import_module(f"{pkg}.executables").EXECUTABLES
        lib = prefix / "lib" / pkg
        for name in table:
            _write(lib / name, wrapper(python, pkg, name), 0o755, changes)
        for old in lib.iterdir():
            if old.name not in table and old.is_file() and MARK in old.read_text(errors="replace"):
                old.unlink()
                changes.append(f"remove {old}")
    return changes


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--prefix", type=Path, default=Path(sys.prefix),
                        help="ament prefix to register into (default: this interpreter's prefix, the venv)")
    args = parser.parse_args(argv)
    prefix = args.prefix.absolute()
    # the scripts run the venv's python of this prefix (sys.executable may be a symlink: keep its name)
    python = str(prefix / "bin" / "python") if (prefix / "bin" / "python").exists() else sys.executable
    changes = register(prefix, python)
    print(f"ament index of {prefix}: bench_wire, bench_nodes, bench_bringup registered"
          f" ({len(changes)} change{'s' if len(changes) != 1 else ''})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
