"""What the command line shows around its work: the program's name, warnings as one line
each, stdout sent to stderr around the solvers (SUNDIALS prints there), a run's progress,
numbers in tables."""

from __future__ import annotations

import contextlib
import os
import sys
import time
import warnings
from collections.abc import Iterator
from typing import Any

from ..solvers.trapezoid import StepWarning

PROG = "artery-dae"


class Progress:
    """Progress on stderr once a run has lasted more than a couple of seconds."""

    def __init__(self, delay_s: float = 2.0) -> None:
        self.start = time.perf_counter()
        self.delay = delay_s
        self.tty = sys.stderr.isatty()
        self._last_line = 0.0
        self.shown = False

    def __call__(self, t: float, t_end: float, steps: int) -> None:
        elapsed = time.perf_counter() - self.start
        if elapsed < self.delay:
            return
        text = f"t = {t:.4g} / {t_end:g} ({100 * t / t_end:.0f}%), {steps} steps, {elapsed:.0f} s"
        if self.tty:
            print("\r" + text + "   ", end="", file=sys.stderr, flush=True)
            self.shown = True
        elif not self._last_line or elapsed - self._last_line >= 10.0:
            self._last_line = elapsed
            print(text, file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.shown:
            print(file=sys.stderr)


@contextlib.contextmanager
def stdout_to_stderr() -> Iterator[None]:
    """Send file descriptor 1 to stderr: SUNDIALS prints its error messages on stdout,
    which would corrupt the --json output."""
    sys.stdout.flush()
    try:
        saved = os.dup(1)
    except OSError:  # no real stdout (captured): nothing to protect
        yield
        return
    try:
        os.dup2(2, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def warn(message: str) -> None:
    """One line ``artery-dae: warning: ...`` on stderr."""
    print(f"{PROG}: warning: {message}", file=sys.stderr, flush=True)


@contextlib.contextmanager
def warnings_as_lines() -> Iterator[None]:
    """Every warning as one line ``artery-dae: warning: ...`` on stderr, as it is issued,
    each distinct one once.

    The package's own (a step too long for the physics, a tolerance below the floor) are
    shown by their message alone; any other (numpy's overflow, say) with its category.
    Python's ``showwarning`` is replaced for the block rather than recording the warnings:
    a recorder that printed through ``showwarning`` inside its own ``catch_warnings`` would
    append each printed warning to the list it loops over, and never return.
    """
    seen: set[tuple[type, str]] = set()

    def show(message, category, filename, lineno, file=None, line=None) -> None:
        key = (category, str(message))
        if key in seen:
            return
        seen.add(key)
        text = " ".join(str(message).split())
        own = category.__module__.split(".")[0] == "artery_dae"
        warn(text if own else f"{category.__name__}: {text}")

    with warnings.catch_warnings():
        warnings.simplefilter("always", StepWarning)
        warnings.showwarning = show
        yield


@contextlib.contextmanager
def solving() -> Iterator[None]:
    """Around the build and the time stepping of ``run``: stdout to stderr (SUNDIALS) and
    every warning as one line."""
    with stdout_to_stderr(), warnings_as_lines():
        yield


def fmt(value: Any) -> str:
    return "-" if value is None else f"{value:.4g}" if isinstance(value, float) else str(value)
