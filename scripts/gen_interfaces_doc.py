"""Write docs/interfaces.md: the topic contract (docs/interfaces_topics.md) + a field table per interface
type, taken from the comments of the .msg/.srv/.action files (the single source of units)."""
from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PKG = ROOT / "msgs" / "bench_msgs"


def _table(lines: list[str]) -> list[str]:
    out = ["| field | type | meaning, unit |", "|---|---|---|"]
    for line in lines:
        code, _, comment = line.partition("#")
        code = code.strip()
        if not code:
            continue
        kind, name = code.split()[:2]
        out.append(f"| `{name}` | `{kind}` | {comment.strip()} |")
    return out


def _preamble(lines: list[str]) -> str:
    text = []
    for line in lines:
        if line.startswith("#"):
            text.append(line.lstrip("#").strip())
        else:
            break
    return " ".join(text)


def render() -> str:
    parts = [(ROOT / "docs" / "interfaces_topics.md").read_text().rstrip(), "", "## Types"]
    for kind in ("msg", "srv", "action"):
        for path in sorted((PKG / kind).glob(f"*.{kind}")):
            lines = path.read_text().splitlines()
            parts += ["", f"### `bench_msgs/{kind}/{path.stem}`", "", _preamble(lines), ""]
            sections = [[]]
            for line in lines:
                if line.strip() == "---":
                    sections.append([])
                else:
                    sections[-1].append(line)
            names = {"msg": [""], "srv": ["request", "response"], "action": ["goal", "result", "feedback"]}[kind]
            for title, body in zip(names, sections):
                if title:
                    parts += [f"*{title}*", ""]
                parts += _table(body) + [""]
    return "\n".join(parts).rstrip() + "\n"


if __name__ == "__main__":
    target = ROOT / "docs" / "interfaces.md"
    target.write_text(render())
    print(f"wrote {target}", file=sys.stderr)
