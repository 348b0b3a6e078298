"""SUNDIALS IDA (variable-order, variable-step BDF) through scikit-sundae.

scikit-sundae 1.2 exposes only the residual and Jacobian counts of IDA.  The
other statistics are measured here: the driver advances one internal step at
a time (so it counts steps, enforces the step budget and wall-clock limit and
reports progress), and the residual wrapper watches the times IDA evaluates
at.  With a user Jacobian every residual call during stepping is one Newton
iteration (SUNDIALS' Newton solver evaluates F once per iteration, starting
at the predictor), and a step attempt that is followed by an attempt at a
different time without having been accepted has failed.  A failed attempt
whose last Newton sequence (since the last Jacobian evaluation) used
``max_nonlin_iters`` residual calls is counted as a convergence failure, any
other as an error-test failure.  This split is inferred, not read from IDA;
an attempt that converged in exactly ``max_nonlin_iters`` iterations and then
failed the error test is miscounted as a convergence failure.  With
``jacobian="finite-difference"`` SUNDIALS' own difference-quotient calls are
indistinguishable from Newton iterations: those counts are then None, and the
Jacobian count is scikit-sundae's.
"""

from __future__ import annotations

import warnings
from dataclasses import asdict, dataclass

import numpy as np
import sksundae as sun

from ..params import check_int, check_range
from ..problem import Problem
from ..solution import RunInterrupted, Solution, SolverFailure
from .base import (
    Clock,
    NonFiniteError,
    ProgressCallback,
    WallClock,
    check_run_arguments,
    first_non_finite,
    make_solution,
    output_buffer,
    output_times,
)

LINEAR_SOLVERS = ("auto", "band", "sparse", "dense")
JACOBIANS = ("analytic", "finite-difference")
#: "auto" uses the band solver while scikit-sundae's full N x N Jacobian
#: template (which it hands to a band ``jacfn``) stays below this size.
BAND_TEMPLATE_MAX_BYTES = 256 * 2**20
MAX_NONLIN_ITERS = 4  # SUNDIALS' default, set explicitly so the statistics can rely on it


@dataclass(frozen=True)
class IDAOptions:
    """Options of the IDA integrator.

    Parameters
    ----------
    rtol : float
        Relative tolerance, in [1e-14, 1e-2]. Default 1e-6.
    atol : float
        Absolute tolerance (all components), > 0. Default 1e-8.
    max_order : int
        Largest BDF order, 1..5. Default 5.
    max_steps : int
        Step budget for the whole run; exceeding it raises SolverFailure.
    max_wall_s : float or None
        Wall-clock limit in seconds for the time stepping, or None.
    linear_solver : {"auto", "band", "sparse", "dense"}
        "auto": band while the N x N template of scikit-sundae fits in
        256 MiB, SuperLU_MT sparse above (O(nnz) memory).
    jacobian : {"analytic", "finite-difference"}
        "finite-difference" lets SUNDIALS build the Jacobian by difference
        quotients (scikit-sundae's default; for comparisons only).
    """

    rtol: float = 1e-6
    atol: float = 1e-8
    max_order: int = 5
    max_steps: int = 5_000_000
    max_wall_s: float | None = None
    linear_solver: str = "auto"
    jacobian: str = "analytic"

    def __post_init__(self) -> None:
        object.__setattr__(self, "rtol", check_range("rtol", self.rtol, 1e-14, 1e-2))
        object.__setattr__(self, "atol", check_range("atol", self.atol, 0.0, low_open=True))
        object.__setattr__(self, "max_order", check_int("max_order", self.max_order, 1, 5))
        object.__setattr__(self, "max_steps", check_int("max_steps", self.max_steps, 1))
        if self.max_wall_s is not None:
            object.__setattr__(
                self, "max_wall_s", check_range("max_wall_s", self.max_wall_s, 0.0, low_open=True)
            )
        if self.linear_solver not in LINEAR_SOLVERS:
            raise ValueError(
                f"linear_solver = {self.linear_solver!r} is not known; admissible: "
                f"{', '.join(LINEAR_SOLVERS)}"
            )
        if self.jacobian not in JACOBIANS:
            raise ValueError(
                f"jacobian = {self.jacobian!r} is not known; admissible: {', '.join(JACOBIANS)}"
            )


