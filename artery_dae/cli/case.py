"""The case of a sub-command's flags: the run specification, with the options the case
leaves unread and (for the studies and the fit) those of ``run`` only refused or warned
of (:mod:`artery_dae.policy`)."""

from __future__ import annotations

import argparse

from .. import policy
from ..spec import RunSpec, field_info
from .console import warn


def args_spec(args: argparse.Namespace) -> RunSpec:
    """The run specification of every field the subcommand has flags for (the others at
    their defaults)."""
    return RunSpec(**{name: getattr(args, name) for name in field_info() if hasattr(args, name)})


def case_spec(args: argparse.Namespace) -> RunSpec:
    """The run specification of the flags (and the config file), with the options the case
    leaves unread refused (a flag) or put back to their defaults (from the file, a
    warning); not yet built: ``build_run`` checks every field and combination."""
    spec, lines = policy.unused_options(args_spec(args), args.given, args.from_file,
                                        args.config)
    for line in lines:
        warn(line)
    return spec


def refuse_run_only(args: argparse.Namespace) -> None:
    """``converge``, ``compare`` and ``fit`` refuse ``run``'s own options as flags and warn
    of them from a file (:func:`artery_dae.policy.refuse_run_only`)."""
    _, lines = policy.refuse_run_only(
        RunSpec(**{name: getattr(args, name) for name in policy.RUN_ONLY}), args.command,
        args.given, args.config)
    for line in lines:
        warn(line)


def study_spec(args: argparse.Namespace) -> RunSpec:
    """The case of ``converge``, ``compare`` and ``fit``: :func:`case_spec` without the
    options of ``run`` only (refused or warned of by :func:`refuse_run_only`)."""
    return case_spec(args).replace(**dict.fromkeys(policy.RUN_ONLY))
