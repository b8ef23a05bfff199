"""The ``continuum`` command line: one subcommand per module in `continuum.commands`.

Each command module defines ``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args)``
(returning an exit code). This is the only place that turns errors into exit codes: bad input
(ParameterError, InputFileError) prints one line to stderr and exits 2, with no traceback; a
failed solve (SolveError) prints why and exits 1.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from continuum.errors import InputFileError, ParameterError, SolveError

#: subcommand modules, in the order shown by --help
COMMANDS = ["front", "rheometry", "calibrate", "bagnold", "inspect", "simulate"]


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own usage errors: one line, exit 2
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="continuum", description="Dense granular flows with the mu(I) rheology.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMANDS:
        mod = importlib.import_module(f"continuum.commands.{name}")
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.__doc__,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args._run(args) or 0)
    except (ParameterError, InputFileError) as e:
        print(f"continuum {args.command}: error: {e}", file=sys.stderr)
        return 2
    except SolveError as e:
        print(f"continuum {args.command}: solve failed: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
