"""ament_python package bench_nodes, for a colcon build on a full ROS 2 install (package.xml, setup.cfg).

The executables (``ros2 run bench_nodes NAME``) are the table EXECUTABLES of bench_nodes/executables.py,
read here without importing the package. In this repository the code is installed by the root
pyproject.toml and scripts/register_ament.py writes the same executables into the venv's ament prefix."""
import ast
from pathlib import Path

from setuptools import find_packages, setup

PACKAGE = "bench_nodes"


def executables() -> dict:
    """EXECUTABLES of bench_nodes/executables.py (name -> 'module:function'), parsed as a literal."""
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
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="Virtual test bench engineers",
    maintainer_email="bench@example.com",
    description="Lock-step physics nodes, analyser, DAQ, recorder and player of the virtual engine test bench",
    license="Apache-2.0",
    entry_points={"console_scripts": [f"{name} = {target}" for name, target in executables().items()]},
)
