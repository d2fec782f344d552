"""The house's floors (docs/architecture.md): one-way imports, no import circles, short modules."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ["sim_core", "bench_bag", "bench_reports", "bench_labdata", "bench", "ros_pkgs"]
MAX_LINES = 600


def test_the_import_linter_contracts_of_pyproject_hold():
    lint = Path(sys.executable).with_name("lint-imports")
    out = subprocess.run([str(lint), "--no-cache"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "0 broken" in out.stdout


def test_no_import_circles_between_modules():
    import grimp

    graph = grimp.build_graph("sim_core", "bench_bag", "bench_reports", "bench_labdata", "bench_wire", "bench_nodes", "bench_bringup",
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
