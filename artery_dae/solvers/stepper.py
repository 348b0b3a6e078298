"""What a time integrator is to the driver: a stepper that steps and interpolates.

A :class:`Stepper` knows its method's numerics and nothing of output times,
limits, Ctrl-C, progress or statistics names' meaning beyond its own counts:
those belong to :mod:`artery_dae.solvers.driver`. The pattern is scipy's
``OdeSolver``: the public :meth:`Stepper.advance` does the bookkeeping, a
subclass implements ``_advance_impl``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, fields
from typing import Any, ClassVar

import numpy as np

from ..problem import Problem


class StepFailure(Exception):
    """A stepper cannot go on; the message says why (the driver makes it a SolverFailure)."""


@dataclass
class Counters:
    """A stepper's counts; None where the method has no such count (see the driver)."""

    residual_evals: int | None = 0
    jacobian_evals: int | None = 0
    nonlinear_iters: int | None = 0
    nonlinear_conv_failures: int | None = 0
    error_test_failures: int | None = 0
    backtracks: int | None = 0

    def as_dict(self) -> dict[str, int | None]:
        return asdict(self)


#: The names of the counters, in the order of the statistics.
COUNTER_NAMES = tuple(f.name for f in fields(Counters))

#: on_step(stepper): called once for every accepted step except the last, when the
#: stepper is about to attempt the next one; it may raise StepFailure to stop the run.
StepHook = Callable[["Stepper"], None]


class Stepper:
    """One time integrator on one problem, advanced output time by output time.

    Subclasses set :attr:`method` and :attr:`options_type` and implement
    ``_advance_impl(t_out)``, which takes the steps that cover ``t_out``,
    calling ``_begin_step()`` before each new step attempt and
    ``_accept(t)`` for each accepted step, and returns y (and y', or None)
    at ``t_out``; and :meth:`record`. They may override :meth:`start`.

    Attributes
    ----------
    t : float
        The time of the last accepted step (t0 before the first).
    t_end : float
        The final time; no step goes past it.
    steps : int
        Accepted steps.
    status : {"running", "finished", "failed"}
    counters : Counters
        Evaluations, iterations and failures so far.
    on_step : StepHook or None
        Set by the driver before :meth:`start`.
    """

    method: ClassVar[str]
    options_type: ClassVar[type]

    def __init__(self, problem: Problem, t_end: float, options: Any) -> None:
        self.problem = problem
        self.options = options
        self.t0 = problem.t0
        self.t_end = float(t_end)
        self.t = self.t0
        self.steps = 0
        self.status = "running"
        self.counters = Counters()
        self.on_step: StepHook | None = None
        self._unchecked = False
        #: The sensitivity system (:meth:`enable_sensitivities`), or None.
        self.sens = None
        #: The sensitivities at the last output time, shape (p, size), or None.
        self.sens_out: np.ndarray | None = None

    def enable_sensitivities(self, system) -> None:
        """Integrate the sensitivities of ``system``
        (:class:`~artery_dae.solvers.sensitivity.SensitivitySystem`) with the state;
        called by the driver before :meth:`start`. A stepper without them refuses.

        Raises
        ------
        ValueError
            The method does not compute sensitivities.
        """
        raise ValueError(f"method = {self.method!r} does not compute sensitivities; "
                         "admissible: 'ida' or 'trapezoid'")

    def record(self) -> dict[str, Any]:
        """The options as the Solution records them."""
        return asdict(self.options)

    def start(self) -> None:
        """Set up what stepping needs (called once by the driver, before :meth:`advance`)."""

    def advance(self, t_out: float) -> tuple[np.ndarray, np.ndarray | None]:
        """y and y' (None if the method does not interpolate y') at ``t_out``.

        ``t_out`` must not precede the previous call's; at t0 the start is
        returned without stepping.

        Raises
        ------
        StepFailure
            The method cannot reach ``t_out`` (or the driver's ``on_step``
            stopped it); ``status`` becomes "failed".
        """
        if self.status != "running":
            raise RuntimeError(f"advance() on a stepper whose status is {self.status!r}")
        if t_out <= self.t0:
            if self.sens is not None:
                self.sens_out = self.sens.S0
            return self.problem.y0, self.problem.yp0
        try:
            y, yp = self._advance_impl(t_out)
        except StepFailure:
            self.status = "failed"
            raise
        if t_out >= self.t_end:
            self.status = "finished"
        return y, yp

    def _advance_impl(self, t_out: float) -> tuple[np.ndarray, np.ndarray | None]:
        raise NotImplementedError

    def _accept(self, t: float) -> None:
        """A step to ``t`` has been accepted."""
        self.t = t
        self.steps += 1
        self._unchecked = True

    def _begin_step(self) -> None:
        """A new step attempt begins: report the last accepted step to ``on_step`` once."""
        if self._unchecked:
            self._unchecked = False
            if self.on_step is not None:
                self.on_step(self)
