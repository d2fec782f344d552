"""ament_python package bench_wire, for a colcon build on a full ROS 2 install (package.xml, setup.cfg).

In this repository the code is installed by the root pyproject.toml (one editable distribution) and the
package is registered in the venv's ament index by scripts/register_ament.py (``make setup``)."""
from setuptools import find_packages, setup

PACKAGE = "bench_wire"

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
    description="Block header, CDR codec, topics, QoS and message classes of the virtual engine test bench",
    license="Apache-2.0",
)
