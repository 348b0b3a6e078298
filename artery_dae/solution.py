"""The result of a run: fields on the grid, provenance, statistics; save and load."""

from __future__ import annotations

import json
import os
import zipfile
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from .params import GridParameters, PhysicalParameters
from .scenarios import Scenario

FIELD_NAMES = ("u", "R", "S", "p")
#: The suffix of a saved solution; :meth:`Solution.save` and :meth:`Solution.load` add it
#: to a path that lacks it.
SUFFIX = ".npz"


def package_version() -> str:
    try:
        return metadata.version("artery_dae")
    except metadata.PackageNotFoundError:  # running from a source tree
        return "unknown"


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

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Solution):
            return NotImplemented
        for name in ("t", "x", *FIELD_NAMES, "u_midpoints"):
            a, b = getattr(self, name), getattr(other, name)
            if (a is None) != (b is None):
                return False
            if a is not None and not np.array_equal(a, b, equal_nan=True):
                return False
        plain = ("physics", "grid", "scenario", "method", "success", "message")
        if any(getattr(self, k) != getattr(other, k) for k in plain):
            return False
        return _plain(self.options) == _plain(other.options) and _plain(
            self.stats) == _plain(other.stats)

    __hash__ = None  # mutable arrays: equal solutions need not hash alike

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

    @property
    def flow_rate(self) -> np.ndarray:
        """Q = R^2 u at the nodes, shape (m, n+1) (the flow rate over pi)."""
        return self.R**2 * self.u

    def meta(self) -> dict[str, Any]:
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
        }

    def save(self, path: str | os.PathLike) -> Path:
        """Write one .npz with arrays t, x, u, R, S, p (u_midpoints) and a JSON string ``meta``.

        The archive is not compressed (``np.savez``): float64 fields barely compress
        (8.05 MB raw, 5.90 MB deflated on the default run) and deflating costs
        0.39 s against 0.011 s, as long as the solve itself. :meth:`load` reads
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
                meta = json.loads(str(data["meta"]))
            sol = cls(
                **arrays,
                physics=PhysicalParameters(**meta["physics"]),
                # Files written before the layouts existed are the paper's layout.
                grid=GridParameters(**{"layout": "paper", **meta["grid"]}),
                scenario=Scenario(**meta["scenario"]),
                method=str(meta["method"]),
                options=dict(meta["options"]),
                stats=dict(meta["stats"]),
                success=bool(meta["success"]),
                message=str(meta["message"]),
            )
        except (ValueError, KeyError, TypeError, AttributeError, zipfile.BadZipFile,
                EOFError) as exc:
            raise ValueError(
                f"path = {os.fspath(path)!r} is not a solution written by Solution.save "
                f"({type(exc).__name__}: {exc}); admissible: an .npz with arrays t, x, u, R, "
                "S, p and meta"
            ) from None
        sol._check_shapes(path)
        return sol

    def _check_shapes(self, path: str | os.PathLike) -> None:
        m, nodes = self.t.size, self.grid.n + 1
        bad = [name for name in FIELD_NAMES if getattr(self, name).shape != (m, nodes)]
        if self.u_midpoints is not None and self.u_midpoints.shape != (m, self.grid.n):
            bad.append("u_midpoints")
        if self.t.ndim != 1 or self.x.shape != (nodes,) or bad:
            shapes = ", ".join(f"{k} {getattr(self, k).shape}" for k in ("t", "x", *FIELD_NAMES))
            raise ValueError(
                f"path = {os.fspath(path)!r} holds arrays of inconsistent shapes ({shapes}); "
                f"admissible: t (m,), x (n + 1,), fields (m, n + 1) with n = {self.grid.n}"
            )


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
