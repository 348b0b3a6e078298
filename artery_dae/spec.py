"""The run specification: every field of a run, flat, as plain data.

One schema for the command line (each field is a flag, ``--t-end``), the
TOML config files (each field a key, ``t_end = 5.0``) and the sweeps (a
:class:`RunSpec` is a sweep's case). A RunSpec is not validated when it is
built, so that a sweep holding a bad case still runs and reports it;
:func:`artery_dae.run.build_run` validates everything once and gives the
:class:`~artery_dae.run.Run` (the specification knows nothing of the run it becomes:
the data flow is specification -> run -> discretised problem -> driver -> Solution).

Fields by group (the paper's names where it has them):

- physics: c, gamma, p_ref, c1, c3, L, R_u, L_u, Re, allow_inadmissible_c,
  wall (:class:`~artery_dae.params.PhysicalParameters`);
- grid: n, layout (:class:`~artery_dae.params.GridParameters`);
- scenario: scenario, eps, St, end, dp, Re_initial, inflow, outflow, and the
  fields the end conditions declare (r_out, p_out, ...:
  :func:`~artery_dae.scenarios.end_parameters`; :class:`~artery_dae.scenarios.Scenario`);
- solver: method, rtol, atol, max_order (IDA), dt (trapezoid), max_steps,
  max_wall_s (both);
- output: t_end, dt_out;
- run: target_error (choose n and rtol for an error target, :mod:`artery_dae.targeted`),
  sensitivities (forward sensitivities to these parameters, ``docs/sensitivities.md``):
  what :func:`artery_dae.run.solve_spec` does besides the Run it builds.

The default output spacing is :data:`~artery_dae.solver_options.DT_OUT`, the default of
:class:`~artery_dae.run.Run` too: 0.01, cut to a shorter run's span; ``dt_out = None``
spaces the outputs by (t_end - t0) / 1000.
"""

from __future__ import annotations

import dataclasses
import numbers
from dataclasses import MISSING, asdict, dataclass, field, fields
from typing import Any

import numpy as np

from .declare import insert_fields
from .ends import ENDS, INFLOWS, OUTFLOWS
from .geometry import geometry_parameters
from .layouts import LAYOUTS
from .params import GridParameters, PhysicalParameters, shown
from .scenarios import SCENARIOS, Scenario, end_parameters, users
from .solver_options import (
    COMMON_OPTION_FIELDS,
    DT_OUT,
    METHOD_OPTIONS,
    SENSITIVITY_PARAMETERS,
    IDAOptions,
    TrapezoidOptions,
    method_options,
)
from .walls import WALL_LAWS, wall_parameters, wall_users

#: The fields read only under one choice of another field: (choosing field, choice) ->
#: the fields it reads. With another choice they must keep their defaults (they would be
#: ignored). The method's fields come from the method table, the end conditions' from
#: their declarations (:func:`choice_readers`).
CHOICE_FIELDS: dict[tuple[str, str], tuple[str, ...]] = {
    **{("method", name): entry.fields for name, entry in METHOD_OPTIONS.items()},
    ("scenario", "forced"): ("eps", "St", "end"),
}


def choice_readers() -> dict[str, list[tuple[str, str]]]:
    """Each field read only under some choices: name -> the (choosing field, choice) pairs
    that read it (``p_out`` -> outflow "resistance" and "windkessel")."""
    readers: dict[str, list[tuple[str, str]]] = {}
    for (chooser, choice), names in CHOICE_FIELDS.items():
        for name in names:
            readers.setdefault(name, []).append((chooser, choice))
    for name in end_parameters():
        readers.setdefault(name, []).extend(users(name))
    for name in wall_parameters():
        # A constant that every law declares (gamma) is read whatever the wall.
        laws = wall_users(name)
        if len(laws) < len(WALL_LAWS):
            readers.setdefault(name, []).extend(("wall", law) for law in laws)
    return readers
GROUPS = ("physics", "grid", "scenario", "solver", "output", "run")
#: The fields of group "run": what a run does besides the Run it builds.
RUN_FIELDS = ("target_error", "target_layouts", "sensitivities")


