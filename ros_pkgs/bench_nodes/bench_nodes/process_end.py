"""How a node process ends once what it published is out: at once, without the DDS teardown.

Fast DDS 2.14 (the Jazzy wheels) can deadlock inside a participant when a remote endpoint is removed while
its event thread checks the liveliness of a remote participant (eProsima/Fast-DDS issue 6502, open: a receive
thread holds the PDP mutex in ``matched_writer_remove`` and waits in ``ResourceEvent::unregister_timer`` for the
event thread, which waits for the PDP mutex in ``check_remote_participant_liveliness``). Seen here under load:
a cylinder that had computed all 216 blocks and flushed them hung for 15 minutes in ``destroy_node`` (its main
thread waits for the same event thread in ``~DataWriterImpl``), with its shared-memory and UDP receive threads
blocked on the PDP mutex, so that participant received nothing any more. The endpoint removals that trigger it
are what a clean teardown of the other processes announces at the end of every run.

So a node process whose outputs are flushed (acknowledged by every reader) ends with ``os._exit``: no
``destroy_node``, no goodbye on DDS; the other participants drop it when its lease ends (config/dds_profile.xml,
8 s), which is the same path as a process that was killed. Nothing it published is lost by this; its own log
lines are flushed first.
"""
from __future__ import annotations

import os
import sys
import traceback
from typing import NoReturn


def end_process(code: int) -> NoReturn:
    """Flush stdout/stderr and end this process with ``code`` at once (no DDS teardown)."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):   # closed or broken pipe: nothing more to say
            pass
    os._exit(code)


def run_then_end(main, *args) -> NoReturn:
    """``end_process(main(*args))``; an unexpected exception is printed and ends the process with code 1."""
    try:
        code = main(*args)
    except BaseException:   # a bug or a second Ctrl-C: say where, and still end without the teardown
        traceback.print_exc()
        code = 1
    end_process(int(code or 0))
