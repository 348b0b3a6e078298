"""The result of a run: fields on the grid, provenance, statistics; save and load."""

from __future__ import annotations

import json
import os
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import export, interpolation
from .metadata import solution_metadata
from .params import GridParameters, PhysicalParameters
from .provenance import package_version
from .scenarios import Scenario

FIELD_NAMES = ("u", "R", "S", "p")
#: The suffix of a saved solution; :meth:`Solution.save` and :meth:`Solution.load` add it
#: to a path that lacks it.
SUFFIX = ".npz"
#: The saved name of a field's rate: ``rate_R`` for ``rates["R"]``.
RATE_PREFIX = "rate_"
#: The saved name of a sensitivity: ``sens_c__R`` for ``sensitivities["c"]["R"]``.
SENS_PREFIX = "sens_"
#: What :meth:`Solution.sensitivity` gives besides the node fields.
SENSITIVITY_QUANTITIES = ("R_mid", "p_mid", *FIELD_NAMES, "u_midpoints")


def solution_path(path: str | os.PathLike) -> Path:
    """The file a solution is saved to and loaded from: ``path``, with ``.npz`` added when it
    does not end so (the rule of numpy's savez, applied by load too)."""
    path = Path(path)
    return path if path.name.endswith(SUFFIX) else path.with_name(path.name + SUFFIX)


