"""Where a run's code came from: the git revision stored in run directories and bags."""
from __future__ import annotations

import subprocess

from sim_core.config import REPO_ROOT


def git_revision() -> str:
    """The checkout's commit, with ``+dirty`` when tracked files are modified; ``unknown`` without git."""
    def git(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run(["git", "-C", str(REPO_ROOT), *args], capture_output=True, text=True, timeout=10)

    try:
        head = git("rev-parse", "HEAD")
        if head.returncode != 0 or not head.stdout.strip():
            return "unknown"
        dirty = git("status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return head.stdout.strip() + ("+dirty" if dirty.returncode == 0 and dirty.stdout.strip() else "")
