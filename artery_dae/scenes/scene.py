"""Scene files: a physiological case in physical units (TOML), read into model units.

:func:`load_scene` reads a built-in scene by name (``carotid``, ``carotid-membrane``, ...,
:data:`BUILTIN`, the TOML files of ``artery_dae/scenes/builtin``) or a TOML file, checks
every value with its unit (:mod:`artery_dae.units`), fixes the scaling
(:class:`~artery_dae.scaling.Scaling`: R0 = the radius at the reference pressure, U0 from
that pressure, ``docs/units.md``) and gives a :class:`Scene`: the nondimensional run
fields (:meth:`Scene.spec_fields`, RunSpec's names), the inflow in model units, the cycle
settings and the output units. The schema is in ``docs/scenes.md``; every bad input is a
ValueError naming the key, the value and what is admissible.

A nondimensional scene (``[scene] units = "model"``, the ``pontrelli`` scene) gives its
RunSpec fields as they are, in a ``[model]`` table, and has no scaling.
"""

from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from artery_dae import units
from artery_dae.scaling import Scaling, characteristic_impedance, wave_speed
from artery_dae.scenes import inflow as fourier
from artery_dae.scenes.membrane import unstrained_radius
from artery_dae.scenes.sources import ModelInflow, fourier_inflow, gaussian_inflow
from artery_dae.spec import RunSpec
from artery_dae.walls import C_ADMISSIBLE_MAX, C_ADMISSIBLE_MIN

#: The built-in scenes: name -> file in ``artery_dae/scenes/builtin``.
BUILTIN = {name: f"{name}.toml" for name in (
    "pontrelli", "single-pulse", "single-pulse-viscous", "carotid", "thoracic-aorta",
    "carotid-membrane")}

#: Cycle-to-cycle change of the midpoint pressure, relative to its pulse pressure, below
#: which a run "until periodic" stops (docs/scenes.md).
PERIODIC_TOLERANCE = 1e-3
#: Most cycles of a run "until periodic".
MAX_CYCLES = 30
#: Output times a cycle, by default.
SAMPLES_PER_CYCLE = 200

_TABLES = ("scene", "vessel", "blood", "wall", "inflow", "outflow", "run", "output")
_KEYS = {
    "scene": {"name", "title", "units", "provenance"},
    "vessel": {"length", "radius", "reference_pressure", "thickness", "youngs_modulus",
               "wave_speed", "taper"},
    "blood": {"density", "viscosity", "profile"},
    "wall": {"law", "viscosity", "gamma", "c", "c1", "c3"},
    "inflow": {"kind", "series", "file", "t_unit", "Q_unit", "period", "peak", "time",
               "width"},
    "outflow": {"kind", "R1", "R2", "C", "P_out", "R"},
    "run": {"cycles", "tolerance", "max_cycles", "duration", "n", "rtol", "atol",
            "max_order", "samples_per_cycle", "outputs", "start"},
    "output": {"pressure", "flow", "length", "time"},
}
OUTPUTS = ("probes", "summary", "netcdf", "figures")


@dataclass(frozen=True)
class Cycles:
    """How many cardiac cycles a scene runs (:func:`artery_dae.scenes.cycles.run_cycles`).

    Attributes
    ----------
    period : float or None
        The period in model units (None: a scene without one, run for ``duration``).
    count : int or None
        A fixed number of cycles; None: until periodic.
    tolerance : float
        The periodic state's cycle-to-cycle change (see :data:`PERIODIC_TOLERANCE`).
    max_cycles : int
        The most cycles of a run until periodic.
    duration : float or None
        Model time of a run without a period.
    samples : int
        Output times a cycle (or over ``duration``).
    start : {"charged", "steady"}
        The first cycle's start (:func:`artery_dae.scenes.cycles.charged_start`, or the
        run's own steady start); "charged" needs a Windkessel or resistance outflow.
    """

    period: float | None
    count: int | None = None
    tolerance: float = PERIODIC_TOLERANCE
    max_cycles: int = MAX_CYCLES
    duration: float | None = None
    samples: int = SAMPLES_PER_CYCLE
    start: str = "charged"


