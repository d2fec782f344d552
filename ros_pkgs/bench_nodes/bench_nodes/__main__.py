"""``python -m bench_nodes NAME [args] [--ros-args ...]``: run one executable of the package (see executables)."""
import faulthandler
import signal
import sys

from bench_nodes import compile_report  # noqa: F401  (counts numba compilations from the start)
from bench_nodes.executables import EXECUTABLES, entry

# SIGUSR1 prints every thread's Python stack to stderr (the node's log), also when the main thread hangs inside
# a C call: the launcher sends it to a node it has to kill, so that its log says where the node hung
faulthandler.register(signal.SIGUSR1, all_threads=True)

if len(sys.argv) < 2 or sys.argv[1] not in EXECUTABLES:
    print(f"usage: python -m bench_nodes {{{','.join(EXECUTABLES)}}} [args] [--ros-args ...]", file=sys.stderr)
    sys.exit(2)
sys.exit(entry(sys.argv[1])(sys.argv[2:]))
