"""Time integrators on the same residual; each returns a Solution.

:data:`METHODS` is the one table of them: each :class:`SolverMethod` declares its name,
its display name, its own option fields, its options class and its solve function. The
run specification (:mod:`artery_dae.spec`), :class:`~artery_dae.run.Run` and the CLI
read it; none of them names a method.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from .ida import IDAOptions, ToleranceWarning, solve_ida
from .trapezoid import TrapezoidOptions, solve_trapezoid, step_count

#: The option fields every method has (a field of its options class and of RunSpec).
COMMON_OPTION_FIELDS = ("max_steps", "max_wall_s")


@dataclass(frozen=True)
class SolverMethod:
    """One time integrator of :data:`METHODS`.

    Attributes
    ----------
    name : str
        Its key: ``RunSpec.method``, ``--method``, ``Solution.method``.
    display_name : str
        Its name in a sentence ("IDA reached t = 10 in 3120 steps").
    fields : tuple of str
        Its own options, besides :data:`COMMON_OPTION_FIELDS`: fields of its options class
        and of :class:`~artery_dae.spec.RunSpec`, which a run of another method must leave
        at their defaults.
    options_class : type
        Its options (a frozen dataclass, validated on construction).
    solve : callable
        ``solve(problem, t_end, options, *, t_eval, dt_out, progress, clock,
        sensitivities) -> Solution``.
    check_span : callable or None
        ``check_span(t_end - t0, options)`` refuses (ValueError) a span the options cannot
        cover, before anything is built (the trapezoid's step budget); None: nothing to
        check.
    """

    name: str
    display_name: str
    fields: tuple[str, ...]
    options_class: type
    solve: Callable[..., Any]
    check_span: Callable[[float, Any], object] | None = None


#: method name -> SolverMethod; the default first.
METHODS: dict[str, SolverMethod] = {
    m.name: m for m in (
        SolverMethod("ida", "IDA", ("rtol", "atol", "max_order"), IDAOptions, solve_ida),
        SolverMethod("trapezoid", "The trapezoidal rule", ("dt",), TrapezoidOptions,
                     solve_trapezoid, check_span=step_count),
    )
}


def solver_method(name: object) -> SolverMethod:
    """The entry of :data:`METHODS` called ``name``.

    Raises
    ------
    ValueError
        ``name`` is not a method, naming the admissible ones.
    """
    if not isinstance(name, str) or name not in METHODS:
        raise ValueError(f"method = {name!r} is not known; admissible: {', '.join(METHODS)}")
    return METHODS[name]


__all__ = ["COMMON_OPTION_FIELDS", "METHODS", "IDAOptions", "SolverMethod", "ToleranceWarning",
           "TrapezoidOptions", "solve_ida", "solve_trapezoid", "solver_method"]