@dataclass(frozen=True)
class Scene:
    """A scene read by :func:`load_scene`: its model-unit case and how to show it.

    Attributes
    ----------
    name, title, provenance, source : str
        Its name, one line, where its numbers come from, the file it was read from.
    scaling : Scaling or None
        The map to and from SI units (None for a nondimensional scene).
    output_units : units.OutputUnits or None
        The units its outputs are shown in.
    fields : dict
        The nondimensional run fields, by RunSpec's names, without the inflow table's
        file (:meth:`spec_fields` adds it); tube-law scenes have ``wall = "tube"``,
        ``beta`` and ``zeta`` (and ``taper`` for a tapered vessel).
    inflow : ModelInflow or None
        The prescribed inflow in model units.
    cycles : Cycles
    outputs : tuple of str
        The outputs the scene asks for (:data:`OUTPUTS`).
    physical : dict
        The parsed SI values (keys ``table.key``), for the records.
    """

    name: str
    title: str
    provenance: str
    source: str
    scaling: Scaling | None
    output_units: units.OutputUnits | None
    fields: dict[str, Any]
    inflow: ModelInflow | None
    cycles: Cycles
    outputs: tuple[str, ...] = OUTPUTS
    physical: dict[str, float] = field(default_factory=dict)

    def spec_fields(self, inflow_file: str | os.PathLike | None = None) -> dict[str, Any]:
        """The run fields with the inflow's table file (``q_in_file``), written first by
        :meth:`write_inflow`: what RunSpec (or the lead's CLI) takes."""
        out = dict(self.fields)
        if self.inflow is not None:
            if inflow_file is None:
                raise ValueError(f"inflow_file = None for the scene {self.name!r}, which "
                                 "prescribes its inflow; admissible: the path of the table "
                                 "written by Scene.write_inflow")
            out["q_in_file"] = os.fspath(inflow_file)
        return out

    def write_inflow(self, path: str | os.PathLike) -> Path:
        """Write the inflow's table (model units, ``t,Q``) to ``path``."""
        if self.inflow is None:
            raise ValueError(f"scene {self.name!r} has no prescribed inflow to write")
        return self.inflow.write(path)

    def run_spec(self, folder: str | os.PathLike) -> RunSpec:
        """The RunSpec of the scene, its inflow table written to ``folder/inflow.csv``."""
        path = None
        if self.inflow is not None:
            path = self.write_inflow(Path(folder) / "inflow.csv")
        return RunSpec.from_mapping(self.spec_fields(path))

    def to_si(self, value: Any, kind: str) -> Any:
        """A model value of ``kind`` (a key of ``scaling.KINDS``) in SI units."""
        if self.scaling is None:
            raise ValueError(f"scene {self.name!r} is nondimensional: no SI units")
        return self.scaling.from_model(value, kind)


# ---------------------------------------------------------------------- reading

def builtin_path(name: str) -> Path:
    """The file of a built-in scene (:data:`BUILTIN`)."""
    if name not in BUILTIN:
        raise ValueError(f"scene = {name!r} is not a built-in scene; admissible: one of "
                         f"{list(BUILTIN)}, or a path to a .toml file")
    return Path(str(resources.files("artery_dae.scenes") / "builtin" / BUILTIN[name]))


def load_scene(name_or_path: str | os.PathLike) -> Scene:
    """Read a built-in scene (by name) or a scene file (a path to a TOML file).

    Raises
    ------
    ValueError
        An unknown name, an unreadable file, and every bad value: a unit of the wrong
        dimension, a missing key, a negative length, an inflow table whose t does not
        increase, a period shorter than the table, ... naming the key and what is
        admissible.
    """
    text = os.fspath(name_or_path)
    path = builtin_path(text) if text in BUILTIN else Path(text)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ValueError(f"scene = {text!r} cannot be read ({exc.strerror or exc}); "
                         f"admissible: one of {list(BUILTIN)}, or a TOML file") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"scene = {text!r} is not valid TOML ({exc})") from None
    return scene_from_mapping(data, source=str(path), base=path.parent)


