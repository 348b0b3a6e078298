"""The flags of the command line: the parser class (usage errors as one line, negative
numbers with exponents), the help formatter, a run-specification field as a flag, and a
study's case options."""

from __future__ import annotations

import argparse
import re

from ..config import FOLDER_CHOICES, FOLDER_OPTIONS
from ..spec import GROUPS, FieldInfo, field_info


class Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as one line with exit status 2, and that takes
    ``-1e-8`` for a negative number, not for an option (argparse's own pattern has no
    exponent, so ``--atol -1e-8`` was "expected one argument")."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = NEGATIVE_NUMBER

    def error(self, message: str) -> None:  # noqa: D401
        raise UsageError(message)


NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|nan)$")


class UsageError(Exception):
    pass


def add_field(parser: argparse.ArgumentParser, info) -> None:
    """One flag of a run-specification field (or a folder option)."""
    names = [info.flag] + ["--" + alias.replace("_", "-") for alias in info.aliases]
    if info.kind is bool:
        parser.add_argument(*names, dest=info.name, action="store_true", help=info.help)
        return
    if info.kind is tuple and getattr(info, "count", 0):  # numbers: --taper 1.0 0.8
        parser.add_argument(*names, dest=info.name, nargs=info.count, type=float,
                            default=info.default, metavar="X", help=info.help)
        return
    if info.kind is tuple:  # one or more names: --sensitivities c gamma
        parser.add_argument(*names, dest=info.name, nargs="+", default=info.default,
                            choices=info.choices, metavar="NAME", help=info.help)
        return
    parser.add_argument(*names, dest=info.name, type=info.kind, default=info.default,
                        choices=info.choices, help=info.help)


def add_folder_fields(parser: argparse.ArgumentParser, out: str | None = None) -> None:
    """The flags of the folder's options (:data:`artery_dae.config.FOLDER_OPTIONS`), with
    ``out`` the default of ``--out`` (None: the option's own)."""
    for option, (kind, default, text) in FOLDER_OPTIONS.items():
        shown = out if option == "out" and out is not None else default
        add_field(parser, FieldInfo(option, kind, shown, "folder", text,
                                    FOLDER_CHOICES.get(option)))


def add_spec_fields(parser: argparse.ArgumentParser, groups: tuple[str, ...]) -> None:
    """The flags of the run specification's fields in ``groups``, as the spec defines them,
    under one heading per group in ``--help``."""
    headings = {group: parser.add_argument_group(f"{group} options") for group in groups}
    for info in field_info().values():
        if info.group in groups:
            add_field(headings[info.group], info)


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Defaults in the help, except where there is none to show (None, a flag's False):
    those fields say in their own help what applies."""

    def _get_help_string(self, action: argparse.Action) -> str:
        if action.default in (None, False):
            return action.help or ""
        return super()._get_help_string(action)


def study_parser(sub, name: str, help_text: str, description: str,
                  out: str) -> argparse.ArgumentParser:
    """A subcommand with the case options of ``run`` (spec fields, folder options, --config)."""
    study = sub.add_parser(name, help=help_text, description=description,
                           formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    add_spec_fields(study, GROUPS)
    add_folder_fields(study, out)
    study.add_argument("--config", metavar="FILE.toml", default=None,
                       help="read the case options from a TOML file (as for run); flags "
                       "given here override it")
    return study
