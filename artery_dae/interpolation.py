"""The fields of a Solution between its output times: cubic Hermite on the stored rates.

Between two output times t_k < t_(k+1) every stored value (node fields u, R, S, p and
the midpoint velocity) is the cubic that matches the value and the time derivative
(``Solution.rates``) at both ends, the same interpolant the trapezoidal rule uses
between its steps. Its error is O(dt_out^4) times the fourth time derivative, against
O(dt_out^2) times the second for linear interpolation (``kind="linear"``, which needs no
rates): the measured errors on the default run are in ``tests/test_interpolation.py``.
At an output time both give the stored value exactly.

The first interval of a run is the exception. At t0 the fluid turns inviscid and the
end pressures switch (:mod:`artery_dae.problem`): an initial layer, a few 1e-5 long on
the default grid, in which u and p change by O(1) at rates of 1e2 to 1e4 (the stored
rate at t0 is that of the layer, checked against finite differences of outputs 1e-7
apart). No output spacing in use resolves it, and a cubic that follows that rate over a
whole interval overshoots by dt_out |y'(t0)| (u off by 1 at dt_out = 0.05). On
[t0, t1], when t0 is the run's start, the interpolant is therefore the quadratic that
matches y(t0), y(t1) and y'(t1): measured, it is slightly better than linear there, and
neither resolves the layer.
"""

from __future__ import annotations

import numpy as np

from .checks import shown
from .constants import T0
from .outputs import Outputs

#: Interpolation kinds of :func:`fields_at`.
KINDS = ("hermite", "linear")
#: What is interpolated: the node fields and, in the staggered layout, the midpoint velocity.
INTERPOLATED = ("u", "R", "S", "p", "u_midpoints")


def check_times(sol: Outputs, t) -> np.ndarray:
    """``t`` as a float array, checked to lie within the solution's output times.

    Raises
    ------
    ValueError
        ``t`` not numbers, not finite, or outside [t0, t_end] = [sol.t[0], sol.t[-1]].
    """
    t0, t_end = float(sol.t[0]), float(sol.t[-1])
    admissible = f"admissible: finite times within [t0, t_end] = [{t0:g}, {t_end:g}]"
    try:
        times = np.asarray(t, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"t = {t!r:.80} is not a number or an array of numbers; "
                         f"{admissible}") from None
    flat = times.ravel()
    bad = np.flatnonzero(~(np.isfinite(flat) & (flat >= t0) & (flat <= t_end)))
    if bad.size:
        k = int(bad[0])
        where = "t" if times.ndim == 0 else f"t[{k}]" if times.ndim == 1 else \
            f"t[{', '.join(map(str, np.unravel_index(k, times.shape)))}]"
        raise ValueError(f"{where} = {shown(float(flat[k]))} is out of range; {admissible}")
    return times


def fields_at(sol: Outputs, t, kind: str = "hermite") -> dict[str, np.ndarray]:
    """The fields of ``sol`` at times ``t`` within its output times.

    Parameters
    ----------
    sol : Outputs
        A :class:`~artery_dae.solution.Solution`, or any object with its outputs.
    t : float or array of floats
        Times (nondimensional, as ``sol.t``) within [sol.t[0], sol.t[-1]], in any order.
    kind : {"hermite", "linear"}
        "hermite": cubic Hermite on the values and the rates (``sol.rates``);
        "linear": linear between the two neighbouring output times.

    Returns
    -------
    dict of arrays
        "t" (the times, as given) and "u", "R", "S", "p" of shape ``t.shape + (n+1,)``
        (and "u_midpoints", shape ``t.shape + (n,)``, in the staggered layout), in the
        fields' units (nondimensional).

    Raises
    ------
    ValueError
        ``t`` outside [t0, t_end] or not finite; ``kind`` not known; "hermite" for a
        solution without rates.
    """
    if kind not in KINDS:
        raise ValueError(f"kind = {kind!r} is not known; admissible: {', '.join(KINDS)}")
    if kind == "hermite" and sol.rates is None:
        raise ValueError(
            "kind = 'hermite' needs the fields' rates, and this solution has none (saved "
            "before they were stored, or from a stepper without y'); admissible: "
            "kind = 'linear'"
        )
    times = check_times(sol, t)
    names = [k for k in INTERPOLATED if getattr(sol, k) is not None]
    tq = times.ravel()
    m = sol.t.size
    if m == 1:  # a single output time: t can only be that one
        out = {k: np.repeat(getattr(sol, k), tq.size, axis=0) for k in names}
    else:
        k = np.clip(np.searchsorted(sol.t, tq, side="right") - 1, 0, m - 2)
        h = (sol.t[k + 1] - sol.t[k])[:, None]
        s = (tq[:, None] - sol.t[k][:, None]) / h
        out = {}
        for name in names:
            f = getattr(sol, name)
            if kind == "linear":
                out[name] = (1.0 - s) * f[k] + s * f[k + 1]
                continue
            r = sol.rates[name]
            h00 = (1.0 + 2.0 * s) * (1.0 - s) ** 2
            h10 = s * (1.0 - s) ** 2
            h01 = s * s * (3.0 - 2.0 * s)
            h11 = s * s * (s - 1.0)
            value = h00 * f[k] + h10 * h * r[k] + h01 * f[k + 1] + h11 * h * r[k + 1]
            if sol.t[0] == T0:
                # The initial layer: the quadratic through y(t0), y(t1) with y'(t1).
                first = k == 0
                s1, h1 = s[first], h[first]
                delta, slope = f[1] - f[0], h1 * r[1]
                value[first] = f[0] + s1 * (2.0 * delta - slope) + s1 * s1 * (slope - delta)
            out[name] = value
    result = {"t": times}
    for name in names:
        result[name] = out[name].reshape(*times.shape, -1)
    return result