class _Table:
    """One table of the file: its keys read once each, unknown keys refused."""

    def __init__(self, data: dict[str, Any], name: str, required: bool = True) -> None:
        table = data.get(name)
        if table is None and required:
            raise ValueError(f"[{name}] is missing; admissible: a scene file with the "
                             f"tables {', '.join(_TABLES)} (docs/scenes.md)")
        if table is not None and not isinstance(table, dict):
            raise ValueError(f"{name} = {table!r:.80} is not a table; admissible: [{name}]")
        self.name, self.table = name, table or {}
        unknown = sorted(set(self.table) - _KEYS[name])
        if unknown:
            raise ValueError(f"{name}.{unknown[0]} is not a key of [{name}]; admissible: "
                             f"{', '.join(sorted(_KEYS[name]))}")

    def has(self, key: str) -> bool:
        return key in self.table

    def raw(self, key: str, default: Any = None, required: bool = False) -> Any:
        if key not in self.table:
            if required:
                raise ValueError(f"{self.name}.{key} is missing; admissible: a value for "
                                 f"{key} in [{self.name}] (docs/scenes.md)")
            return default
        return self.table[key]

    def quantity(self, key: str, dimension: str, *, required: bool = True,
                 default: float | None = None, sign: units.Sign | None = None) -> float | None:
        if key not in self.table:
            if required:
                example = units.DIMENSIONS[dimension].example
                raise ValueError(f"{self.name}.{key} is missing; admissible: "
                                 f"{units.DIMENSIONS[dimension].phrase}, e.g. '{example}'")
            return default
        return units.parse(self.table[key], dimension, f"{self.name}.{key}", sign)

    def number(self, key: str, default: float | None = None, low: float | None = None,
               required: bool = False) -> float | None:
        value = self.raw(key, default, required)
        if value is None:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not \
                math.isfinite(value) or (low is not None and value < low):
            rule = f" >= {low:g}" if low is not None else ""
            raise ValueError(f"{self.name}.{key} = {value!r:.80} is not a number{rule}; "
                             f"admissible: a plain number{rule} (no unit)")
        return float(value)

    def integer(self, key: str, default: int | None, low: int,
                high: int | None = None) -> int | None:
        value = self.raw(key, default)
        if value is None:
            return None
        if (isinstance(value, bool) or not isinstance(value, int) or value < low
                or (high is not None and value > high)):
            span = f">= {low}" if high is None else f"in {low}..{high}"
            raise ValueError(f"{self.name}.{key} = {value!r:.80} is out of range; "
                             f"admissible: an integer {span}")
        return value

    def choice(self, key: str, choices: tuple[str, ...], default: str | None = None) -> str:
        value = self.raw(key, default, required=default is None)
        if value not in choices:
            raise ValueError(f"{self.name}.{key} = {value!r:.80} is not known; admissible: "
                             f"one of {list(choices)}")
        return value


def scene_from_mapping(data: dict[str, Any], source: str = "<mapping>",
                       base: str | os.PathLike = ".") -> Scene:
    """The :class:`Scene` of a parsed TOML mapping (:func:`load_scene`'s work); relative
    file names (an inflow table) are read from ``base``."""
    unknown = sorted(set(data) - set(_TABLES) - {"model"})
    if unknown:
        raise ValueError(f"[{unknown[0]}] is not a table of a scene file; admissible: "
                         f"{', '.join(_TABLES)} (and [model] in a nondimensional scene)")
    head = _Table(data, "scene")
    name = str(head.raw("name", required=True))
    title = str(head.raw("title", name))
    provenance = str(head.raw("provenance", required=True))
    kind = head.choice("units", ("physical", "model"))
    if kind == "model":
        return _model_scene(data, name, title, provenance, source)
    return _physical_scene(data, name, title, provenance, source, Path(base))


def _model_scene(data, name, title, provenance, source) -> Scene:
    """A nondimensional scene: its [model] table is RunSpec fields, checked by RunSpec."""
    extra = sorted(set(data) - {"scene", "model"})
    if extra:
        raise ValueError(f"[{extra[0]}] is a table of a physical scene; admissible: only "
                         "[scene] and [model] with units = 'model'")
    model = data.get("model", {})
    spec = RunSpec.from_mapping(model)  # unknown names refused here
    fields = {k: getattr(spec, k) for k in model}
    return Scene(name, title, provenance, source, None, None, fields, None,
                 Cycles(period=None, duration=spec.t_end), ("probes", "summary"), {})


