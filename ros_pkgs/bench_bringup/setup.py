"""ament_python package bench_bringup, for a colcon build on a full ROS 2 install (package.xml, setup.cfg).

Installs the launch files (launch/) and the bench's configuration (the repository's config/: node
parameters, engine, scenarios) into share/bench_bringup. In this repository the code is installed by the
root pyproject.toml and scripts/register_ament.py links the same folders into the venv's ament prefix."""
import ast
from glob import glob
from pathlib import Path

from setuptools import find_packages, setup

PACKAGE = "bench_bringup"
CONFIG = "../../config"  # the repository's config/, relative to this package (colcon runs setup.py here)


def executables() -> dict:
    """EXECUTABLES of bench_bringup/executables.py (name -> 'module:function'), parsed as a literal (each
    setup.py stands alone for colcon, so bench_nodes' setup.py has the same few lines)."""
    source = Path(__file__).resolve().parent / PACKAGE / "executables.py"
    for stmt in ast.parse(source.read_text()).body:
        if isinstance(stmt, ast.Assign) and any(getattr(t, "id", "") == "EXECUTABLES" for t in stmt.targets):
            return ast.literal_eval(stmt.value)
    raise RuntimeError(f"{source}: no EXECUTABLES table")

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/launch", sorted(glob("launch/*.launch.py") + glob("launch/*.launch.xml")
                                           + glob("launch/*.launch.yaml"))),
        (f"share/{PACKAGE}/config", sorted(glob(f"{CONFIG}/*.yaml") + glob(f"{CONFIG}/*.csv"))),
        (f"share/{PACKAGE}/config/scenarios", sorted(glob(f"{CONFIG}/scenarios/*.yaml"))),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="Virtual test bench engineers",
    maintainer_email="bench@example.com",
    description="Graph spec, launcher, launch files and configuration of the virtual engine test bench",
    license="Apache-2.0",
    entry_points={"console_scripts": [f"{name} = {target}" for name, target in executables().items()]},
)
