"""``python -m bench_nodes NAME [args] [--ros-args ...]``: run one executable of the package (see executables)."""
import sys

from bench_nodes.executables import EXECUTABLES, entry

if len(sys.argv) < 2 or sys.argv[1] not in EXECUTABLES:
    print(f"usage: python -m bench_nodes {{{','.join(EXECUTABLES)}}} [args] [--ros-args ...]", file=sys.stderr)
    sys.exit(2)
sys.exit(entry(sys.argv[1])(sys.argv[2:]))