def _physical_scene(data, name, title, provenance, source, base: Path) -> Scene:
    vessel, blood, wall = (_Table(data, t) for t in ("vessel", "blood", "wall"))
    inflow_t, outflow, run = _Table(data, "inflow"), _Table(data, "outflow"), \
        _Table(data, "run")
    out = _Table(data, "output", required=False)
    si: dict[str, float] = {}

    length = vessel.quantity("length", "length", sign="positive")
    if vessel.has("taper") and vessel.has("radius"):
        raise ValueError("vessel.radius and vessel.taper are both given; admissible: "
                         "radius (a uniform vessel) or taper = [r_in, r_out]")
    if vessel.has("taper"):
        taper = vessel.raw("taper")
        if not isinstance(taper, list) or len(taper) != 2:
            raise ValueError(f"vessel.taper = {taper!r:.80} is not two radii; admissible: "
                             "[r_in, r_out], e.g. ['3 mm', '2.5 mm']")
        r_in, r_out = (units.parse(r, "length", f"vessel.taper[{i}]", "positive")
                       for i, r in enumerate(taper))
        r_d = r_in
    else:
        r_d = vessel.quantity("radius", "length", sign="positive")
        r_in = r_out = None
    P_d = vessel.quantity("reference_pressure", "pressure", required=False, default=0.0,
                          sign="nonnegative")
    rho = blood.quantity("density", "density", sign="positive")
    mu = blood.quantity("viscosity", "viscosity")
    zeta = blood.number("profile", 2.0, low=-2.0)
    law = wall.choice("law", ("tube", "membrane"))
    si.update({"vessel.length": length, "vessel.radius": r_d, "vessel.reference_pressure": P_d,
               "blood.density": rho, "blood.viscosity": mu})

    # The wave speed: from E h (the benchmark's c0 = sqrt(2 E h / (3 rho r_d))) or given.
    if vessel.has("wave_speed"):
        if vessel.has("thickness") or vessel.has("youngs_modulus"):
            raise ValueError("vessel.wave_speed is given with thickness or youngs_modulus; "
                             "admissible: wave_speed, or thickness and youngs_modulus")
        c0 = vessel.quantity("wave_speed", "velocity", sign="positive")
    else:
        h = vessel.quantity("thickness", "length", sign="positive")
        E = vessel.quantity("youngs_modulus", "modulus", sign="positive")
        c0 = wave_speed(E, h, r_d, rho)
        si.update({"vessel.thickness": h, "vessel.youngs_modulus": E})
    si["vessel.wave_speed"] = c0
    scaling = (Scaling.for_vessel(r_d, rho, P_d) if P_d > 0
               else Scaling.for_wave_speed(r_d, rho, c0))

    fields: dict[str, Any] = {
        "L": scaling.to_model(length, "length"),
        "p_ref": scaling.to_model(P_d, "pressure"),
        "Re": scaling.reynolds(mu) if mu > 0 else None,
    }
    if fields["Re"] is not None:
        # The start: the steady flow of the scene's own fluid (docs/scenes.md).
        fields["Re_initial"] = fields["Re"]
    if fields["Re"] is None:
        del fields["Re"]
    fields.update(_wall_fields(wall, law, scaling, c0, zeta, P_d))
    if r_in is not None:
        fields["taper"] = (1.0, scaling.to_model(r_out, "length"))
    fields.update(_outflow_fields(outflow, scaling, rho, c0, r_d, si))
    inflow = _inflow(inflow_t, scaling, base, si)
    fields["inflow"] = "flow"
    if inflow.period is not None:
        fields["q_in_period"] = inflow.period
    cycles = _cycles(run, scaling, inflow)
    fields.update(_solver_fields(run, cycles))
    outputs = tuple(run.raw("outputs", list(OUTPUTS)))
    bad = sorted(set(outputs) - set(OUTPUTS))
    if bad:
        raise ValueError(f"run.outputs has {bad[0]!r}; admissible: some of {list(OUTPUTS)}")
    output_units = units.OutputUnits(**{k: str(out.raw(k, d)) for k, d in (
        ("pressure", "mmHg"), ("flow", "ml/s"), ("length", "mm"), ("time", "s"))})
    return Scene(name, title, provenance, source, scaling, output_units, fields, inflow,
                 cycles, outputs, si)