def _defaults(component: type) -> dict[str, Any]:
    """The defaults a component declares (its dataclass fields): a RunSpec field takes its
    default from there, so that each is written once."""
    return {f.name: f.default for f in fields(component) if f.default is not MISSING}


_PHYSICS, _GRID, _SCENARIO = (_defaults(PhysicalParameters), _defaults(GridParameters),
                              _defaults(Scenario))
_IDA, _TRAPEZOID = _defaults(IDAOptions), _defaults(TrapezoidOptions)


def _field(default: Any, group: str, help: str, kind: type, choices: tuple | None = None,
           aliases: tuple[str, ...] = (), dimension: str = "", sensitivity: bool = False,
           count: int = 0) -> Any:
    return field(default=default, metadata={"group": group, "help": help, "kind": kind,
                                            "choices": choices, "aliases": aliases,
                                            "dimension": dimension,
                                            "sensitivity": sensitivity, "count": count})


def _end_fields() -> dict[str, tuple[str, Any]]:
    """The RunSpec fields of the end conditions' declared parameters (default None)."""
    return {name: (f"{p.kind.__name__} | None",
                   _field(None, "scenario", p.help, p.kind, dimension=p.dimension,
                          sensitivity=p.sensitivity))
            for name, p in end_parameters().items()}


def _physics_fields() -> dict[str, tuple[str, Any]]:
    """The RunSpec fields of the wall laws' constants and the geometries' fields that the
    class does not write itself (default None: the law's or geometry's own)."""
    declared = {**wall_parameters(), **geometry_parameters()}
    return {name: (f"{p.kind.__name__} | None",
                   _field(None, "physics", p.help, p.kind, dimension=p.dimension,
                          sensitivity=p.sensitivity,
                          count=p.count if p.kind is tuple else 0))
            for name, p in declared.items()}


