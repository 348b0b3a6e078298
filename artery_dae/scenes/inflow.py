"""The benchmark's periodic inflows, Fourier series read from the package data.

Boileau et al. 2015 (doi:10.1002/cnm.2732; provenance in ``data/README.md``) prescribe the
inflow of its common-carotid (CCA) and upper-thoracic-aorta (UTA) cases as

    Q(t) = S (a0 + sum_k a_k sin(2 pi k t / T + phi_k))

with 26 and 40 harmonics. :func:`load_inflow` reads one into a :class:`FourierInflow`,
which evaluates Q(t) and dQ/dt vectorised, in SI units (s, m^3/s) or, after
:meth:`FourierInflow.to_model`, in the model's units (the series keeps its form: time and
flow are only rescaled).
"""

from __future__ import annotations

import ast
import math
import operator
import re
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from artery_dae.scaling import Scaling

#: The inflows shipped with the package: name -> file in ``artery_dae/scenes/data``.
INFLOWS = {"cca": "cca_inflow_fourier.csv", "uta": "uta_inflow_fourier.csv"}

#: openBF's tables of the same inflows, one period (t [s], Q [m^3/s]).
TABLES = {"cca": "cca_inlet.dat", "uta": "uta_inlet.dat"}


@dataclass(frozen=True, eq=False)
class FourierInflow:
    """A periodic flow rate Q(t) = S (a0 + sum_k a_k sin(2 pi k t / T + phi_k)).

    Attributes
    ----------
    S : float
        Scale, in the flow's unit (m^3/s as read; model flow after :meth:`to_model`).
    T : float
        Period, in the time's unit (s as read).
    a0 : float
        Mean, in units of S.
    k : numpy.ndarray
        Harmonic numbers (integers >= 1).
    a, phi : numpy.ndarray
        Amplitudes (units of S) and phases [rad].
    """

    S: float
    T: float
    a0: float
    k: np.ndarray
    a: np.ndarray
    phi: np.ndarray

    def _phases(self, t: Any) -> np.ndarray:
        # (harmonics, times): one outer product, no loop over the harmonics.
        t = np.asarray(t, dtype=float)
        return (2.0 * np.pi / self.T) * np.multiply.outer(self.k, t) + self.phi.reshape(
            (-1,) + (1,) * t.ndim
        )

    def __call__(self, t: Any) -> Any:
        """Q(t), for a number or an array of times (the shape of ``t``)."""
        terms = np.tensordot(self.a, np.sin(self._phases(t)), axes=1)
        q = self.S * (self.a0 + terms)
        return float(q) if np.ndim(q) == 0 else q

    def rate(self, t: Any) -> Any:
        """dQ/dt at ``t``: S sum_k a_k (2 pi k / T) cos(2 pi k t / T + phi_k)."""
        weights = self.a * (2.0 * np.pi * self.k / self.T)
        q = self.S * np.tensordot(weights, np.cos(self._phases(t)), axes=1)
        return float(q) if np.ndim(q) == 0 else q

    @property
    def mean(self) -> float:
        """The mean over a period, S a0 (the sines average to zero)."""
        return self.S * self.a0

    def extremes(self, samples: int = 20_000) -> tuple[float, float, float, float]:
        """(t_min, Q_min, t_max, Q_max) over one period, from ``samples`` equally spaced
        times refined by Newton's method on dQ/dt (to round-off)."""
        t = np.linspace(0.0, self.T, samples, endpoint=False)
        q = self(t)
        found = []
        for i in (int(np.argmin(q)), int(np.argmax(q))):
            ti = self._refine(float(t[i]), self.T / samples)
            found += [float(ti), self(ti)]
        return tuple(found)

    def _refine(self, t: float, spacing: float) -> float:
        w = 2.0 * np.pi * self.k / self.T
        start = t
        for _ in range(20):
            phase = w * t + self.phi
            d1 = self.S * np.dot(self.a * w, np.cos(phase))
            d2 = -self.S * np.dot(self.a * w**2, np.sin(phase))
            step = d1 / d2 if d2 != 0 else 0.0
            t -= step
            if abs(step) < 1e-15 * self.T:
                break
        # Newton left the sample's neighbourhood: keep the sample (never worse than it).
        return t if abs(t - start) <= spacing else start

    def to_model(self, scaling: Scaling) -> FourierInflow:
        """The same inflow in model units: S / (pi R0^2 U0) and T / (R0 / U0).

        Read from SI units (S in m^3/s, T in s); the model's flow is Q = R^2 u
        (docs/units.md).
        """
        return FourierInflow(S=scaling.to_model(self.S, "flow"),
                             T=scaling.to_model(self.T, "time"),
                             a0=self.a0, k=self.k, a=self.a, phi=self.phi)