def _wall_fields(wall: _Table, law: str, scaling: Scaling, c0: float, zeta: float,
                 P_d: float) -> dict[str, Any]:
    """The wall's run fields: the tube law's beta (from c0: c0_model = sqrt(beta / 2)) or
    the membrane's c, c1, c3 and its unstrained radius; the wall viscosity gamma."""
    if wall.has("viscosity") and wall.has("gamma"):
        raise ValueError("wall.viscosity and wall.gamma are both given; admissible: one "
                         "(viscosity in Pa*s, or gamma in model units)")
    if wall.has("viscosity"):
        gamma = scaling.wall_viscosity(wall.quantity("viscosity", "viscosity"))
    else:
        gamma = wall.number("gamma", 0.0, low=0.0)
    if law == "tube":
        for key in ("c", "c1", "c3"):
            if wall.has(key):
                raise ValueError(f"wall.{key} is a membrane constant; admissible: no {key} "
                                 "with law = 'tube'")
        c0_model = scaling.to_model(c0, "velocity")
        return {"wall": "tube", "beta": 2.0 * c0_model**2, "gamma": gamma, "zeta": zeta,
                "R_u": 1.0}
    if zeta != 2.0:
        raise ValueError(f"blood.profile = {zeta!r} with law = 'membrane', whose wall shear "
                         "stress (3.3) is Poiseuille's; admissible: profile = 2")
    if not P_d > 0:
        raise ValueError("vessel.reference_pressure = 0 with law = 'membrane'; admissible: "
                         "a reference pressure > 0 (the membrane's radius is given there)")
    c = scaling.to_model(wall.quantity("c", "tension", sign="positive"), "tension")
    c1 = wall.number("c1", 11.82, low=0.0)
    c3 = wall.number("c3", 1.18, low=0.0)
    fields = {"wall": "exponential", "c": c, "c1": c1, "c3": c3, "gamma": gamma,
              "R_u": unstrained_radius(c, c1, c3, scaling.to_model(P_d, "pressure"))}
    if not C_ADMISSIBLE_MIN <= c <= C_ADMISSIBLE_MAX:
        fields["allow_inadmissible_c"] = True
    return fields


def _outflow_fields(outflow: _Table, scaling: Scaling, rho: float, c0: float, r_d: float,
                    si: dict) -> dict[str, Any]:
    kind = outflow.choice("kind", ("windkessel", "matched"))
    P_out = outflow.quantity("P_out", "pressure", required=False, default=0.0)
    si["outflow.P_out"] = P_out
    p_out = scaling.to_model(P_out, "pressure")
    if kind == "matched":
        # A resistance equal to the characteristic impedance Z0 = rho c0 / A_d: the
        # linear waves leave without reflection (the benchmark's single pulse).
        Z0 = characteristic_impedance(rho, c0, r_d)
        si["outflow.R"] = Z0
        return {"outflow": "resistance", "r_out": scaling.to_model(Z0, "resistance"),
                "p_out": p_out}
    values = {key: outflow.quantity(key, dim, sign=sign) for key, dim, sign in (
        ("R1", "resistance", "nonnegative"), ("R2", "resistance", "positive"),
        ("C", "compliance", "positive"))}
    si.update({f"outflow.{k}": v for k, v in values.items()})
    return {"outflow": "windkessel", "r1": scaling.to_model(values["R1"], "resistance"),
            "r2": scaling.to_model(values["R2"], "resistance"),
            "compliance": scaling.to_model(values["C"], "compliance"), "p_out": p_out}


def _inflow(table: _Table, scaling: Scaling, base: Path, si: dict) -> ModelInflow:
    kind = table.choice("kind", ("fourier", "gaussian", "table"))
    if kind == "fourier":
        series_name = table.choice("series", tuple(fourier.INFLOWS))
        series = fourier.load_inflow(series_name)
        if table.has("period"):
            T = table.quantity("period", "time", sign="positive")
            if not math.isclose(T, series.T, rel_tol=1e-12):
                raise ValueError(f"inflow.period = {table.raw('period')!r} is not the "
                                 f"series {series_name!r}'s {series.T:g} s; admissible: "
                                 f"'{series.T:g} s', or no period")
        si["inflow.period"] = series.T
        return fourier_inflow(series.to_model(scaling), f"fourier:{series_name}")
    if kind == "gaussian":
        peak = table.quantity("peak", "flow")
        t_peak = table.quantity("time", "time")
        width = table.quantity("width", "time", sign="positive")
        si.update({"inflow.peak": peak, "inflow.time": t_peak, "inflow.width": width})
        return gaussian_inflow(scaling.to_model(peak, "flow"),
                               scaling.to_model(t_peak, "time"),
                               scaling.to_model(width, "time"))
    return _table_inflow(table, scaling, base, si)