@dataclass(frozen=True)
@insert_fields("outflow", _end_fields())
@insert_fields("wall", _physics_fields())
class RunSpec:
    """The parameters of one run (nondimensional, as in the paper). See the module docstring.

    Numpy scalars are stored as Python numbers and a list of names as a tuple (a spec is
    hashable); nothing else is converted or checked until
    :func:`artery_dae.run.build_run`.
    """

    # physics
    c: float = _field(_PHYSICS["c"], "physics",
                      "wall parameter c of w = c (e^Q - 1) (5..1000)", float)
    gamma: float = _field(_PHYSICS["gamma"], "physics",
                          "wall viscosity gamma of (2.3) (0, or >= 1e-12)",
                          float)
    p_ref: float = _field(_PHYSICS["p_ref"], "physics",
                          "reference transmural pressure at the ends (3.6)",
                          float)
    c1: float = _field(_PHYSICS["c1"], "physics", "constant c1 of the exponent Q", float)
    c3: float = _field(_PHYSICS["c3"], "physics", "constant c3 of the exponent Q", float)
    L: float = _field(_PHYSICS["L"], "physics", "tube length", float)
    R_u: float = _field(_PHYSICS["R_u"], "physics",
                        "undeformed radius (the ends are held at R = 1)",
                        float)
    L_u: float | None = _field(_PHYSICS["L_u"], "physics",
                               "undeformed membrane length (default L)",
                               float)
    Re: float | None = _field(_PHYSICS["Re"], "physics", "Reynolds number of the run's friction "
                              "(default: inviscid, as in the paper)", float)
    allow_inadmissible_c: bool = _field(
        _PHYSICS["allow_inadmissible_c"], "physics",
        "accept any c > 0 outside the paper's admissible range 5..1000", bool)
    wall: str = _field(_PHYSICS["wall"], "physics", "wall law: the paper's exponential strain "
                       "energy, or its linearisation about the unstrained state (membranes), "
                       "or another family (docs/model.md, Wall families)", str,
                       tuple(WALL_LAWS))
    zeta: float = _field(_PHYSICS["zeta"], "physics", "velocity-profile exponent of the friction "
                         "-2 (zeta + 2) u / (Re R^2) (2: the paper's Poiseuille)", float)
    # grid
    n: int = _field(_GRID["n"], "grid", "number of cells (even, >= 4)", int)
    layout: str = _field(_GRID["layout"], "grid", "grid layout: velocity at the midpoints "
                         "(staggered), at the nodes (the paper's), or staggered with "
                         "fourth-order stencils (staggered4)",
                         str, tuple(LAYOUTS))
    # scenario
    scenario: str = _field(_SCENARIO["kind"], "scenario",
                           "end pressures: (3.6) relaxation or (3.7) forced", str, SCENARIOS)
    eps: float = _field(_SCENARIO["eps"], "scenario", "forcing amplitude (forced)", float)
    St: float = _field(_SCENARIO["St"], "scenario", "forcing Strouhal number (forced)", float,
                       aliases=("st",))
    end: str = _field(_SCENARIO["end"], "scenario", "forced end (forced)", str, ENDS)
    dp: float = _field(_SCENARIO["dp"], "scenario",
                       "pressure drop of the initial viscous steady flow",
                       float)
    Re_initial: float = _field(_SCENARIO["Re_initial"], "scenario",
                               "Reynolds number of the initial steady flow", float)
    inflow: str = _field(_SCENARIO["inflow"], "scenario", "condition at x = 0: the paper's "
                         "prescribed pressure, or another (docs/model.md, End conditions)",
                         str, tuple(INFLOWS))
    outflow: str = _field(_SCENARIO["outflow"], "scenario", "condition at x = L: the paper's "
                          "prescribed pressure, a resistance p = p_out + r_out Q, or another "
                          "(docs/model.md, End conditions)", str, tuple(OUTFLOWS))
    # solver
    method: str = _field("ida", "solver", "time integrator: SUNDIALS IDA (adaptive BDF) or "
                         "the fixed-step trapezoidal rule", str, tuple(METHOD_OPTIONS))
    rtol: float = _field(_IDA["rtol"], "solver", "IDA relative tolerance", float)
    atol: float = _field(_IDA["atol"], "solver", "IDA absolute tolerance", float)
    max_order: int = _field(_IDA["max_order"], "solver", "IDA's largest BDF order (1..5)", int)
    dt: float = _field(_TRAPEZOID["dt"], "solver", "trapezoid time step", float)
    max_steps: int | None = _field(None, "solver",
                                   "step budget (default: the method's)", int)
    max_wall_s: float | None = _field(None, "solver",
                                      "wall-clock limit of the time stepping, in seconds",
                                      float)
    # output
    t_end: float = _field(10.0, "output", "final time", float)
    dt_out: float | None = _field(DT_OUT, "output", "spacing of the output times (the "
                                  "default at most t_end; none: t_end / 1000)", float)
    # run
    target_error: float | None = _field(
        None, "run", "run with IDA only (converge and compare refuse it): choose n and rtol "
        "(atol = rtol / 100; --n, --rtol, --atol are refused with it) so that the estimated "
        "max over nodes and output times of |R - R_exact| is at most this; the summary gets "
        "error_estimate and chosen (artery_dae.targeted)", float)
    target_layouts: tuple[str, ...] | None = _field(
        None, "run", "with --target-error only: choose the layout too, between these (e.g. "
        "staggered staggered4; default: --layout's alone); a layout that refuses the case, "
        "or whose spectrum on the coarsest pilot has a growing grid-scale mode (staggered4 "
        "at small gamma on stiff walls), is left out with the reason in chosen.layouts",
        tuple, tuple(LAYOUTS))
    sensitivities: tuple[str, ...] | None = _field(
        None, "run", "run only (converge, compare and fit refuse it; not with "
        "--target-error): also integrate the forward sensitivities to these parameters; "
        "solution.npz holds them and summary.json gets max over t of |dR(L/2, t)/dtheta| "
        "and |dp(L/2, t)/dtheta| (docs/sensitivities.md)", tuple, SENSITIVITY_PARAMETERS)

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, np.generic):
                object.__setattr__(self, f.name, value.item())
            elif f.metadata.get("kind") is tuple and isinstance(value, list):
                object.__setattr__(self, f.name, tuple(value))

    # ------------------------------------------------------------------ data
    def to_dict(self) -> dict[str, Any]:
        """The fields as a JSON-able dict (``RunSpec(**d)`` gives the spec back)."""
        return asdict(self)

    def replace(self, **changes: Any) -> RunSpec:
        """A copy with some fields changed (of the same class: a subclass keeps its fields)."""
        return dataclasses.replace(self, **changes)

    def label(self) -> str:
        """A short id: c, gamma, n, scenario, then every field that is not its default.

        Example: ``"c=50,gamma=2,n=16,forced,t_end=0.1,St=1.2"``.
        """
        parts = [f"{name}={_fmt(getattr(self, name))}" for name in ("c", "gamma", "n")]
        parts.append(str(self.scenario))
        parts += [
            f"{f.name}={_fmt(getattr(self, f.name))}"
            for f in fields(self)
            if f.name not in ("c", "gamma", "n", "scenario")
            and getattr(self, f.name) != f.default
        ]
        return ",".join(parts)

    def unused_fields(self) -> dict[str, tuple[str, str]]:
        """The fields that this spec's choices leave unread: name -> (the choosing field,
        the first choice that would read it); e.g. ``eps`` -> ("scenario", "forced") in a
        relaxation run (:func:`choice_readers`)."""
        return {name: pairs[0] for name, pairs in choice_readers().items()
                if all(getattr(self, chooser) != choice for chooser, choice in pairs)}

    def check_unused(self) -> None:
        """Refuse a field that this spec's choices leave unread but which is not at its
        default: it would be ignored.

        Raises
        ------
        ValueError
            Naming the field, its value, the choice that reads it and the one made.
        """
        defaults = {f.name: f.default for f in fields(self)}
        for name, (chooser, choice) in self.unused_fields().items():
            value = getattr(self, name)
            if value != defaults[name]:
                raise ValueError(
                    f"{name} = {shown(value)} is an option of {chooser} {choice!r}, which "
                    f"{chooser} {getattr(self, chooser)!r} does not use; admissible: {name} "
                    f"at its default {defaults[name]!r}, or {chooser} = {choice!r}")

    # ------------------------------------------------------------ validation
    def physics(self) -> PhysicalParameters:
        """The physical parameters (validated)."""
        return PhysicalParameters(**{name: getattr(self, name) for name in _group("physics")})

    def grid(self) -> GridParameters:
        """The grid (validated)."""
        return GridParameters(n=self.n, layout=self.layout)

    def scenario_parameters(self) -> Scenario:
        """The scenario (validated)."""
        names = [f.name for f in fields(Scenario) if f.name != "kind"]
        return Scenario(kind=self.scenario, **{name: getattr(self, name) for name in names})

    def options(self):
        """The method's options object (IDAOptions or TrapezoidOptions), validated.

        Raises
        ------
        ValueError
            An unknown method; bad option values (those of the other method
            too: a bad value is refused whichever method runs); a field of the
            other method set to a value other than its default (it would be
            ignored).
        """
        method_options(self.method)
        built = {}
        for method, entry in METHOD_OPTIONS.items():
            values = {name: getattr(self, name) for name in entry.fields + COMMON_OPTION_FIELDS}
            built[method] = entry.options_class(
                **{k: v for k, v in values.items() if v is not None})
        self.check_unused()
        return built[self.method]

    # ------------------------------------------------------------ conversion
    @classmethod
    def from_mapping(cls, values: dict[str, Any]) -> RunSpec:
        """A spec from field names (or their aliases, ``st`` for ``St``) to values.

        Raises
        ------
        ValueError
            A name that is not a field.
        """
        aliases = {a: f.name for f in fields(cls) for a in f.metadata["aliases"]}
        data = {}
        for key, value in values.items():
            name = aliases.get(key, key)
            if name not in FIELD_NAMES:
                raise ValueError(
                    f"{key} = {value!r:.80} is not a run field; admissible: "
                    f"{', '.join(sorted(FIELD_NAMES))}"
                )
            data[name] = value
        return cls(**data)


