"""A stop request that a signal handler may set.

``threading.Event.set`` takes the lock of its condition. A Python signal handler runs in the main thread
between two bytecodes of whatever that thread was doing, so a second SIGINT that arrives while the first
handler is inside ``Event.set`` runs a second ``set`` that waits for a lock its own thread holds: the process
hangs for good (CI of stop 23: cylinder_4, asked twice by the launcher, killed after 30 s). The launcher signals
a node more than once when it is slow to go, and a user presses Ctrl-C twice, so every handler sets a
``StopFlag`` instead: assigning an attribute takes no lock, and nobody here waits on it (every loop polls).
"""
from __future__ import annotations


class StopFlag:
    """set / is_set / clear like ``threading.Event``, without the lock (no ``wait``): safe to set from a signal
    handler, from any thread, any number of times."""

    __slots__ = ("_set",)

    def __init__(self) -> None:
        self._set = False

    def set(self) -> None:
        self._set = True

    def clear(self) -> None:
        self._set = False

    def is_set(self) -> bool:
        return self._set