def _table_inflow(table: _Table, scaling: Scaling, base: Path, si: dict) -> ModelInflow:
    """An inflow table file: columns t, Q in the units ``t_unit``, ``Q_unit``."""
    name = str(table.raw("file", required=True))
    path = base / name
    t_unit = str(table.raw("t_unit", required=True))
    Q_unit = str(table.raw("Q_unit", required=True))
    try:
        rows = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except (OSError, ValueError) as exc:
        raise ValueError(f"inflow.file = {name!r} cannot be read as rows t,Q after a header "
                         f"line ({exc}); admissible: a CSV file 't,Q' of numbers") from None
    if rows.shape[1] < 2 or rows.shape[0] < 2 or not np.isfinite(rows[:, :2]).all():
        raise ValueError(f"inflow.file = {name!r} has not two columns of at least two "
                         "finite numbers; admissible: a CSV file 't,Q' of numbers")
    t = units.to_si(rows[:, 0], "time", t_unit)
    Q = units.to_si(rows[:, 1], "flow", Q_unit)
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        k = int(bad[0]) + 1
        raise ValueError(f"inflow.file = {name!r}: t does not increase at row {k + 1} "
                         f"(t = {rows[k, 0]:g} {t_unit} after {rows[k - 1, 0]:g} {t_unit}); "
                         "admissible: strictly increasing t")
    period = table.quantity("period", "time", required=False, sign="positive")
    if period is not None:
        span = float(t[-1] - t[0])
        if period < span * (1.0 - 1e-12):
            raise ValueError(f"inflow.period = {table.raw('period')!r} is shorter than the "
                             f"table {name!r} (t from {rows[0, 0]:g} to {rows[-1, 0]:g} "
                             f"{t_unit}); admissible: a period >= {span:g} s")
        period = max(period, span)
        si["inflow.period"] = period
    inflow = ModelInflow("table", scaling.to_model(t - t[0], "time"),
                         scaling.to_model(Q, "flow"),
                         None if period is None else scaling.to_model(period, "time"),
                         None, str(path))
    try:
        inflow.flow_table()  # the FlowTable's own check: a period equal to the span
    except ValueError:
        raise ValueError(f"inflow.period = {table.raw('period')!r} is the span of the table "
                         f"{name!r}, whose last Q is not its first; admissible: a longer "
                         "period, or the last Q equal to the first") from None
    return inflow


def _cycles(run: _Table, scaling: Scaling, inflow: ModelInflow) -> Cycles:
    samples = run.integer("samples_per_cycle", SAMPLES_PER_CYCLE, 2)
    if inflow.period is None:
        if run.has("cycles"):
            raise ValueError("run.cycles is given for an inflow without a period; "
                             "admissible: run.duration")
        duration = scaling.to_model(run.quantity("duration", "time", sign="positive"),
                                    "time")
        return Cycles(period=None, duration=duration, samples=samples)
    cycles = run.raw("cycles", "until periodic")
    if cycles == "until periodic":
        count = None
    elif isinstance(cycles, int) and not isinstance(cycles, bool) and cycles >= 1:
        count = cycles
    else:
        raise ValueError(f"run.cycles = {cycles!r:.80} is not known; admissible: an "
                         "integer >= 1, or 'until periodic'")
    if run.has("duration"):
        raise ValueError("run.duration is given for a periodic inflow; admissible: "
                         "run.cycles")
    tolerance = run.number("tolerance", PERIODIC_TOLERANCE, low=0.0)
    if not tolerance > 0:
        raise ValueError(f"run.tolerance = {tolerance!r} is out of range; admissible: > 0")
    return Cycles(period=inflow.period, count=count, tolerance=tolerance,
                  max_cycles=run.integer("max_cycles", MAX_CYCLES, 1), samples=samples,
                  start=run.choice("start", ("charged", "steady"), "charged"))


def _solver_fields(run: _Table, cycles: Cycles) -> dict[str, Any]:
    fields: dict[str, Any] = {}
    n = run.integer("n", None, 4)
    if n is not None:
        fields["n"] = n
    for key in ("rtol", "atol"):
        value = run.number(key, None, low=0.0)
        if value is not None:
            fields[key] = value
    max_order = run.integer("max_order", None, 1, 5)  # IDA's largest BDF order
    if max_order is not None:
        fields["max_order"] = max_order
    span = cycles.period if cycles.period is not None else cycles.duration
    fields["dt_out"] = span / cycles.samples
    fields["t_end"] = span if cycles.count is None else span * cycles.count
    return fields