@dataclass(eq=False)
class Solution:
    """Fields of a run at its output times, with what made them.

    Attributes
    ----------
    t : array, shape (m,)
        Output times.
    x : array, shape (n+1,)
        Node positions.
    u, R, S, p : arrays, shape (m, n+1)
        Velocity, radius, Lagrangian axial coordinate and transmural pressure
        at the nodes, boundary values included.
    physics, grid, scenario :
        The parameters of the run.
    method : str
        "ida" or "trapezoid".
    options : dict
        The solver options that were used.
    stats : dict
        Solver statistics (steps, evaluations, failures, cpu_s, wall_s, ...).
    success : bool
        False for the partial solution carried by :class:`SolverFailure`.
    message : str
        How the run ended.
    u_midpoints : array, shape (m, n), or None
        In the staggered layout, the velocity unknowns at the midpoints
        (``u`` is then their second-order interpolation onto the nodes);
        None in the paper's layout, whose unknowns are ``u`` itself.
    rates : dict of arrays, or None
        The time derivatives of the fields at the output times, keyed as the fields
        ("u", "R", "S", "p", and "u_midpoints" in the staggered layout), of the fields'
        shapes, in field units per unit time: the solver's y' (IDA's, or that of the
        trapezoid's interpolant), with rate 0 for the clamped R and S at the ends and the
        end condition's rate for the end pressures. None for a solution saved without
        them, or from a stepper that gives no y'. :meth:`at` interpolates with them.
    error_estimate, chosen : dict or None
        Set by an accuracy-targeted run (:mod:`artery_dae.targeted`): the estimated
        max |R - R_exact| (``R_max``, its ``space`` and ``time`` parts, ``R_mid`` per
        output time) and the chosen n, rtol, max_order, why and trials. None otherwise;
        saved and loaded with the metadata (not compared by ``==``).
    sensitivities : dict of dicts of arrays, or None
        Forward sensitivities d(field)/d(theta) at the output times, keyed by
        parameter ("c", "gamma", "dp", ...) and then as the fields, of the fields'
        shapes (``simulate(..., sensitivities=...)``, ``docs/sensitivities.md``);
        :meth:`sensitivity` reads them. None for a run without.

    Two solutions are equal (``==``) when their arrays are equal element by
    element (NaN equal to NaN) and so are their parameters, method, options,
    statistics and outcome; a saved and reloaded solution equals the original.
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    R: np.ndarray
    S: np.ndarray
    p: np.ndarray
    physics: PhysicalParameters
    grid: GridParameters
    scenario: Scenario
    method: str
    options: dict[str, Any] = field(default_factory=dict)
    stats: dict[str, Any] = field(default_factory=dict)
    success: bool = True
    message: str = "final time reached"
    u_midpoints: np.ndarray | None = None
    rates: dict[str, np.ndarray] | None = None
    error_estimate: dict[str, Any] | None = field(default=None, compare=False)
    chosen: dict[str, Any] | None = field(default=None, compare=False)
    sensitivities: dict[str, dict[str, np.ndarray]] | None = None

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Solution):
            return NotImplemented
        for name in ("t", "x", *FIELD_NAMES, "u_midpoints"):
            a, b = getattr(self, name), getattr(other, name)
            if (a is None) != (b is None):
                return False
            if a is not None and not np.array_equal(a, b, equal_nan=True):
                return False
        if not _rates_equal(self.rates, other.rates):
            return False
        a, b = self.sensitivities, other.sensitivities
        if (a is None) != (b is None) or (a is not None and (
                a.keys() != b.keys() or not all(_rates_equal(a[k], b[k]) for k in a))):
            return False
        plain = ("physics", "grid", "scenario", "method", "success", "message")
        if any(getattr(self, k) != getattr(other, k) for k in plain):
            return False
        return _plain(self.options) == _plain(other.options) and _plain(
            self.stats) == _plain(other.stats)

    __hash__ = None  # mutable arrays: equal solutions need not hash alike

    def __repr__(self) -> str:
        """A short line (the dataclass's own printed every array: 19 kB for a run)."""
        t = (f"t={self.t[0]:g}..{self.t[-1]:g}" if self.t.size else "t=none")
        sens = f", sensitivities={list(self.sensitivities)}" if self.sensitivities else ""
        return (f"Solution(method={self.method!r}, layout={self.grid.layout!r}, "
                f"n={self.grid.n}, {self.scenario.kind}, c={self.physics.c:g}, "
                f"gamma={self.physics.gamma:g}, {t}, outputs={self.t.size}, "
                f"success={self.success}, steps={self.stats.get('steps', '?')}{sens})")

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in FIELD_NAMES:
            raise KeyError(f"unknown field {name!r}; fields: {', '.join(FIELD_NAMES)}")
        return getattr(self, name)

    @property
    def velocity_unknowns(self) -> np.ndarray:
        """The velocity as the layout stores it: ``u_midpoints`` if present, else ``u``."""
        return self.u if self.u_midpoints is None else self.u_midpoints

    @property
    def mid(self) -> int:
        """Index of the mid-tube node x = L/2 (the paper's x = 1)."""
        return self.grid.n // 2

    @property
    def R_mid(self) -> np.ndarray:
        """R(L/2, t), the quantity of the paper's Fig. 1."""
        return self.R[:, self.mid]

    @property
    def p_mid(self) -> np.ndarray:
        return self.p[:, self.mid]

    def sensitivity(self, param: str, quantity: str) -> np.ndarray:
        """d(quantity)/d(param) at the output times.

        Parameters
        ----------
        param : str
            A parameter of the run's ``sensitivities`` ("c", "gamma", "dp", ...).
        quantity : str
            "R_mid" or "p_mid" (shape (m,): at x = L/2, as :attr:`R_mid`), or a field
            "u", "R", "S", "p", "u_midpoints" (the field's shape, as ``sol[field]``).

        Raises
        ------
        ValueError
            The run has no sensitivities, or not to ``param``, or an unknown quantity.
        """
        if self.sensitivities is None:
            raise ValueError("this solution has no sensitivities; admissible: a run with "
                             "simulate(..., sensitivities=('c', ...)) or "
                             "Run.solve(sensitivities=...)")
        if param not in self.sensitivities:
            raise ValueError(f"param = {param!r} is not among this run's sensitivities; "
                             f"admissible: {', '.join(self.sensitivities)}")
        fields = self.sensitivities[param]
        if quantity in ("R_mid", "p_mid"):
            return fields[quantity[0]][:, self.mid]
        if quantity not in fields:
            raise ValueError(f"quantity = {quantity!r} is not known; admissible: "
                             f"R_mid, p_mid, {', '.join(fields)}")
        return fields[quantity]

    @property
    def flow_rate(self) -> np.ndarray:
        """Q = R^2 u at the nodes, shape (m, n+1) (the flow rate over pi)."""
        return self.R**2 * self.u

    def meta(self) -> dict[str, Any]:
        targeted = {k: getattr(self, k) for k in ("error_estimate", "chosen")
                    if getattr(self, k) is not None}
        return {
            "physics": self.physics.to_dict(),
            "grid": self.grid.to_dict(),
            "scenario": self.scenario.to_dict(),
            "method": self.method,
            "options": self.options,
            "stats": self.stats,
            "success": self.success,
            "message": self.message,
            "version": package_version(),
            **targeted,
        }

    def save(self, path: str | os.PathLike) -> Path:
        """Write one .npz with arrays t, x, u, R, S, p (u_midpoints; the rates as rate_u,
        rate_R, ...) and a JSON string ``meta``.

        The archive is not compressed (``np.savez``): float64 fields barely compress
        (on the default run, fields and rates: 16.1 MB raw, 13.3 MB deflated) and
        deflating costs 0.82 s against 0.011 s, twice the solve. :meth:`load` reads
        compressed archives too (files written before this choice).

        ``.npz`` is added to a path that does not end with it (as numpy does, and as
        :meth:`load` does too, so ``load(p)`` reads what ``save(p)`` wrote).

        Returns
        -------
        Path
            The file written.
        """
        target = solution_path(path)
        extra = {} if self.u_midpoints is None else {"u_midpoints": self.u_midpoints}
        extra.update({RATE_PREFIX + k: v for k, v in (self.rates or {}).items()})
        for param, fields in (self.sensitivities or {}).items():
            extra.update({f"{SENS_PREFIX}{param}__{k}": v for k, v in fields.items()})
        with open(target, "wb") as fh:
            np.savez(
                fh,
                t=self.t, x=self.x, u=self.u, R=self.R, S=self.S, p=self.p, **extra,
                meta=np.array(json.dumps(self.meta())),
            )
        return target

    @classmethod
    def load(cls, path: str | os.PathLike) -> Solution:
        """Read a file written by :meth:`save` (``.npz`` is added to a path without it).

        Raises
        ------
        OSError
            The file cannot be opened (FileNotFoundError, PermissionError, ...).
        ValueError
            The file is not a solution written by :meth:`save` (not an .npz,
            arrays or metadata missing, shapes that do not fit together).
        """
        path = solution_path(path)
        with open(path, "rb") as fh:  # OSError (missing, unreadable) propagates
            is_npz = zipfile.is_zipfile(fh)
        try:
            if not is_npz:
                raise ValueError("not an .npz archive")
            with np.load(path, allow_pickle=False) as data:
                arrays = {k: np.asarray(data[k], dtype=float) for k in ("t", "x", *FIELD_NAMES)}
                # "u_mid" in files written before the name was made unambiguous.
                for name in ("u_midpoints", "u_mid"):
                    if name in data:
                        arrays["u_midpoints"] = np.asarray(data[name], dtype=float)
                # The fields' rates (files written before they existed have none).
                rates = {k[len(RATE_PREFIX):]: np.asarray(data[k], dtype=float)
                         for k in data.files if k.startswith(RATE_PREFIX)}
                sens: dict[str, dict[str, np.ndarray]] = {}
                for k in data.files:
                    if k.startswith(SENS_PREFIX):
                        param, _, name = k[len(SENS_PREFIX):].partition("__")
                        sens.setdefault(param, {})[name] = np.asarray(data[k], dtype=float)
                meta = json.loads(str(data["meta"]))
            sol = cls(**arrays, **solution_metadata(meta), rates=rates or None,
                      sensitivities=sens or None)
        except (ValueError, KeyError, TypeError, AttributeError, zipfile.BadZipFile,
                EOFError) as exc:
            raise ValueError(
                f"path = {os.fspath(path)!r} is not a solution written by Solution.save "
                f"({type(exc).__name__}: {exc}); admissible: an .npz with arrays t, x, u, R, "
                "S, p and meta"
            ) from None
        sol._check_shapes(path)
        return sol

    def at(self, t: float | np.ndarray, kind: str = "hermite") -> dict[str, np.ndarray]:
        """The fields at times ``t`` between the output times, by cubic Hermite
        interpolation on the stored values and rates (:mod:`artery_dae.interpolation`).

        Parameters
        ----------
        t : float or array
            Times within [t[0], t[-1]] (nondimensional).
        kind : {"hermite", "linear"}
            "linear" needs no rates and is the less accurate (O(dt_out^2), against
            O(dt_out^4)).

        Returns
        -------
        dict
            "t" and "u", "R", "S", "p" of shape ``t.shape + (n+1,)`` (and "u_midpoints",
            ``t.shape + (n,)``, in the staggered layout); nondimensional.

        Raises
        ------
        ValueError
            A time outside [t[0], t[-1]], an unknown kind, or "hermite" without rates.
        """
        return interpolation.fields_at(self, t, kind)

    def to_xarray(self):
        """The solution as an xarray Dataset: dims t, x (and x_mid), fields with long
        names and units, parameters, options, statistics and versions as attributes
        (:mod:`artery_dae.export`; needs ``pip install 'artery_dae[export]'``)."""
        return export.to_xarray(self)

    def to_netcdf(self, path: str | os.PathLike, engine: str = "scipy") -> Path:
        """Write :meth:`to_xarray` to a netCDF file (netCDF3 through scipy by default);
        :meth:`load_netcdf` reads it back, equal (``==``) to this solution."""
        return export.to_netcdf(self, path, engine)

    @classmethod
    def from_xarray(cls, ds) -> Solution:
        """The Solution a Dataset made by :meth:`to_xarray` holds (ValueError if it was
        not made so)."""
        return cls(**export.solution_fields(ds))

    @classmethod
    def load_netcdf(cls, path: str | os.PathLike) -> Solution:
        """Read a file written by :meth:`to_netcdf`."""
        return cls.from_xarray(export.open_netcdf(path))

    def to_dataframe(self, points=None, fields=FIELD_NAMES, x_method: str = "nearest"):
        """A pandas DataFrame of time series at positions ``points`` (default L/2): index
        t, columns ``R(x=1)``, ...; values at the nearest nodes, or interpolated in x
        (``x_method="linear"``). See :func:`artery_dae.export.to_dataframe`."""
        return export.to_dataframe(self, points, fields, x_method)

    def _check_shapes(self, path: str | os.PathLike) -> None:
        m, nodes = self.t.size, self.grid.n + 1
        bad = [name for name in FIELD_NAMES if getattr(self, name).shape != (m, nodes)]
        if self.u_midpoints is not None and self.u_midpoints.shape != (m, self.grid.n):
            bad.append("u_midpoints")
        checked = list((self.rates or {}).items())
        for fields in (self.sensitivities or {}).values():
            checked.extend(fields.items())
        for name, rate in checked:
            field_ = getattr(self, name, None) if name in (*FIELD_NAMES, "u_midpoints") else None
            if field_ is None or rate.shape != field_.shape:
                bad.append(RATE_PREFIX + name)
        if self.t.ndim != 1 or self.x.shape != (nodes,) or bad:
            shapes = ", ".join(f"{k} {getattr(self, k).shape}" for k in ("t", "x", *FIELD_NAMES))
            raise ValueError(
                f"path = {os.fspath(path)!r} holds arrays of inconsistent shapes ({shapes}); "
                f"admissible: t (m,), x (n + 1,), fields (m, n + 1) with n = {self.grid.n}"
            )


def _rates_equal(a: dict | None, b: dict | None) -> bool:
    """Whether two ``rates`` are equal: both None, or the same keys and equal arrays."""
    if a is None or b is None:
        return a is b
    return a.keys() == b.keys() and all(
        np.array_equal(a[k], b[k], equal_nan=True) for k in a)


def _plain(value: Any) -> Any:
    """``value`` as JSON would give it back (tuples as lists), to compare saved metadata."""
    return json.loads(json.dumps(value))


class _PartialRun:
    """What a run that stopped early carries: the partial solution, where and why."""

    def _carry(self, reason: str, partial: Solution, t_reached: float, stats: dict) -> None:
        self.reason = reason
        self.partial = partial
        self.t_reached = t_reached
        self.stats = stats

    def __reduce__(self):
        return type(self), (self.reason, self.partial, self.t_reached, self.stats)


class SolverFailure(_PartialRun, RuntimeError):
    """A time integration that could not reach its final time.

    Raised by both solvers for IDA's error flags, a trapezoidal step whose
    Newton iteration fails, non-finite values in y, y' or the residual, an
    exhausted step budget and a wall-clock limit. Picklable, so that it
    crosses process boundaries with its partial solution. Ctrl-C is not a
    failure: it raises :class:`RunInterrupted`, which carries the same
    attributes but is a KeyboardInterrupt, not an Exception.

    Attributes
    ----------
    partial : Solution
        The outputs up to the last good output time (``success=False``).
    t_reached : float
        The last time the integrator reached with finite values.
    reason : str
        The solver's own message.
    stats : dict
        Statistics up to the failure.
    """

    def __init__(self, reason: str, partial: Solution, t_reached: float, stats: dict) -> None:
        super().__init__(f"solver failed at t = {t_reached:.6g}: {reason}")
        self._carry(reason, partial, t_reached, stats)


class RunInterrupted(_PartialRun, KeyboardInterrupt):
    """A run stopped by Ctrl-C (KeyboardInterrupt) during the time stepping.

    A KeyboardInterrupt and not an Exception, so that ``except Exception:``
    around a run does not swallow Ctrl-C; it carries what a
    :class:`SolverFailure` carries (``partial``, ``t_reached``, ``stats`` and
    ``reason``, which starts with "interrupted"). The CLI saves the partial
    solution and exits with status 130; a sweep stops (see
    :func:`artery_dae.sweep.run_sweep`).
    """

    def __init__(self, reason: str, partial: Solution, t_reached: float, stats: dict) -> None:
        super().__init__(f"run interrupted at t = {t_reached:.6g}: {reason}")
        self._carry(reason, partial, t_reached, stats)
