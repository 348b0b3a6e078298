"""artery_dae: pulse and pressure waves in a deformable artery as an index-1 DAE.

The model is G. Pontrelli's (*Nonlinear problems in arterial flows*): a 1D
cross-section-averaged fluid coupled to a nonlinear viscoelastic membrane,
discretised on the paper's staggered grid and integrated by SUNDIALS IDA.

Quick use::

    import artery_dae as ad
    sol = ad.simulate(ad.PhysicalParameters(c=50, gamma=2), ad.GridParameters(n=200),
                      t_end=10.0)
    sol.R_mid          # R(1, t)
    sol.save("run.npz")
"""

from __future__ import annotations

from .params import GridParameters, PhysicalParameters
from .scenarios import T0, InitialStateError, Problem, Scenario, build_problem
from .solution import RunInterrupted, Solution, SolverFailure
from .solvers import METHODS, IDAOptions, TrapezoidOptions, solve_ida, solve_trapezoid
from .solvers.base import ProgressCallback, output_times
from .solvers.trapezoid import step_count


def simulate(
    physics: PhysicalParameters | None = None,
    grid: GridParameters | None = None,
    scenario: Scenario | None = None,
    *,
    t_end: float = 10.0,
    method: str = "ida",
    options=None,
    t_eval=None,
    dt_out: float | None = None,
    progress: ProgressCallback | None = None,
) -> Solution:
    """Build the problem and integrate it: the whole pipeline in one call.

    Parameters
    ----------
    physics, grid, scenario :
        Defaults: c = 50, gamma = 2, inviscid; n = 200; relaxation (3.6)
        from the viscous steady flow with dp = 1.
    t_end : float
        Final time, default 10.
    method : str
        A key of :data:`METHODS`: "ida" (default) or "trapezoid".
    options :
        The method's options object: :class:`IDAOptions` for "ida",
        :class:`TrapezoidOptions` for "trapezoid".
    t_eval, dt_out, progress :
        See :func:`artery_dae.solvers.ida.solve_ida`.

    Raises
    ------
    ValueError
        Bad parameters or options, checked before the problem is built
        (output times, the trapezoid's step count, the method's options).
    InitialStateError
        No steady initial state or consistent start.
    SolverFailure
        The integration failed; ``.partial`` holds what was computed.
    RunInterrupted
        Ctrl-C during the integration: a KeyboardInterrupt (not an Exception)
        that carries the partial solution like SolverFailure.
    """
    if not isinstance(method, str) or method not in METHODS:
        raise ValueError(f"method = {method!r} is not known; admissible: {', '.join(METHODS)}")
    options_type, solve = METHODS[method]
    if options is None:
        options = options_type()
    elif not isinstance(options, options_type):
        raise ValueError(
            f"options = {type(options).__name__}(...) do not belong to method {method!r}; "
            f"admissible: options of type {options_type.__name__}"
        )
    t_out = output_times(T0, t_end, t_eval, dt_out)
    if method == "trapezoid":
        step_count(float(t_out[-1]) - T0, options)
    problem = build_problem(physics, grid, scenario)
    return solve(problem, t_end, options, t_eval=t_eval, dt_out=dt_out, progress=progress)


__all__ = [
    "GridParameters", "IDAOptions", "InitialStateError", "METHODS", "PhysicalParameters",
    "Problem", "RunInterrupted", "Scenario", "Solution", "SolverFailure", "TrapezoidOptions",
    "build_problem", "simulate", "solve_ida", "solve_trapezoid",
]
