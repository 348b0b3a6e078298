"""Command line: ``artery-dae run``, ``modes``, ``converge``, ``compare``, ``fit``, ``scenes``.

``run --scene NAME_OR_FILE`` runs a physiological scene in physical units (a built-in
scene, ``artery-dae scenes`` lists them, or a scene file; ``docs/scenes.md``): the flags
given override the scene's fields (:func:`artery_dae.scenes.runner.run_scene_to_folder`).

``converge`` and ``compare`` take the case options of ``run`` (the same flags and
``--config`` files) and run the studies of :mod:`artery_dae.studies`; ``fit`` takes
them too (but the output times, which are the record's) and fits the wall
(:mod:`artery_dae.fitting`).

Exit status: 0 success, 1 solver failure (the partial solution is saved as
``partial_solution.npz``) or no initial state, 2 bad input (one line on
stderr, no traceback), 130 interrupted by Ctrl-C (the partial solution is
saved). ``run --config case.toml`` reads the run options from a TOML file
(:mod:`artery_dae.config`); flags override it. Every run folder gets
``summary.json``, ``run.json`` (resolved options, versions, timings, exit
status) and ``config.toml`` (reruns the case).

This package parses, calls the library and prints: the run is
:func:`artery_dae.runner.run_to_folder`, the checks of the options
:mod:`artery_dae.policy`, the record :mod:`artery_dae.record`, the studies'
folders :mod:`artery_dae.studies.folders`. A module a sub-command (:mod:`.run`,
:mod:`.scenes`, :mod:`.modes`, :mod:`.converge`, :mod:`.compare`, :mod:`.fit`: each its
parser and its command), and what they share: :mod:`.flags` (the parser class, a field
as a flag), :mod:`.case` (the run specification of the flags), :mod:`.console` (warnings,
progress, stdout to stderr), :mod:`.parse` (every parser, ``--config`` as defaults);
:func:`main` here.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence

from ..problem import InitialStateError
from ..threads import passive_openmp
from . import compare, converge, fit, modes, run, scenes
from .console import PROG, warn
from .converge import QUANTITY_NAMES
from .flags import UsageError
from .parse import parse

__all__ = ["PROG", "QUANTITY_NAMES", "main", "warn"]


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``artery-dae`` console script; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    # Before scikit-sundae loads libgomp: its threads then sleep, not spin, while they wait.
    passive_openmp()
    try:
        args = parse(argv)
        if args.command == "run":
            return run.command(args, argv)
        if args.command == "modes":
            return modes.command(args)
        if args.command == "converge":
            return converge.command(args)
        if args.command == "compare":
            return compare.command(args)
        if args.command == "fit":
            return fit.command(args)
        if args.command == "scenes":
            return scenes.command()
    except (UsageError, ValueError) as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    except InitialStateError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 1
    except MemoryError:
        print(f"{PROG}: error: out of memory (try a smaller n or fewer output times)",
              file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted before the time stepping; nothing to save",
              file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader of stdout left (``artery-dae modes | head``): no traceback, and no
        # second error when Python flushes stdout at exit.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    return 2