def _group(group: str) -> tuple[str, ...]:
    return tuple(f.name for f in fields(RunSpec) if f.metadata["group"] == group)


def _fmt(value: Any) -> str:
    """Shortest readable form of a value that still tells distinct floats apart."""
    if isinstance(value, float):
        short = f"{value:g}"
        return short if float(short) == value else repr(value)
    if isinstance(value, tuple):  # names: "c+gamma" (a label's parts are split at commas)
        return "+".join(map(str, value))
    return str(value)


@dataclass(frozen=True)
class FieldInfo:
    """What the CLI and the config files need to know of one field.

    Attributes
    ----------
    name : str
        The field, which is also the TOML key (``t_end``) and, with dashes,
        the flag (``--t-end``).
    kind : {bool, int, float, str, tuple}
        Its type; an integer is accepted for a float, a bool for nothing else; tuple: a
        list of names (each among the choices).
    default : Any
        Its default (None: the library's own default applies).
    group, help : str
    choices : tuple or None
        The admissible values, if the field has choices.
    aliases : tuple of str
        Other accepted names (``st`` for ``St``).
    dimension : str
        The physical dimension of a declared field ("pressure"; "" when not declared).
    sensitivity : bool
        Whether a sensitivity may be taken to a declared field.
    count : int
        For a tuple of numbers (``taper``): how many (a flag taking that many values, a
        TOML array of numbers); 0 for a tuple of names.
    """

    name: str
    kind: type
    default: Any
    group: str
    help: str
    choices: tuple | None = None
    aliases: tuple[str, ...] = ()
    dimension: str = ""
    sensitivity: bool = False
    count: int = 0

    @property
    def flag(self) -> str:
        return "--" + self.name.replace("_", "-")

    def describe(self) -> str:
        """The admissible values in words."""
        return describe_values(self.kind, self.choices, self.count)

    def accepts_type(self, value: Any) -> bool:
        """Whether ``value`` has this field's type (TOML's types)."""
        if isinstance(value, bool):
            return self.kind is bool
        if self.kind is float:
            return isinstance(value, numbers.Real)
        if self.kind is tuple and self.count:
            return isinstance(value, list | tuple) and len(value) == self.count and all(
                isinstance(v, numbers.Real) and not isinstance(v, bool) for v in value)
        if self.kind is tuple:
            return isinstance(value, list | tuple) and all(isinstance(v, str) for v in value)
        return isinstance(value, self.kind)


def describe_values(kind: type, choices: tuple | None, count: int = 0,
                    toml: bool = False) -> str:
    """The admissible values of a field in words: those of a flag, or (``toml``) of a
    config file's key, whose tuples are TOML arrays."""
    if kind is tuple and count:
        return f"an array of {count} numbers" if toml else f"{count} numbers"
    if kind is tuple:
        names = "" if choices is None else " from " + ", ".join(repr(c) for c in choices)
        return f"an array of strings{names}" if toml else f"a list of names{names}"
    if choices is not None:
        return "one of " + ", ".join(repr(c) for c in choices)
    return {bool: "true or false", int: "an integer", float: "a finite number (or integer)",
            str: "a string"}[kind]


def field_info() -> dict[str, FieldInfo]:
    """The fields of :class:`RunSpec`, by name, in order."""
    out = {}
    for f in fields(RunSpec):
        m = f.metadata
        default = None if f.default is MISSING else f.default
        out[f.name] = FieldInfo(f.name, m["kind"], default, m["group"], m["help"],
                                m["choices"], m["aliases"], m["dimension"], m["sensitivity"],
                                m["count"])
    return out


FIELD_NAMES = tuple(f.name for f in fields(RunSpec))
