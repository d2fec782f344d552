#!/usr/bin/env bash
# Re-resolve requirements.in into requirements.lock in a scratch venv (only when dependencies change).
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
python3 -m venv "$tmp/venv"
"$tmp/venv/bin/pip" install -q --upgrade pip
"$tmp/venv/bin/pip" install -q -r requirements.in
{ echo "# Exact versions of every Python package in .venv (direct and transitive)."
  echo "# Regenerate with scripts/lock_requirements.sh after changing requirements.in."
  # ROS wheels also register plain package metadata (e.g. std_msgs==...) that no index serves: keep only
  # the distributions pip itself installed.
  "$tmp/venv/bin/python" - <<'PY'
import importlib.metadata as md
seen = {}
for d in md.distributions():
    if d.read_text("INSTALLER") and d.read_text("INSTALLER").strip() == "pip":
        seen[d.metadata["Name"].lower()] = d.version
for name in sorted(seen):
    print(f"{name}=={seen[name]}")
PY
} > requirements.lock
rm -rf "$tmp"
