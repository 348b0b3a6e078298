"""SUNDIALS IDA (variable-order, variable-step BDF) through scikit-sundae, as a stepper.

scikit-sundae 1.2 exposes only the residual and Jacobian counts of IDA.  The
other statistics, and the limits, are read from the residual callback: a
step attempt starts when the residual is evaluated at a new time.  A new
attempt at a later time than the previous one means the previous one was
accepted (a step is counted, and the driver checks its limits there: it
stops IDA by raising from the callback); at an earlier time, the previous
attempt failed.  An attempt whose step() call returns was accepted.  With a
user Jacobian every residual call during stepping is one Newton iteration
(SUNDIALS' Newton solver evaluates F once per iteration, starting at the
predictor).  A failed attempt whose last Newton sequence (since the last
Jacobian evaluation) used ``max_nonlin_iters`` residual calls is counted as
a convergence failure, any other as an error-test failure.  This split is
inferred, not read from IDA; an attempt that converged in exactly
``max_nonlin_iters`` iterations and then failed the error test is miscounted
as a convergence failure.  With ``jacobian="finite-difference"`` SUNDIALS'
own difference-quotient calls are indistinguishable from Newton iterations:
those counts are then None, and the Jacobian count is scikit-sundae's.

Output modes (``IDAOptions.output_mode``):

- "normal" (default): one ``step(t_out, "normal")`` per output time, IDA
  stepping internally up to it (the first call is one internal step toward
  t_end, so that IDA picks its first step size as in one-step mode).
- "onestep": one ``step(t_end, "onestep")`` per internal step plus one
  interpolating call per output time: the step times come from IDA's returns
  and y, y' are checked at every step, not only at the outputs.  On the
  default run 4 760 step() calls against 1 001 and about 14 % more solve
  time (``validation/driver_speed.py``), with bit-identical outputs and
  counts (tested): the reference the inference of the normal mode is
  checked against.

Either way the outputs are IDA's own interpolant inside its last step (no
extra steps), so the output times never change the integration.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..problem import Problem
from ..solution import Solution
from ..solver_options import IDAOptions
from .base import NonFiniteError, ProgressCallback, WallClock, first_non_finite
from .driver import drive
from .stepper import Counters, StepFailure, Stepper

#: "auto" uses the band solver while scikit-sundae's full N x N Jacobian
#: template (which it hands to a band ``jacfn``) stays below this size.
BAND_TEMPLATE_MAX_BYTES = 256 * 2**20
MAX_NONLIN_ITERS = 4  # SUNDIALS' default, set explicitly so the statistics can rely on it
#: "auto" algebraic atol: this many times the round-off of each algebraic unknown
#: (:func:`algebraic_round_off`), where that exceeds ``atol``.
ALGEBRAIC_ATOL_FACTOR = 100.0
#: The atol that takes the algebraic sensitivities out of IDA's error test.
SUPPRESSED_ATOL = 1e20


class _Attempts:
    """Step attempts seen from the residual and Jacobian callbacks (see the module's text)."""

    def __init__(self, stepper: IDAStepper) -> None:
        self.stepper = stepper
        self.counters = stepper.counters
        self.stepping = False
        self.t_attempt: float | None = None
        self.pending = False  # an attempt neither accepted nor failed yet
        self.since_jac = 0

    def on_residual(self, t: float) -> None:
        c = self.counters
        if self.stepping and t != self.t_attempt:
            if self.pending:
                if t > self.t_attempt:
                    self.stepper._accept(self.t_attempt)
                elif c.nonlinear_conv_failures is None:
                    pass  # finite-difference Jacobian: the kind of failure is unknown
                elif self.since_jac >= MAX_NONLIN_ITERS:
                    c.nonlinear_conv_failures += 1
                else:
                    c.error_test_failures += 1
                self.pending = False
            # Before the attempt's first evaluation: the driver may stop the run here
            # (the evaluation is then not made, nor counted).
            self.stepper._begin_step()
            self.t_attempt = t
            self.pending = True
            self.since_jac = 0
        c.residual_evals += 1
        if self.stepping:
            if c.nonlinear_iters is not None:
                c.nonlinear_iters += 1
            self.since_jac += 1

    def on_jacobian(self) -> None:
        self.counters.jacobian_evals += 1
        self.since_jac = 0

    def on_return(self, t: float) -> None:
        """step() returned successfully: its last attempt, if any, was accepted (at ``t``)."""
        if self.pending:
            self.pending = False
            self.stepper._accept(t)


def algebraic_round_off(model, y: np.ndarray, yp: np.ndarray) -> np.ndarray:
    """Round-off of each algebraic unknown from the rounding of its own equation.

    delta_i = eps sum_j |dF_i/dy_j y_j| / |dF_i/dy_i| for the algebraic rows i
    (in ``model.algebraic_idx`` order): the componentwise condition of row i
    (the size of the terms that cancel in it) over the coefficient of its own
    unknown. For p in the radial equilibrium (P) the terms are O(p_ref) and
    T1 R / dx^2, so delta grows like n^2 (about 1.7e-11 at n = 200 and
    9.5e-10 at n = 1600 in the median on the default case).

    Parameters
    ----------
    model : SemiDiscreteDAE
    y, yp : ndarray
        The state (the consistent start) and its rate.

    Returns
    -------
    ndarray
        delta_i >= 0, one per algebraic unknown (0 where the row has no
        diagonal coefficient).
    """
    J_y, _ = model.jacobian_values(0.0, y, yp)
    size = np.zeros(model.size)
    np.add.at(size, model.rows, np.abs(J_y * y[model.cols]))
    diag = np.zeros(model.size)
    on = model.rows == model.cols
    diag[model.rows[on]] = np.abs(J_y[on])
    a = model.algebraic_idx
    with np.errstate(divide="ignore", invalid="ignore"):
        delta = np.where(diag[a] > 0, np.finfo(float).eps * size[a] / diag[a], 0.0)
    return delta


def component_atol(options: IDAOptions, model, y: np.ndarray,
                   yp: np.ndarray) -> float | np.ndarray:
    """The atol handed to IDA: ``options.atol``, or a vector if an algebraic one differs.

    A scalar whenever every component gets ``atol`` (so that the runs where the
    algebraic atol is not raised are those of a scalar atol).
    """
    alg = options.algebraic_atol
    a = model.algebraic_idx
    if alg == "same" or a.size == 0:
        return options.atol
    if alg == "auto":
        # Raised only where the round-off comes within ALGEBRAIC_ATOL_FACTOR of the
        # component's relative tolerance: elsewhere (every component of the default
        # run, rtol 1e-6) the error test is that of a scalar atol, bit for bit.
        floor = ALGEBRAIC_ATOL_FACTOR * algebraic_round_off(model, y, yp)
        near = floor >= options.rtol * np.abs(y[a])
        values = np.where(near, np.maximum(options.atol, floor), options.atol)
    else:
        values = np.full(a.size, float(alg))
    if np.all(values == options.atol):
        return options.atol
    atol = np.full(model.size, options.atol)
    atol[a] = values
    return atol


class ToleranceWarning(UserWarning):
    """The requested rtol is below IDA's round-off floor for this grid."""


#: The floor fitted to ``validation/floor.py`` (t in [0, 0.05], default case):
#: rtol_floor = K n^a eps, one (K, a) per treatment of the algebraic atol.
#: Least squares in log-log over n = 20, 50, 200, 800, 1600, 3200 (the measured floors
#: are within a factor 2 of the fit; the true cliff lies between a listed rtol and the next).
FLOOR_FIT = {"same": (3.1e3, 0.93), "auto": (2.4e3, 0.71)}


def tolerance_floor(problem: Problem, options: IDAOptions) -> float:
    """The smallest rtol at which IDA's step count stays within 3 times that at 1e-9.

    Estimated as K n^a eps with (K, a) from :data:`FLOOR_FIT` (fitted to the
    table of ``validation/floor.py``): with ``algebraic_atol="same"`` the
    round-off of p in the radial equilibrium, O(eps T1 / dx^2), sets it; with
    "auto" (or a float) that of the remaining components.

    Parameters
    ----------
    problem : Problem
    options : IDAOptions

    Returns
    -------
    float
        The estimated floor of rtol (deterministic: depends on n and the
        options only).
    """
    return floor_at(problem.grid.n, options.algebraic_atol)


def floor_at(n: int, algebraic_atol: str | float = "auto") -> float:
    """:func:`tolerance_floor` for a grid of ``n`` cells, before any problem is built."""
    mode = "same" if algebraic_atol == "same" else "auto"
    K, a = FLOOR_FIT[mode]
    return float(K * n ** a * np.finfo(float).eps)


def check_tolerance(problem: Problem, options: IDAOptions) -> str | None:
    """A warning text when ``options.rtol`` is below :func:`tolerance_floor`, else None."""
    floor = tolerance_floor(problem, options)
    if options.rtol >= floor:
        return None
    return (f"rtol = {options.rtol:.3g} is below IDA's round-off floor of about {floor:.3g} "
            f"at n = {problem.grid.n}: expect tens of times more steps for no gain in "
            f"accuracy; use rtol >= {floor:.3g} (docs/performance.md, the round-off floor)")


def _linear_solver(options: IDAOptions, size: int) -> str:
    """The linear solver for a system of ``size`` unknowns (the augmented size with
    sensitivities)."""
    if options.linear_solver != "auto":
        return options.linear_solver
    return "band" if size**2 * 8 <= BAND_TEMPLATE_MAX_BYTES else "sparse"


class IDAStepper(Stepper):
    """IDA on one problem: steps (inside scikit-sundae) and IDA's interpolant at outputs.

    Warns
    -----
    ToleranceWarning
        rtol below the round-off floor for this n (:func:`check_tolerance`),
        before any step.
    """

    method = "ida"
    options_type = IDAOptions

    def __init__(self, problem: Problem, t_end: float, options: IDAOptions) -> None:
        # Imported when an IDA stepper is made, not with the package: scikit-sundae loads
        # scipy.optimize and scipy.sparse (about 0.25 s), which ``artery-dae --help``, the
        # trapezoid and ``import artery_dae`` do not need. Here, before the driver starts
        # its clocks, so that the import is not counted as time stepping (cpu_s, wall_s,
        # max_wall_s).
        import sksundae

        self._sundae = sksundae
        super().__init__(problem, t_end, options)
        below = check_tolerance(problem, options)
        if below is not None:
            # 4: the caller of solve_ida (here < drive < solve_ida < caller).
            warnings.warn(below, ToleranceWarning, stacklevel=4)
        self.linsolver = _linear_solver(options, problem.model.size)
        self.analytic = options.jacobian == "analytic"
        if not self.analytic:
            self.counters = Counters(nonlinear_iters=None, nonlinear_conv_failures=None,
                                     error_test_failures=None, backtracks=None)
        else:
            self.counters = Counters(backtracks=None)
        self.attempts = _Attempts(self)
        self.solver = None
        self._last = None  # the last one-step result

    def record(self) -> dict:
        return {**super().record(), "linear_solver_used": self.linsolver}

    def enable_sensitivities(self, system) -> None:
        """IDA on the augmented system [y, s_1, ..., s_p] (``docs/sensitivities.md``): the
        residual of (S) per block, the state's iteration matrix on each diagonal block,
        the algebraic components and the atol (divided by pbar_i) repeated per block."""
        self.sens = system
        self.linsolver = _linear_solver(self.options, problem_size(self.problem, system))

    def start(self) -> None:
        """Create scikit-sundae's IDA and initialise it at the consistent start."""
        model = self.problem.model
        attempts = self.attempts

        sens = self.sens
        N = model.size
        blocks = 1 if sens is None else 1 + sens.p
        atol = component_atol(self.options, model, self.problem.y0, self.problem.yp0)
        y0, yp0 = self.problem.y0, self.problem.yp0

        if sens is None:
            def resfn(t, y, yp, res):
                attempts.on_residual(t)
                model.residual(t, y, yp, res)
                if not np.isfinite(res).all():
                    raise NonFiniteError(f"non-finite residual at t = {t:.6g}")
        else:
            p = sens.p

            def resfn(t, y, yp, res):
                attempts.on_residual(t)
                # The state's residual is the real part of the complex-step evaluation
                # of (S): one model residual per call fewer (docs/sensitivities.md).
                sens.residuals(t, y[:N], yp[:N], y[N:].reshape(p, N), yp[N:].reshape(p, N),
                               res[N:].reshape(p, N), state_out=res[:N])
                if not np.isfinite(res).all():
                    raise NonFiniteError(f"non-finite residual at t = {t:.6g}")

            base = np.broadcast_to(np.asarray(atol, dtype=float), (N,))
            factor = self.options.sensitivity_atol_factor
            atol = np.concatenate([base, *(factor * base / b for b in sens.pbar)])
            # The algebraic sensitivities (of p, and of S at gamma = 0) out of the error
            # test, as IDASetSuppressAlg would take them out (docs/sensitivities.md):
            # with them in, the test failed at every step size near t = 0.
            for i in range(p):
                atol[(i + 1) * N + model.algebraic_idx] = SUPPRESSED_ATOL
            if not self.options.sensitivity_error_control:
                atol[N:] = SUPPRESSED_ATOL
            y0 = np.concatenate([y0, sens.S0.ravel()])
            yp0 = np.concatenate([yp0, sens.SP0.ravel()])

        kwargs = dict(
            algebraic_idx=np.concatenate([model.algebraic_idx + k * N for k in range(blocks)]),
            rtol=self.options.rtol,
            atol=atol,
            max_order=self.options.max_order,
            max_num_steps=10**9,
            max_nonlin_iters=MAX_NONLIN_ITERS,
            linsolver=self.linsolver,
        )
        if self.analytic:
            # With sensitivities: the state's iteration matrix on each diagonal block
            # (the state's rows and columns of y, as IDAS's simultaneous corrector).
            rows = np.concatenate([model.rows + k * N for k in range(blocks)])
            cols = np.concatenate([model.cols + k * N for k in range(blocks)])

            def values(t, y, yp, cj):
                v = model.iteration_matrix(t, y[:N], yp[:N], cj)
                return v if blocks == 1 else np.tile(v, blocks)  # no copy in a plain run

            if self.linsolver == "sparse":
                def jacfn(t, y, yp, res, cj, JJ):
                    attempts.on_jacobian()
                    JJ[:] = values(t, y, yp, cj)

                kwargs["sparsity"] = block_sparsity(model, blocks)
            else:
                # Flat positions in the dense (N blocks)^2 template: np.put is about 15 to 60
                # times faster than the 2-D fancy assignment JJ[rows, cols] here (0.25 ms
                # against 0.017 ms at n = 200, 4.4 ms against 0.07 ms with p = 3).
                flat = rows * (N * blocks) + cols

                def jacfn(t, y, yp, res, cj, JJ):
                    attempts.on_jacobian()
                    np.put(JJ, flat, values(t, y, yp, cj))

            kwargs["jacfn"] = jacfn
        elif sens is not None:
            raise ValueError("jacobian = 'finite-difference' with sensitivities is refused: "
                             "the augmented system's Jacobian is the analytic blocks'; "
                             "admissible: jacobian = 'analytic'")
        elif self.linsolver == "sparse":
            kwargs["sparsity"] = model.sparsity()
        if self.linsolver == "band":
            kwargs.update(lband=model.lband, uband=model.uband)
        with warnings.catch_warnings():
            # scikit-sundae warns that its own coloured finite-difference Jacobian
            # is unused when a sparsity pattern comes with a jacfn: that is intended.
            warnings.filterwarnings("ignore", "Custom sparse Jacobian", UserWarning)
            self.solver = self._sundae.ida.IDA(resfn, **kwargs)
        self.solver.init_step(self.t0, y0, yp0)
        attempts.stepping = True

    def _call(self, t: float, method: str):
        """One step() call; IDA's and scikit-sundae's failures become StepFailure."""
        try:
            r = self.solver.step(t, method=method, tstop=self.t_end)
        except StepFailure:  # the driver's limits, raised from the residual
            raise
        except NonFiniteError as exc:
            raise StepFailure(str(exc)) from None
        except RuntimeError as exc:  # scikit-sundae's own error messages
            raise StepFailure(f"IDA: {exc}") from None
        if not r.success:
            raise StepFailure(f"IDA flag {r.status}: {r.message}")
        if not self.analytic:
            self.counters.jacobian_evals = int(r.njev)
        return r

    def _one_step(self) -> None:
        """One internal step toward t_end; y and y' checked there."""
        r = self._call(self.t_end, "onestep")
        if r.t == self.t:
            # After an interpolated output IDA's next one-step call returns the
            # same internal time again without stepping.
            return
        bad = first_non_finite(y=r.y, yp=r.yp)
        if bad is not None:
            raise StepFailure(f"non-finite {bad} at t = {r.t:.6g}")
        self.attempts.on_return(r.t)
        self._last = r

    def _advance_impl(self, t_out: float):
        y, yp = self._advance_augmented(t_out)
        if self.sens is None:
            return y, yp
        N = self.problem.model.size
        self.sens_out = np.array(y[N:]).reshape(self.sens.p, N)
        # The algebraic sensitivities are out of IDA's tests: their interpolant is not
        # controlled, so they are recomputed from the differential ones.
        self.sens.project_algebraic(t_out, y[:N], yp[:N], self.sens_out,
                                    yp[N:].reshape(self.sens.p, N))
        return y[:N], yp[:N]

    def _advance_augmented(self, t_out: float):
        if self.options.output_mode == "normal":
            if self._last is None:
                # IDA sizes its first step from the distance to tout: one step
                # toward t_end first, as in one-step mode, gives the same steps.
                self._one_step()
            if t_out == self.t == self._last.t:
                return self._last.y, self._last.yp
            r = self._call(t_out, "normal")
            self.attempts.on_return(self.attempts.t_attempt)
            if r.t == self.t_end:
                # IDA lands within round-off of tstop and reports tstop, as one-step
                # mode does.
                self.t = self.t_end
            return r.y, r.yp
        while self.t < t_out:
            self._one_step()
        if t_out == self.t:
            return self._last.y, self._last.yp
        r = self._call(t_out, "normal")
        return r.y, r.yp


def problem_size(problem: Problem, system=None) -> int:
    """Unknowns IDA integrates: the state's, times 1 + p with p sensitivities."""
    return problem.model.size * (1 + (0 if system is None else system.p))


def block_sparsity(model, blocks: int):
    """The sparsity pattern of ``blocks`` copies of the model's on the diagonal (CSC)."""
    import scipy.sparse as sp  # as in model.to_csc: only for the sparse solver

    return sp.block_diag([model.sparsity()] * blocks, format="csc")


def solve_ida(
    problem: Problem,
    t_end: float,
    options: IDAOptions | None = None,
    *,
    t_eval=None,
    dt_out: float | None = None,
    progress: ProgressCallback | None = None,
    clock: WallClock | None = None,
    sensitivities=(),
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
    sensitivities : tuple of str
        Parameters (c, c1, c3, gamma, dp, eps, St) whose forward sensitivities are
        integrated with the state, IDA on the augmented system
        (``docs/sensitivities.md``); ``Solution.sensitivities`` holds them, and
        ``stats["sensitivity_residual_evals"]`` counts their residuals.

    Returns
    -------
    Solution
        ``stats`` as listed in :mod:`artery_dae.solvers.driver` (backtracks
        None).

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
    return drive(IDAStepper, problem, t_end, options, t_eval=t_eval, dt_out=dt_out,
                 progress=progress, clock=clock, sensitivities=sensitivities)
