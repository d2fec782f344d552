"""The ``bench`` command line: ``bench <subcommand> ...`` (see ``bench.cli``)."""
