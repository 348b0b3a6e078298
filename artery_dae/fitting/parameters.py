"""The parameters a fit can estimate, their coordinates and their default bounds.

The fit works in coordinates z of the parameters theta: z = log theta for the
positive ones (c, c1, c3, gamma, eps, St, the Windkessel's r1, r2, compliance, the
resistance's r_out: those declared with a lower bound 0): a relative step is the
same step at c = 5 and at c = 1000, an estimate stays positive, and the Jacobian's
columns have comparable sizes; z = theta / scale for dp and q_in, which may be of
either sign (scale: |theta| of the start, at least 1).

Default bounds: c in the paper's admissible range [5, 1000]
(:data:`artery_dae.walls.base.C_ADMISSIBLE_MIN`, ``_MAX``; with
``allow_inadmissible_c``, [0.05, 1e5]); gamma in [1e-2, 1e2] (gamma = 0, the elastic
wall, is admissible but not on a log scale, and below 1e-2 the runs ring for long and
cost many steps: docs/stability.md); eps in (0, p_ref) as [1e-3, 0.999] p_ref; the
others within a factor 10 of their start, dp within -+ 10 scale.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..checks import check_finite
from ..scenarios import sensitivity_parameters
from ..spec import RunSpec
from ..walls.base import C_ADMISSIBLE_MAX, C_ADMISSIBLE_MIN

#: The parameters a fit can estimate: the forward sensitivities' parameters, from the
#: components' declarations (:func:`artery_dae.scenarios.sensitivity_parameters`).
FIT_PARAMETERS = tuple(sensitivity_parameters())
#: Parameters fitted as theta / scale: those declared without a lower bound (of either
#: sign: dp, q_in); the others, declared >= 0 or > 0, as log theta.
LINEAR = tuple(name for name, p in sensitivity_parameters().items() if p.low is None)
GAMMA_BOUNDS = (1e-2, 1e2)


def default_bounds(name: str, spec: RunSpec, start: float) -> tuple[float, float]:
    """The default bounds of parameter ``name`` (see the module docstring)."""
    if name == "c":
        return (0.05, 1e5) if spec.allow_inadmissible_c else (C_ADMISSIBLE_MIN,
                                                              C_ADMISSIBLE_MAX)
    if name == "gamma":
        return GAMMA_BOUNDS
    if name == "eps":
        return 1e-3 * spec.p_ref, 0.999 * spec.p_ref
    if name in LINEAR:
        scale = max(abs(start), 1.0)
        return start - 10.0 * scale, start + 10.0 * scale
    return start / 10.0, start * 10.0


@dataclass(frozen=True)
class Coordinates:
    """The fitted parameters, their start, bounds and the map to the fit's coordinates z.

    Parameters
    ----------
    names : tuple of str
        Fitted parameters, from :data:`FIT_PARAMETERS`, distinct.
    start : tuple of float
        Their values at the start (the case's values unless a start says otherwise).
    lower, upper : tuple of float
        Their bounds.
    scale : tuple of float
        For the linear ones (dp): z = theta / scale.
    """

    names: tuple[str, ...]
    start: tuple[float, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    scale: tuple[float, ...]

    @classmethod
    def of(cls, names: Sequence[str], spec: RunSpec,
           bounds: Mapping[str, Sequence[float]] | None = None) -> Coordinates:
        """The coordinates of ``names`` about the values of ``spec``.

        Raises
        ------
        ValueError
            An unknown or repeated name, no name; bounds of a parameter not fitted, not
            two finite numbers with low < high, or (log coordinates) low <= 0.
        """
        names = _check_names(names)
        bounds = dict(bounds or {})
        for key in bounds:
            if key not in names:
                raise ValueError(f"bounds for {key!r}, which is not fitted; admissible: "
                                 f"bounds of {', '.join(names)}")
        start, lower, upper, scale = [], [], [], []
        for name in names:
            theta = check_finite(name, getattr(spec, name))
            low, high = bounds.get(name, default_bounds(name, spec, theta))
            low, high = check_finite(f"bounds[{name!r}][0]", low), check_finite(
                f"bounds[{name!r}][1]", high)
            if not low < high or (name not in LINEAR and low <= 0):
                need = "low < high" + ("" if name in LINEAR else ", low > 0 (log scale)")
                raise ValueError(f"bounds[{name!r}] = ({low:g}, {high:g}); admissible: {need}")
            start.append(theta)
            lower.append(low)
            upper.append(high)
            scale.append(max(abs(theta), 1.0) if name in LINEAR else 1.0)
        return cls(names, tuple(start), tuple(lower), tuple(upper), tuple(scale))

    # --------------------------------------------------------------- the map
    def _log(self) -> np.ndarray:
        return np.array([n not in LINEAR for n in self.names])

    def to_z(self, theta: Sequence[float]) -> np.ndarray:
        theta = np.asarray(theta, dtype=float)
        return np.where(self._log(), np.log(np.abs(theta) + (theta == 0)),
                        theta / np.array(self.scale))

    def to_theta(self, z: Sequence[float]) -> np.ndarray:
        z = np.asarray(z, dtype=float)
        return np.where(self._log(), np.exp(z), z * np.array(self.scale))

    def dtheta_dz(self, z: Sequence[float]) -> np.ndarray:
        """d theta / dz of each parameter (theta for log coordinates, the scale else)."""
        z = np.asarray(z, dtype=float)
        return np.where(self._log(), np.exp(z), np.array(self.scale))

    def values(self, z: Sequence[float]) -> dict[str, float]:
        """The case fields of the parameters at z."""
        return {n: float(v) for n, v in zip(self.names, self.to_theta(z), strict=True)}

    def start_values(self) -> dict[str, float]:
        return dict(zip(self.names, self.start, strict=True))

    def z_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return self.to_z(self.lower), self.to_z(self.upper)

    def start_z(self, start: Mapping[str, Any] | None = None) -> np.ndarray:
        """z of a start: the given values, the case's for the parameters it leaves out.

        Raises
        ------
        ValueError
            A key that is not fitted, a value that is not a finite number within bounds.
        """
        start = dict(start or {})
        theta = []
        for key in start:
            if key not in self.names:
                raise ValueError(f"start {start!r} sets {key!r}, which is not fitted; "
                                 f"admissible: values of {', '.join(self.names)}")
        for name, default, low, high in zip(self.names, self.start, self.lower, self.upper,
                                            strict=True):
            v = check_finite(f"start {name}", start.get(name, default))
            if not low <= v <= high:
                raise ValueError(f"start {name} = {v:g} is outside the bounds; admissible: "
                                 f"[{low:g}, {high:g}]")
            theta.append(v)
        return self.to_z(theta)


def _check_names(names: Sequence[str]) -> tuple[str, ...]:
    if isinstance(names, str):
        names = (names,)
    names = tuple(names)
    if not names:
        raise ValueError("params = () fits nothing; admissible: one or more of "
                         f"{', '.join(FIT_PARAMETERS)}")
    for name in names:
        if name not in FIT_PARAMETERS:
            raise ValueError(f"params: {name!r} cannot be fitted; admissible: "
                             f"{', '.join(FIT_PARAMETERS)}")
    if len(set(names)) != len(names):
        raise ValueError(f"params = {names!r} names a parameter twice; admissible: distinct "
                         "names")
    return names