class _Counters:
    """Residual/Jacobian calls and step attempts, seen from the callbacks."""

    def __init__(self) -> None:
        self.residual_evals = 0
        self.jacobian_evals = 0
        self.nonlinear_iters = 0
        self.conv_failures = 0
        self.error_test_failures = 0
        self.stepping = False
        self._t_attempt: float | None = None
        self._accepted = True
        self._since_jac = 0

    def on_residual(self, t: float) -> None:
        self.residual_evals += 1
        if not self.stepping:
            return
        self.nonlinear_iters += 1
        if t != self._t_attempt:
            if not self._accepted:
                if self._since_jac >= MAX_NONLIN_ITERS:
                    self.conv_failures += 1
                else:
                    self.error_test_failures += 1
            self._t_attempt = t
            self._accepted = False
            self._since_jac = 0
        self._since_jac += 1

    def on_jacobian(self) -> None:
        self.jacobian_evals += 1
        self._since_jac = 0

    def on_step(self, t: float) -> None:
        if t == self._t_attempt:
            self._accepted = True


def _linear_solver(options: IDAOptions, model) -> str:
    if options.linear_solver != "auto":
        return options.linear_solver
    return "band" if model.size**2 * 8 <= BAND_TEMPLATE_MAX_BYTES else "sparse"


