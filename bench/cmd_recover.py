"""``bench recover BAG``: restore a bag whose recorder was killed.

Keeps every message of every intact chunk, rewrites a complete ``.mcap`` (summary, indexes) and
``metadata.yaml`` with the real counts; the damaged original is kept as ``NAME_0.mcap.damaged`` (with
``--no-keep-damaged`` removed, but only once the recovered bag reads back whole). A file nothing can be
recovered from (empty, not MCAP, no readable topic or message) is refused with exit code 2 and left as it is.
"""
from __future__ import annotations

HELP = "restore a bag whose recorder was killed (complete .mcap + metadata.yaml)"
READS_FILES = True   # a truncated or garbage input: one line of error, exit 2 (bench.cli)


def add_arguments(p) -> None:
    p.add_argument("bag", metavar="BAG", help="bag folder")
    p.add_argument("--no-keep-damaged", action="store_true", help="do not keep the damaged original")


def run(args) -> int:
    from pathlib import Path

    from bench_bag.recover import NothingToRecover, recover
    from sim_core.config import ConfigError

    if not Path(args.bag).is_dir():
        raise ConfigError(f"bag folder not found: {args.bag}")
    try:
        report = recover(args.bag, keep_damaged=not args.no_keep_damaged)
    except (FileNotFoundError, NothingToRecover) as exc:
        raise ConfigError(str(exc)) from None
    except OSError as exc:   # writing the recovered file (e.g. on the disk that filled up while recording)
        import errno

        name = errno.errorcode.get(exc.errno, "") if exc.errno else ""
        cause = f"{exc.strerror} ({name})" if name else str(exc)
        raise ConfigError(f"cannot write the recovered bag into {args.bag}: {cause}; the original is left as it is "
                          "(free space and run it again)") from None
    state = "was complete" if report["complete"] else f"was damaged ({report['error'] or 'truncated'})"
    kept = ""
    if report["damaged_copy"]:
        kept = f"; original kept as {report['damaged_copy']}"
        if args.no_keep_damaged:
            kept += " (the recovered bag did not read back whole, so the original was not deleted)"
    print(f"bench recover: {args.bag} {state}; {report['messages']} messages on {report['topics']} topics kept"
          + kept)
    return 0
