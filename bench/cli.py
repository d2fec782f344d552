"""``bench`` entry point: a registry of subcommands, one small module each (``bench/cmd_<name>.py``).

A subcommand module defines

* ``HELP``: one line for ``bench --help``;
* ``add_arguments(parser)``: its argparse arguments;
* ``run(args) -> int``: the exit code;

and optionally ``NAME`` (default: the module name without ``cmd_``).  Modules are discovered by name, so a new
subcommand is a new file; keep their top-level imports light (import the heavy parts inside ``run``).
Exit codes: 0 ok, 1 failure of the run, 2 bad input (a ConfigError, whose message names the key and value).
"""
from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
EXIT_BAD_INPUT = 2


def discover() -> dict:
    """Subcommand name -> module, for every ``bench/cmd_*.py``."""
    found = {}
    for info in sorted(pkgutil.iter_modules([str(PACKAGE_DIR)]), key=lambda i: i.name):
        if not info.name.startswith("cmd_"):
            continue
        try:
            module = importlib.import_module(f"bench.{info.name}")
        except ImportError as exc:          # one broken subcommand must not take the others down
            module = _Unavailable(info.name, exc)
        name = getattr(module, "NAME", info.name[4:].replace("_", "-"))
        found[name] = module
    return found


class _Unavailable:
    """Stands in for a subcommand module that failed to import; running it reports why."""

    def __init__(self, module_name: str, exc: Exception):
        self.HELP = f"(unavailable: {exc})"
        self._exc = exc
        self._module_name = module_name

    def add_arguments(self, parser) -> None:
        parser.add_argument("rest", nargs="*")

    def run(self, args) -> int:
        print(f"bench: subcommand module bench.{self._module_name} cannot be imported: {self._exc}",
              file=sys.stderr)
        return 1


def build_parser(commands: dict) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="bench", description="Virtual engine test bench (MWM TbRHS 518S).")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name, module in commands.items():
        p = sub.add_parser(name, help=getattr(module, "HELP", ""), description=getattr(module, "HELP", ""))
        module.add_arguments(p)
        p.set_defaults(_module=module)
    return parser


def main(argv: list[str] | None = None) -> int:
    commands = discover()
    parser = build_parser(commands)
    args = parser.parse_args(argv)
    from sim_core.config import ConfigError

    try:
        return int(args._module.run(args) or 0)
    except ConfigError as exc:
        print(f"bench {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"bench {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:
        # a verb that reads a bag or run folder (READS_FILES): a truncated or garbage input is bad input, told in
        # one line naming it, not a traceback (BENCH_TRACEBACK=1 shows it)
        if not getattr(args._module, "READS_FILES", False) or os.environ.get("BENCH_TRACEBACK"):
            raise
        source = getattr(args, "bag", None) or getattr(args, "run_dir", None) or getattr(args, "path", None) or ""
        text = " ".join(str(exc).split())   # one line (a YAML error points at its column on extra lines)
        print(f"bench {args.command}: error: cannot read {source}: {type(exc).__name__}: {text}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
