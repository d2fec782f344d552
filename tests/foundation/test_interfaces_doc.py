"""docs/interfaces.md documents every interface type and field, with a description, and is current."""
import importlib.util
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("gen", ROOT / "scripts" / "gen_interfaces_doc.py")
gen = importlib.util.module_from_spec(spec)
spec.loader.exec_module(gen)


def test_doc_is_current():
    assert (ROOT / "docs" / "interfaces.md").read_text() == gen.render(), \
        "docs/interfaces.md is stale: run .venv/bin/python scripts/gen_interfaces_doc.py"


def test_every_field_is_described():
    undocumented = []
    for path in sorted((ROOT / "msgs" / "bench_msgs").glob("*/*.*")):
        if path.suffix not in (".msg", ".srv", ".action"):
            continue
        for line in path.read_text().splitlines():
            code, _, comment = line.partition("#")
            if code.strip() and code.strip() != "---" and not comment.strip():
                undocumented.append(f"{path.name}: {code.strip()}")
    assert not undocumented, undocumented


def test_every_type_has_a_section_and_topic_types_exist():
    doc = (ROOT / "docs" / "interfaces.md").read_text()
    for path in sorted((ROOT / "msgs" / "bench_msgs").glob("*/*.*")):
        kind = path.parent.name
        assert f"### `bench_msgs/{kind}/{path.stem}`" in doc, path
    for name in re.findall(r"`bench_msgs/(\w+)/(\w+)`", doc):
        assert (ROOT / "msgs" / "bench_msgs" / name[0] / f"{name[1]}.{name[0]}").exists(), name
