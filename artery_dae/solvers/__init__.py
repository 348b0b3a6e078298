"""Time integrators on the same residual; each returns a Solution.

:data:`METHODS` is the one table of them: each :class:`SolverMethod` declares its name,
its display name, its own option fields, its options class and its solve function.
:class:`~artery_dae.run.Run` and the CLI read it, the run specification
(:mod:`artery_dae.spec`) its data (names, option fields, options classes:
:data:`artery_dae.solver_options.METHOD_OPTIONS`, without loading the integrators); none
of them names a method.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..solver_options import (
    COMMON_OPTION_FIELDS,
    METHOD_OPTIONS,
    IDAOptions,
    MethodOptions,
    TrapezoidOptions,
    method_options,
)
from .ida import ToleranceWarning, solve_ida
from .trapezoid import solve_trapezoid, step_count


@dataclass(frozen=True)
class SolverMethod(MethodOptions):
    """One time integrator of :data:`METHODS`: its data (name, display name, option fields
    and options class, :class:`~artery_dae.solver_options.MethodOptions`) and its solve.

    Attributes
    ----------
    solve : callable
        ``solve(problem, t_end, options, *, t_eval, dt_out, progress, clock,
        sensitivities) -> Solution``.
    check_span : callable or None
        ``check_span(t_end - t0, options)`` refuses (ValueError) a span the options cannot
        cover, before anything is built (the trapezoid's step budget); None: nothing to
        check.
    """

    solve: Callable[..., Any]
    check_span: Callable[[float, Any], object] | None = None


def _method(name: str, solve: Callable[..., Any],
            check_span: Callable[[float, Any], object] | None = None) -> SolverMethod:
    data = METHOD_OPTIONS[name]
    return SolverMethod(data.name, data.display_name, data.fields, data.options_class, solve,
                        check_span)


#: method name -> SolverMethod; the default first (the order of METHOD_OPTIONS).
METHODS: dict[str, SolverMethod] = {
    m.name: m for m in (
        _method("ida", solve_ida),
        _method("trapezoid", solve_trapezoid, check_span=step_count),
    )
}
assert tuple(METHODS) == tuple(METHOD_OPTIONS)


def solver_method(name: object) -> SolverMethod:
    """The entry of :data:`METHODS` called ``name``.

    Raises
    ------
    ValueError
        ``name`` is not a method, naming the admissible ones.
    """
    return METHODS[method_options(name).name]


__all__ = ["COMMON_OPTION_FIELDS", "METHODS", "IDAOptions", "SolverMethod", "ToleranceWarning",
           "TrapezoidOptions", "solve_ida", "solve_trapezoid", "solver_method"]