_OPERATORS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
              ast.Div: operator.truediv, ast.Pow: operator.pow}


def _number(text: str, what: str, path: str) -> float:
    """A header constant: a number or an arithmetic expression in numbers and pi
    ("pi*0.0126**2"), evaluated on its syntax tree (never by eval)."""

    def value(node: ast.AST) -> float:
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)):
            return float(node.value)
        if isinstance(node, ast.Name) and node.id == "pi":
            return math.pi
        if isinstance(node, ast.BinOp) and type(node.op) in _OPERATORS:
            return _OPERATORS[type(node.op)](value(node.left), value(node.right))
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            return -value(node.operand)
        raise ValueError(ast.unparse(node))

    try:
        return value(ast.parse(text.strip(), mode="eval").body)
    except (SyntaxError, ValueError, ZeroDivisionError):
        raise ValueError(
            f"{path}: {what} = {text.strip()!r} is not a number; admissible: a number or "
            "an expression in numbers and pi, e.g. 'pi*0.0126**2'"
        ) from None


def read_fourier(path: str | Path) -> FourierInflow:
    """Read a Fourier inflow file (format in ``data/README.md``) into SI units.

    Raises
    ------
    ValueError
        Naming the file and what is wrong: a header without T, S or a0, units other
        than t in s and Q in m^3/s, a period <= 0, rows that are not k, a_k, phi_k.
    """
    path = Path(path)
    lines = path.read_text().splitlines()
    header = lines[0] if lines else ""
    constants = dict(re.findall(r";\s*(\w+)\s*=\s*([^;]+)", header))
    for key in ("T", "S", "a0"):
        if key not in constants:
            raise ValueError(
                f"{path}: the first line gives no {key}; admissible: '# Q(t) = S * (a0 + "
                "sum_k a_k sin(2 pi k t / T + phi_k)), t in s, Q in m^3/s; T = 1.1 s; "
                "S = 1e-6; a0 = 6.5'"
            )
    if "t in s" not in header or "Q in m^3/s" not in header:
        raise ValueError(f"{path}: the first line does not say 't in s' and 'Q in m^3/s'; "
                         "admissible: those units")
    T = _number(constants["T"].removesuffix(" s").strip(), "T", str(path))
    if not T > 0:
        raise ValueError(f"{path}: T = {T!r} is out of range; admissible: a period > 0 s")
    try:
        rows = np.loadtxt(path, delimiter=",", skiprows=2, ndmin=2)
    except ValueError as error:
        raise ValueError(f"{path}: the harmonics are not rows k,a_k,phi_k ({error})") from None
    if rows.shape[1] != 3 or not np.all(np.isfinite(rows)):
        raise ValueError(f"{path}: the harmonics are not rows of three numbers k,a_k,phi_k")
    k = rows[:, 0]
    if np.any(k < 1) or np.any(k != np.round(k)):
        raise ValueError(f"{path}: k = {k.tolist()} are not all integers >= 1")
    return FourierInflow(S=_number(constants["S"], "S", str(path)), T=T,
                         a0=_number(constants["a0"], "a0", str(path)),
                         k=k.astype(int), a=rows[:, 1].copy(), phi=rows[:, 2].copy())


def data_file(name: str) -> Path:
    """The path of a package data file of ``artery_dae/scenes/data`` (installed with it)."""
    resource = resources.files("artery_dae.scenes") / "data" / name
    if not resource.is_file():
        raise ValueError(f"{name!r} is not a data file of artery_dae.scenes")
    return Path(str(resource))


def load_inflow(name: str) -> FourierInflow:
    """The benchmark's inflow ``"cca"`` or ``"uta"`` (:data:`INFLOWS`), in SI units."""
    if name not in INFLOWS:
        raise ValueError(f"inflow = {name!r} is not known; admissible: one of {list(INFLOWS)}")
    return read_fourier(data_file(INFLOWS[name]))


def load_table(name: str) -> tuple[np.ndarray, np.ndarray]:
    """openBF's table of the inflow ``"cca"`` or ``"uta"``: (t [s], Q [m^3/s]), one period."""
    if name not in TABLES:
        raise ValueError(f"table = {name!r} is not known; admissible: one of {list(TABLES)}")
    table = np.loadtxt(data_file(TABLES[name]), ndmin=2)
    return table[:, 0].copy(), table[:, 1].copy()