def solve_ida(
    problem: Problem,
    t_end: float,
    options: IDAOptions | None = None,
    *,
    t_eval=None,
    dt_out: float | None = None,
    progress: ProgressCallback | None = None,
    clock: WallClock | None = None,
) -> Solution:
    """Integrate the problem with IDA from its consistent start to ``t_end``.

    Parameters
    ----------
    problem : Problem
        From :func:`artery_dae.problem.build_problem`.
    t_end : float
        Final time (> t0).
    options : IDAOptions
    t_eval : array, optional
        Output times in [t0, t_end], strictly increasing. Default: see dt_out.
    dt_out : float, optional
        Spacing of the output times when ``t_eval`` is not given; default
        (t_end - t0) / 1000.
    progress : callable(t, t_end, steps), optional
        Called about every 0.5 s of wall time.
    clock : callable() -> float, optional
        The wall clock (seconds) that ``max_wall_s``, ``stats["wall_s"]`` and
        the progress reports read; default ``time.perf_counter``.

    Returns
    -------
    Solution

    Raises
    ------
    ValueError
        Bad output times, or arguments of the wrong kind (a problem not from
        build_problem, options not an IDAOptions, a progress that is not
        callable).
    SolverFailure
        IDA's error flags (and scikit-sundae's errors), a non-finite
        residual, y or y', the step budget or the wall-clock limit; carries
        the partial solution up to the last good output time.
    RunInterrupted
        A KeyboardInterrupt during the integration (itself a
        KeyboardInterrupt, not an Exception), with the partial solution.
    """
    options = IDAOptions() if options is None else options
    check_run_arguments(problem, options, IDAOptions, progress)
    model = problem.model
    t0 = problem.t0
    t_out = output_times(t0, t_end, t_eval, dt_out)
    t_end = float(t_out[-1]) if t_eval is not None else float(t_end)
    linsolver = _linear_solver(options, model)
    counters = _Counters()

    def resfn(t, y, yp, res):
        counters.on_residual(t)
        model.residual(t, y, yp, res)
        if not np.isfinite(res).all():
            raise NonFiniteError(f"non-finite residual at t = {t:.6g}")

    kwargs = dict(
        algebraic_idx=model.algebraic_idx,
        rtol=options.rtol,
        atol=options.atol,
        max_order=options.max_order,
        max_num_steps=10**9,
        max_nonlin_iters=MAX_NONLIN_ITERS,
        linsolver=linsolver,
    )
    if options.jacobian == "analytic":
        rows, cols = model.rows, model.cols

        if linsolver == "sparse":
            def jacfn(t, y, yp, res, cj, JJ):
                counters.on_jacobian()
                JJ[:] = model.iteration_matrix(t, y, yp, cj)

            kwargs["sparsity"] = model.sparsity()
        else:
            def jacfn(t, y, yp, res, cj, JJ):
                counters.on_jacobian()
                JJ[rows, cols] = model.iteration_matrix(t, y, yp, cj)

        kwargs["jacfn"] = jacfn
    elif linsolver == "sparse":
        kwargs["sparsity"] = model.sparsity()
    if linsolver == "band":
        kwargs.update(lband=model.lband, uband=model.uband)

    record = {**asdict(options), "linear_solver_used": linsolver}
    Y = output_buffer(t_out.size, model.size)
    clock = Clock(progress, clock)
    k = 0
    steps = 0
    t = t0
    last_njev = 0
    failure = None
    interrupted = False
    with np.errstate(all="ignore"), warnings.catch_warnings():
        # scikit-sundae warns that its own coloured finite-difference Jacobian
        # is unused when a sparsity pattern comes with a jacfn: that is intended.
        warnings.filterwarnings("ignore", "Custom sparse Jacobian", UserWarning)
        try:
            solver = sun.ida.IDA(resfn, **kwargs)
            solver.init_step(t0, problem.y0, problem.yp0)
            while k < t_out.size and t_out[k] <= t0:
                Y[k] = problem.y0
                k += 1
            counters.stepping = True
            while t < t_end and failure is None:
                try:
                    r = solver.step(t_end, method="onestep", tstop=t_end)
                except NonFiniteError as exc:
                    failure = str(exc)
                    break
                except RuntimeError as exc:  # scikit-sundae's own error messages
                    failure = f"IDA: {exc}"
                    break
                if not r.success:
                    failure = f"IDA flag {r.status}: {r.message}"
                    break
                if r.t == t:
                    # After an interpolated output IDA's next one-step call returns
                    # the same internal time again without stepping.
                    continue
                bad = first_non_finite(y=r.y, yp=r.yp)
                if bad is not None:
                    failure = f"non-finite {bad} at t = {r.t:.6g}"
                    break
                steps += 1
                t = r.t
                last_njev = r.njev
                counters.on_step(t)
                while k < t_out.size and t_out[k] <= t:
                    row = r.y if t_out[k] == t else solver.step(t_out[k], method="normal").y
                    if not np.isfinite(row).all():
                        failure = f"non-finite interpolated y at t = {t_out[k]:.6g}"
                        break
                    Y[k] = row
                    k += 1
                if failure is not None or t >= t_end:
                    break
                if steps >= options.max_steps:
                    failure = f"step budget max_steps = {options.max_steps} exhausted"
                elif options.max_wall_s is not None and clock.wall() > options.max_wall_s:
                    failure = f"wall-clock limit max_wall_s = {options.max_wall_s:g} s reached"
                else:
                    clock.tick(t, t_end, steps)
        except KeyboardInterrupt:
            interrupted = True
            failure = "interrupted (KeyboardInterrupt)"
    analytic = options.jacobian == "analytic"
    # With SUNDIALS' difference-quotient Jacobian its extra residual calls
    # cannot be told from Newton iterations: those counts are not measurable.
    stats = {
        "steps": steps,
        "residual_evals": counters.residual_evals,
        "jacobian_evals": counters.jacobian_evals if analytic else int(last_njev),
        "nonlinear_iters": counters.nonlinear_iters if analytic else None,
        "nonlinear_conv_failures": counters.conv_failures if analytic else None,
        "error_test_failures": counters.error_test_failures if analytic else None,
        "cpu_s": clock.cpu(),
        "wall_s": clock.wall(),
        "t_reached": t,
    }
    if failure is not None:
        partial = make_solution(problem, t_out[:k], Y[:k], "ida", record, stats, False, failure)
        raise (RunInterrupted if interrupted else SolverFailure)(failure, partial, t, stats)
    return make_solution(problem, t_out, Y, "ida", record, stats)
