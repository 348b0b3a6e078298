"""A flow rate Q(t) from a CSV table (columns ``t``, ``Q``): periodic, or held after its end.

Between the rows Q is the cubic Hermite interpolant with the slopes of the
three-point (non-uniform) differences, so that Q and dQ/dt are continuous: the end
pressure's equation of a prescribed flux holds dQ/dt (``docs/model.md``, "A
prescribed flux on the staggered grid"), and a rate that jumps at every row would
cost the integrator a restart at each. With a period T the table repeats: T must be
at least the table's span t_last - t_first; a longer T closes the gap from the last
row to the first one's repeat, and T equal to the span asks the last Q to equal the
first. Without a period Q is held at the first value before the table and at the
last after it (the slopes there are 0, so the rate stays continuous).
"""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass

import numpy as np

from .checks import shown

ADMISSIBLE = "a readable CSV file with a header row t,Q and at least two rows of numbers"


@dataclass(frozen=True, eq=False)
class FlowTable:
    """Q(t) from the rows (t_k, Q_k) (see the module's text).

    Parameters
    ----------
    t, Q : arrays, shape (m,)
        Strictly increasing times and the flow rates R^2 u (the model's units).
    period : float or None
        The period (>= t[-1] - t[0]); None: held after the end.
    source : str
        Where the rows come from (the file), for messages and metadata.
    """

    t: np.ndarray
    Q: np.ndarray
    period: float | None = None
    source: str = ""

    def __post_init__(self) -> None:
        t, Q = np.asarray(self.t, dtype=float), np.asarray(self.Q, dtype=float)
        span = float(t[-1] - t[0])
        if self.period is not None:
            if self.period < span:
                raise ValueError(
                    f"q_in_period = {shown(self.period)} is shorter than the table "
                    f"{self.source} (t from {t[0]:g} to {t[-1]:g}); admissible: "
                    f"q_in_period >= {span:g}"
                )
            if self.period > span:
                t, Q = np.append(t, t[0] + self.period), np.append(Q, Q[0])
            elif abs(Q[-1] - Q[0]) > 1e-12 * max(1.0, np.abs(Q).max()):
                raise ValueError(
                    f"q_in_period = {shown(self.period)} is the span of the table "
                    f"{self.source}, whose last Q = {Q[-1]:g} is not its first Q = "
                    f"{Q[0]:g}; admissible: a longer period, or the last Q equal to the first"
                )
        h = np.diff(t)
        d = np.diff(Q) / h
        m = np.empty_like(Q)
        # Three-point slopes (exact for a parabola) inside; at the ends the periodic
        # neighbour's, or 0 for a held table.
        m[1:-1] = (h[:-1] * d[1:] + h[1:] * d[:-1]) / (h[:-1] + h[1:])
        if self.period is not None:
            m[0] = m[-1] = (h[-1] * d[0] + h[0] * d[-1]) / (h[0] + h[-1])
        else:
            m[0] = m[-1] = 0.0
        object.__setattr__(self, "_knots", (t, Q, m))

    @classmethod
    def read(cls, path: str | os.PathLike, period: float | None = None) -> FlowTable:
        """The table of a CSV file (header ``t,Q``; more columns are ignored).

        Raises
        ------
        ValueError
            A file that cannot be read, without the columns t and Q, with a row that is
            not two finite numbers, with fewer than two rows, with t not strictly
            increasing; a period shorter than the table.
        """
        where = f"q_in_file = {os.fspath(path)!r}"
        try:
            with open(path, newline="", encoding="utf-8") as f:
                rows = list(csv.DictReader(f))
        except (OSError, UnicodeDecodeError, csv.Error) as exc:
            reason = getattr(exc, "strerror", None) or exc
            raise ValueError(f"{where} cannot be read ({reason}); admissible: "
                             f"{ADMISSIBLE}") from None
        if not rows or not {"t", "Q"} <= set(rows[0]):
            raise ValueError(f"{where} has no columns t and Q; admissible: {ADMISSIBLE}")
        try:
            t = np.array([float(r["t"]) for r in rows])
            Q = np.array([float(r["Q"]) for r in rows])
        except (TypeError, ValueError):
            raise ValueError(f"{where} has a row that is not two numbers; admissible: "
                             f"{ADMISSIBLE}") from None
        if t.size < 2 or not (np.all(np.isfinite(t)) and np.all(np.isfinite(Q))):
            raise ValueError(f"{where} has {t.size} rows or a number that is not finite; "
                             f"admissible: {ADMISSIBLE}")
        bad = np.flatnonzero(np.diff(t) <= 0.0)
        if bad.size:
            k = int(bad[0]) + 1
            raise ValueError(f"{where}: t is not increasing at row {k + 1} (t = {t[k]:g} "
                             f"after {t[k - 1]:g}); admissible: strictly increasing t")
        return cls(t, Q, period, os.fspath(path))

    def _locate(self, time: float) -> tuple[int, float, float]:
        """(interval k, h_k, s in [0, 1]) of a time, after the periodic wrap or the hold."""
        t, _, _ = self._knots
        if self.period is not None:
            time = t[0] + (time - t[0]) % self.period
        time = min(max(time, t[0]), t[-1])
        k = int(min(np.searchsorted(t, time, side="right") - 1, t.size - 2))
        h = float(t[k + 1] - t[k])
        return k, h, (time - t[k]) / h

    def __call__(self, time: float) -> float:
        """Q at ``time``."""
        _, Q, m = self._knots
        k, h, s = self._locate(time)
        h00, h10 = (1 + 2 * s) * (1 - s) ** 2, s * (1 - s) ** 2
        h01, h11 = s * s * (3 - 2 * s), s * s * (s - 1)
        return float(h00 * Q[k] + h10 * h * m[k] + h01 * Q[k + 1] + h11 * h * m[k + 1])

    def rate(self, time: float) -> float:
        """dQ/dt at ``time`` (0 in the hold)."""
        t, Q, m = self._knots
        if self.period is None and not t[0] < time < t[-1]:
            return 0.0
        k, h, s = self._locate(time)
        d00, d10 = 6 * s * (s - 1), (1 - s) * (1 - 3 * s)
        d01, d11 = -d00, s * (3 * s - 2)
        return float((d00 * Q[k] + d01 * Q[k + 1]) / h + d10 * m[k] + d11 * m[k + 1])
