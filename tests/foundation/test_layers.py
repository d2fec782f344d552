"""The house's floors (docs/architecture.md): one-way imports, no import circles, short modules."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ["sim_core", "bench_bag", "bench_reports", "bench_studies", "bench_labdata", "bench", "ros_pkgs"]
MAX_LINES = 600


def test_the_import_linter_contracts_of_pyproject_hold():
    lint = Path(sys.executable).with_name("lint-imports")
    out = subprocess.run([str(lint), "--no-cache"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "0 broken" in out.stdout


def test_no_import_circles_between_modules():
    import grimp

    graph = grimp.build_graph("sim_core", "bench_bag", "bench_reports", "bench_studies", "bench_labdata", "bench_wire", "bench_nodes",
                              "bench_bringup",
                              "bench", cache_dir=None)
    circles = []
    for module in sorted(graph.modules):
        for imported in graph.find_modules_directly_imported_by(module):
            if graph.chain_exists(imported=module, importer=imported):
                circles.append(f"{module} <-> {imported}")
    assert not circles, circles


def test_no_module_is_longer_than_600_lines():
    long = {}
    for pkg in PACKAGES:
        for f in (ROOT / pkg).rglob("*.py"):
            n = len(f.read_text().splitlines())
            if n > MAX_LINES:
                long[str(f.relative_to(ROOT))] = n
    assert not long, long


def test_the_readme_layout_names_every_package_and_only_what_exists():
    text = (ROOT / "README.md").read_text()
    block = text.split("## Layout", 1)[1].split("```")[1]
    import re

    heads = [re.split(r" {3,}", line)[0] for line in block.splitlines() if line and not line[0].isspace()]
    named = {w.rstrip("/") for head in heads for w in head.split() if w.endswith("/")}
    assert named, "no folders in the README layout block"
    for folder in named:
        assert (ROOT / folder).is_dir(), f"README layout names {folder}/, which does not exist"
    packages = {p.parent.name for p in ROOT.glob("*/__init__.py")}
    ros = {f"ros_pkgs/{p.name}" for p in (ROOT / "ros_pkgs").iterdir() if p.is_dir()}
    missing = {p for p in packages | ros if p not in named}
    assert not missing, f"README layout does not show {sorted(missing)}"
