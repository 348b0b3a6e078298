"""The time integrators' options and the data of their method table, without the integrators.

What a run specification (:mod:`artery_dae.spec`) reads of the methods: their names, their
option fields and options classes (validated on construction), the default output
spacing and the parameters a run's sensitivities can be of. :mod:`artery_dae.solvers`
adds each method's solve function to make :data:`~artery_dae.solvers.METHODS`; this
module imports none of the solvers (nor the problem), so the specification loads no driver.
"""

from __future__ import annotations

from dataclasses import dataclass

from .params import check_bool, check_int, check_range
from .scenarios import sensitivity_parameters

#: The option fields every method has (a field of its options class and of RunSpec).
COMMON_OPTION_FIELDS = ("max_steps", "max_wall_s")
#: The default spacing of the output times of a run (:class:`~artery_dae.run.Run`,
#: :func:`~artery_dae.run.simulate`, ``RunSpec.dt_out``, ``--dt-out``): at most the run's
#: span, and none when output times are listed (:func:`~artery_dae.solvers.base.run_dt_out`).
DT_OUT = 0.01
#: The parameters whose sensitivities a run can compute (from the declarations).
SENSITIVITY_PARAMETERS = tuple(sensitivity_parameters())
LINEAR_SOLVERS = ("auto", "band", "sparse", "dense")
JACOBIANS = ("analytic", "finite-difference")
OUTPUT_MODES = ("normal", "onestep")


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
        Largest BDF order, 1..5. Default 5. With sensitivities 4 takes 21 to 43 % fewer
        steps on the default case (BDF5 is unstable on its damped oscillatory modes;
        ``docs/sensitivities.md``).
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
    algebraic_atol : "auto", "same" or float
        Absolute tolerance of the algebraic unknowns (p, and S when gamma = 0),
        which scikit-sundae keeps in IDA's local error test (no
        ``IDASetSuppressAlg``). "auto" (default): ``max(atol, 100 delta_i)``
        for each algebraic unknown whose round-off delta_i at the start
        (:func:`algebraic_round_off`) satisfies 100 delta_i >= rtol |y_i|,
        ``atol`` for the others. At the default rtol 1e-6 no component
        qualifies up to n ~ 10^4 (the run is that of a scalar atol); at rtol
        1e-9 and below it keeps the round-off of p (from the cancellation in
        the radial equilibrium, growing like n^2) out of the error test.
        "same": ``atol`` (the behaviour before this option). A float: that
        value for every algebraic unknown.
    output_mode : {"normal", "onestep"}
        How IDA is called (see :mod:`artery_dae.solvers.ida`): "normal" once
        per output time (default, faster), "onestep" once per internal step
        (steps read from IDA, y and y' checked at every step; a cross-check
        of the normal mode, whose outputs and counts it reproduces exactly).
    sensitivity_error_control : bool
        With sensitivities (``docs/sensitivities.md``): True (default, as IDAS's
        ``IDASetSensErrCon``) keeps the differential sensitivities in IDA's local
        error test, with rtol and atol / |theta|; False takes them out (and out of the
        Newton convergence test, which reads the same weights in IDA): the steps are
        then nearly the plain run's, and the sensitivities only as accurate as that
        step sequence and the state's Newton iterations make them.
    sensitivity_atol_factor : float
        With sensitivities: their absolute tolerances are this factor times IDAS's
        estimated ones, atol / |theta_i| (as ``IDASensSVtolerances`` would set them), > 0.
        Default 1. A larger factor buys steps with accuracy of the sensitivities
        only (the state's tolerances are unchanged): 100 brings the default case's
        steps to within 25 % of the plain run's, the sensitivities then good to about
        1e-3 of their size (``docs/sensitivities.md``).
    """

    rtol: float = 1e-6
    atol: float = 1e-8
    max_order: int = 5
    max_steps: int = 5_000_000
    max_wall_s: float | None = None
    linear_solver: str = "auto"
    jacobian: str = "analytic"
    output_mode: str = "normal"
    algebraic_atol: str | float = "auto"
    sensitivity_error_control: bool = True
    sensitivity_atol_factor: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "rtol", check_range("rtol", self.rtol, 1e-14, 1e-2))
        object.__setattr__(self, "atol", check_range("atol", self.atol, 0.0, low_open=True))
        object.__setattr__(self, "max_order", check_int("max_order", self.max_order, 1, 5))
        object.__setattr__(self, "max_steps", check_int("max_steps", self.max_steps, 1))
        if self.max_wall_s is not None:
            object.__setattr__(
                self, "max_wall_s", check_range("max_wall_s", self.max_wall_s, 0.0, low_open=True)
            )
        check_bool("sensitivity_error_control", self.sensitivity_error_control)
        object.__setattr__(self, "sensitivity_atol_factor", check_range(
            "sensitivity_atol_factor", self.sensitivity_atol_factor, 0.0, low_open=True))
        if isinstance(self.algebraic_atol, str):
            if self.algebraic_atol not in ("auto", "same"):
                raise ValueError(f"algebraic_atol = {self.algebraic_atol!r} is not known; "
                                 "admissible: 'auto', 'same' or a float > 0")
        else:
            object.__setattr__(self, "algebraic_atol", check_range(
                "algebraic_atol", self.algebraic_atol, 0.0, low_open=True))
        for name, known in (("linear_solver", LINEAR_SOLVERS), ("jacobian", JACOBIANS),
                            ("output_mode", OUTPUT_MODES)):
            value = getattr(self, name)
            if not isinstance(value, str) or value not in known:
                raise ValueError(
                    f"{name} = {value!r} is not known; admissible: {', '.join(known)}"
                )


@dataclass(frozen=True)
class TrapezoidOptions:
    """Options of the trapezoidal solver.

    Parameters
    ----------
    dt : float
        Time step, > 0 and at most t_end - t0. The run takes
        ceil((t_end - t0) / dt) equal steps (so the last one lands on t_end).
        Paper: 1e-3.
    rtol, atol : float
        Weights of the Newton convergence test, 1 / (rtol |y| + atol);
        rtol in [1e-14, 1e-2]. Defaults 1e-10 and 1e-12 (well below the
        truncation error of any useful dt).
    max_newton_iters : int
        Newton corrections per attempt (refreshing the matrix is not one),
        2..100; after that the reused-matrix attempt gives way to damped full
        Newton, and a full-Newton attempt fails the step.
    max_steps : int
        Step budget; a run that needs more steps is refused before starting.
    max_wall_s : float or None
        Wall-clock limit in seconds, or None.
    """

    dt: float = 1e-3
    rtol: float = 1e-10
    atol: float = 1e-12
    max_newton_iters: int = 10
    max_steps: int = 10_000_000
    max_wall_s: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "dt", check_range("dt", self.dt, 0.0, low_open=True))
        object.__setattr__(self, "rtol", check_range("rtol", self.rtol, 1e-14, 1e-2))
        object.__setattr__(self, "atol", check_range("atol", self.atol, 0.0, low_open=True))
        object.__setattr__(
            self, "max_newton_iters", check_int("max_newton_iters", self.max_newton_iters, 2, 100)
        )
        object.__setattr__(self, "max_steps", check_int("max_steps", self.max_steps, 1))
        if self.max_wall_s is not None:
            object.__setattr__(
                self, "max_wall_s", check_range("max_wall_s", self.max_wall_s, 0.0, low_open=True)
            )


@dataclass(frozen=True)
class MethodOptions:
    """The data of one time integrator of :data:`~artery_dae.solvers.METHODS` (its entry
    there, a :class:`~artery_dae.solvers.SolverMethod`, adds the solve function).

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
    """

    name: str
    display_name: str
    fields: tuple[str, ...]
    options_class: type


#: method name -> MethodOptions; the default first.
METHOD_OPTIONS: dict[str, MethodOptions] = {
    m.name: m for m in (
        MethodOptions("ida", "IDA", ("rtol", "atol", "max_order"), IDAOptions),
        MethodOptions("trapezoid", "The trapezoidal rule", ("dt",), TrapezoidOptions),
    )
}


def method_options(name: object) -> MethodOptions:
    """The entry of :data:`METHOD_OPTIONS` called ``name``.

    Raises
    ------
    ValueError
        ``name`` is not a method, naming the admissible ones.
    """
    if not isinstance(name, str) or name not in METHOD_OPTIONS:
        raise ValueError(
            f"method = {name!r} is not known; admissible: {', '.join(METHOD_OPTIONS)}")
    return METHOD_OPTIONS[name]
