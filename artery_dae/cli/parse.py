"""The command line parsed: the parser of every sub-command, and ``--config``'s options as
defaults that the flags given override."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from typing import Any

from ..config import load_config, run_options
from . import compare, converge, fit, modes, run, scenes
from .console import PROG
from .flags import Parser


def parsers() -> tuple[argparse.ArgumentParser, argparse.ArgumentParser]:
    """The command line parser and its ``run`` subparser (flags from :class:`RunSpec`)."""
    parser = Parser(prog=PROG, description="Pulse and pressure waves in a deformable artery.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    run_parser = run.add_parser(sub)
    scenes.add_parser(sub)
    modes.add_parser(sub)
    converge_parser = converge.add_parser(sub)
    compare_parser = compare.add_parser(sub)
    parser.spec_commands = {"run": run_parser, "converge": converge_parser,
                            "compare": compare_parser, "fit": fit.add_parser(sub)}
    return parser, run_parser


def parse(argv: Sequence[str]) -> argparse.Namespace:
    """Parse; for ``run --config FILE`` the file's options become the defaults and the
    command line is parsed again, so that every flag given wins, even one equal to the
    built-in default.

    The same for ``converge`` and ``compare``, which take the case options of ``run``.
    ``args.given`` is the set of run options given as flags, ``args.from_file`` those
    set by the config file (both empty for ``modes``).
    """
    parser, _ = parsers()
    args = parser.parse_args(argv)
    args.given, args.from_file = set(), set()
    if args.command not in parser.spec_commands:
        return args
    command = args.command
    options = run_options()
    parser.spec_commands[command].set_defaults(**dict.fromkeys(options, _UNSET))
    flagged = parser.parse_args(argv)
    given = {k for k, v in vars(flagged).items() if k in options and v is not _UNSET}
    from_file: dict[str, Any] = {}
    if args.config is not None:
        from_file = load_config(args.config, options)
    parser, _ = parsers()
    parser.spec_commands[command].set_defaults(**from_file)
    args = parser.parse_args(argv)
    args.given, args.from_file = given, set(from_file) - given
    return args


#: A default that no flag can produce: tells the flags given from those left out.
_UNSET = object()
