"""Accuracy-targeted runs: the grid n and IDA's rtol chosen for a target error of R.

:func:`solve_to` (and ``simulate(..., target_error=...)``, ``artery-dae run
--target-error``) returns the solution of the chosen (n, rtol) with
``error_estimate``, the estimated max over nodes and output times of
|R - R_exact| of that run, and ``chosen``, the choice and the trials behind it.

The error of a run is taken as a space part C(x, t) n^-p plus a time part
tau(x, t; rtol) that depends on rtol and hardly on n (measured: the time error at
a given rtol varies by at most 1.43 times between n = 32 and n = 1024, no trend
with n; docs/performance.md). Every run is at atol = rtol / 100 and the spec's
max_order (lower orders did not pay: docs/performance.md).

1. **Pilots** n0, 2 n0, 4 n0, ... at ``RTOL_PILOT``. From three of them the
   observed order p_obs = log2(d1 / d2) of the successive max differences; the
   doubling stops once p_obs is in ``ASYMPTOTIC`` and the grid needed,
   sqrt(C / space budget) with C = d2 / (2^p - 1) n^p, is at most
   ``PILOT_REACH`` times the finest pilot n_p (or n_p reaches ``PILOT_MAX``).
   The order used is p = min(2, p_obs) (scheme order 2): an order still falling
   towards 2 from above makes the estimate larger, one still rising from below
   is taken at its observed value.
2. **Time probes** on the coarsest pilot n0, rtol in decades from
   ``RTOL_PILOT`` down: tau(rtol) = ``TIME_SAFETY`` * 10/9 * max |R(rtol) -
   R(rtol / 10)| (a global error proportional to rtol gives the 10/9; the safety
   factor covers the variation with n and an error less than proportional).
   Each candidate rtol gives the smallest grid n(rtol) (a pilot from 2 n0 up, or
   a multiple of n_p or n_p / 2) whose predicted space part is ``SPACE_AIM`` of
   what the target leaves; the cheapest by the cost
   model n * (steps at rtol on n0) is run. The probing stops when a tighter
   rtol cannot beat the best (n can only fall to sqrt(C / target)), or at
   ``ROUND_OFF_MARGIN`` times IDA's round-off floor at n
   (:func:`artery_dae.solvers.ida.floor_at`).
3. **Estimate of the returned run** n_f: Richardson against the finest pilot g
   below n_f that divides it (k = n_f / g), on g's nodes, bounding the pilot's
   and the run's time errors::

       space = (max |R_g - R_nf| + tau(RTOL_PILOT) + tau(rtol)) / (k^p - 1)
       R_max = space + tau(rtol)

   (the sum of maxima, an upper bound of the max of the pointwise sum).
   ``R_mid`` per output time: the same at x = L/2 with the differences at each
   time and tau's max. If R_max exceeds the target, n grows by the measured
   space part (at most ``MAX_REFINES`` times). Pilots that stop at ``PILOT_MAX``
   with p_obs outside ``ASYMPTOTIC`` double the space part
   (``NOT_ASYMPTOTIC_SAFETY``).

A target that needs n above ``n_max`` or an rtol below the floor raises
ValueError with the best reachable under the fitted model.

Where it can fail (what the estimator cannot see): a pilot order that looks
asymptotic on the max differences but is not pointwise; a time error that grows
with n (steep fronts that need small steps only on fine grids) or whose n0 probe
is unrepresentative; errors between output times, and at nodes of n_f that are
not pilot nodes (the Richardson difference is taken on the pilot's nodes).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

from .orders import observed_orders
from .solvers.ida import floor_at

if TYPE_CHECKING:
    from .params import GridParameters
    from .solution import Solution
    from .solvers.ida import IDAOptions

#: The candidate rtols, the pilots' first and decades down (each probed against the next).
RTOLS = (1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
#: rtol of the pilot grids, and the loosest rtol chosen.
RTOL_PILOT = RTOLS[0]
#: Factor on the measured time difference (see the module docstring).
TIME_SAFETY = 2.0
#: The chosen rtol stays at least this many times above the round-off floor.
ROUND_OFF_MARGIN = 3.0
#: The share of the space budget aimed at (room for the fit of C).
SPACE_AIM = 0.9
#: The coarsest pilot grid (also the grid of the time probes).
PILOT_N = 32
#: The pilot doubling stops once the grid needed is at most this many times the last.
PILOT_REACH = 16
#: The pilots stop doubling here whatever the order.
PILOT_MAX = 1024
#: Observed orders taken as asymptotic (the scheme is second order).
ASYMPTOTIC = (1.8, 2.3)
#: Factor on the space estimate when the pilots stop at PILOT_MAX with an observed order
#: outside ASYMPTOTIC (a guard: none of the measured cases needs it).
NOT_ASYMPTOTIC_SAFETY = 2.0
N_MAX = 8192
MAX_REFINES = 3


@runtime_checkable
class TargetedRun(Protocol):
    """What :func:`solve_run_to` reads of a run: a dataclass (its trials are
    ``dataclasses.replace`` copies) with these fields and :meth:`solve`.

    :class:`artery_dae.run.Run` is one; a protocol, since :mod:`artery_dae.run` imports
    this module for ``simulate(..., target_error=...)``.
    """

    method: str
    grid: GridParameters
    options: IDAOptions

    def solve(self, progress=None, clock=None) -> Solution:
        """The run's solution."""
        ...


@runtime_checkable
class TargetedSpec(Protocol):
    """What :func:`solve_to` reads of a run specification (:class:`artery_dae.spec.RunSpec`
    is one; it imports :mod:`artery_dae.run`, which imports this module)."""

    method: str

    def build(self) -> TargetedRun:
        """The validated run."""
        ...


def check_target_error(target_error: float) -> None:
    """ValueError unless ``target_error`` is a positive finite number (not a bool)."""
    if (isinstance(target_error, bool) or not isinstance(target_error, int | float)
            or not math.isfinite(target_error) or target_error <= 0):
        raise ValueError(f"target_error = {target_error!r} is out of range; admissible: a "
                         "positive finite number")


def choose_and_solve(solve_at: Callable[[int, float], Solution], target_error: float, *,
                     n_max: int = N_MAX, pilot_n: int = PILOT_N,
                     max_order: int | None = None,
                     clock: Callable[[], float] = time.process_time) -> Solution:
    """The core of :func:`solve_to`: ``solve_at(n, rtol)`` runs one trial.

    Parameters
    ----------
    solve_at : callable (n, rtol) -> Solution
        One run on n cells at that rtol (atol = rtol / 100).
    target_error : float
        The target of the max over nodes and output times of |R - R_exact|.
    n_max, pilot_n : int
        The largest grid allowed; the coarsest pilot (>= 8, even).
    max_order : int, optional
        IDA's max_order of the runs, reported in ``chosen``.
    clock : callable () -> float
        The CPU clock of the trials' costs (``time.process_time``).

    Returns
    -------
    Solution
        The returned run, with ``error_estimate`` and ``chosen`` set (see the
        module docstring).

    Raises
    ------
    ValueError
        A target that is not a positive finite number, a bad pilot_n, or a target
        that cannot be met under ``n_max`` and the round-off floor (naming the
        best reachable).
    """
    check_target_error(target_error)
    if isinstance(pilot_n, bool) or not isinstance(pilot_n, int) or pilot_n < 8 or pilot_n % 2:
        raise ValueError(f"pilot_n = {pilot_n!r} is out of range; admissible: an even "
                         "integer >= 8")
    if isinstance(n_max, bool) or not isinstance(n_max, int) or n_max < 4 * pilot_n:
        raise ValueError(f"n_max = {n_max!r} is out of range; admissible: an integer >= "
                         f"4 pilot_n = {4 * pilot_n}")
    runs: dict[tuple[int, float], Solution] = {}
    trials: list[dict[str, Any]] = []

    def get(n: int, rtol: float, role: str) -> Solution:
        key = (n, rtol)
        if key not in runs:
            start = clock()
            sol = solve_at(n, rtol)
            runs[key] = sol
            trials.append({"n": n, "rtol": rtol, "role": role, "cpu_s": clock() - start,
                           "steps": int(sol.stats.get("steps", 0))})
        return runs[key]

    def difference(coarse: Solution, fine: Solution) -> np.ndarray:
        """|R_coarse - R_fine| on the coarse nodes, shape (m, n_coarse + 1)."""
        return np.abs(coarse.R - fine.R[:, ::fine.grid.n // coarse.grid.n])

    # 1. pilots at RTOL_PILOT, doubling until the order looks asymptotic and the grid
    #    needed is in reach
    pilots = [pilot_n, 2 * pilot_n]
    for n in pilots:
        get(n, RTOL_PILOT, "pilot")
    diffs = [float(difference(runs[pilots[0], RTOL_PILOT], runs[pilots[1], RTOL_PILOT]).max())]
    orders: list[float] = []
    while True:
        n = 2 * pilots[-1]
        diffs.append(float(difference(runs[pilots[-1], RTOL_PILOT],
                                      get(n, RTOL_PILOT, "pilot")).max()))
        pilots.append(n)
        orders.append(float(observed_orders(diffs[-2:], 1.0 / np.array(pilots[-3:]))[0]))
        p_obs = orders[-1]
        p = min(2.0, p_obs) if math.isfinite(p_obs) and p_obs > 0.5 else 0.5
        C = diffs[-1] / (2.0**p - 1.0) * n**p
        n_need = (C / (SPACE_AIM * target_error)) ** (1 / p)
        asymptotic = ASYMPTOTIC[0] <= p_obs <= ASYMPTOTIC[1]
        if (asymptotic and n_need <= PILOT_REACH * n) or 2 * n > min(PILOT_MAX, n_max):
            break
    n_p = pilots[-1]
    # not asymptotic at PILOT_MAX: the Richardson estimate is only a guess; doubled
    space_safety = 1.0 if asymptotic else NOT_ASYMPTOTIC_SAFETY

    # 2. time probes on the coarsest pilot; candidates rtol -> (n, predicted cost)
    def tau(j: int) -> float:
        loose = get(pilot_n, RTOLS[j], "time probe")
        tight = get(pilot_n, RTOLS[j + 1], "time probe")
        return TIME_SAFETY * 10.0 / 9.0 * float(np.abs(loose.R - tight.R).max())

    def grid_for(space_budget: float) -> int:
        """The smallest grid with C n^-p <= SPACE_AIM * space_budget: a pilot from
        2 n0 up (Richardson against the pilot below it), or a multiple of n_p."""
        return grid_at_least((space_safety * C / (SPACE_AIM * space_budget)) ** (1 / p))

    def grid_at_least(need: float) -> int:
        """The smallest pilot from 2 n0 up, or multiple of n_p or n_p / 2, >= need."""
        if need <= n_p:
            return next(g for g in pilots[1:] if g >= need)
        return min(g * math.ceil(need / g - 1e-9) for g in (n_p, n_p // 2))

    def reference(n: int) -> int:
        """The pilot the returned grid n is compared with: the finest below n dividing n."""
        return max(g for g in pilots if g < n and n % g == 0)

    def contamination(rtol: float) -> float:
        return taus[RTOL_PILOT] + taus[rtol]

    taus: dict[float, float] = {}
    candidates: list[dict[str, Any]] = []
    best: dict[str, Any] | None = None
    for j, rtol in enumerate(RTOLS[:-1]):
        n_floor = grid_at_least((C / target_error) ** (1 / p))
        if rtol < ROUND_OFF_MARGIN * floor_at(max(n_floor, pilot_n)):
            break
        if best is not None:
            # a tighter rtol costs more steps; n cannot fall below n_floor
            steps_here = runs[pilot_n, rtol].stats.get("steps", 1)
            if n_floor * steps_here >= best["cost_model"]:
                break
        taus[rtol] = tau(j)
        left = target_error - taus[rtol]
        if left <= 0:
            candidates.append({"rtol": rtol, "time": taus[rtol], "n": None})
            continue
        # the Richardson contamination takes a share of the budget too: the grid
        # that leaves room for it (a fixed point; n grows while the room is short)
        n_c = grid_for(left)
        for _ in range(8):
            room = left - contamination(rtol) / ((n_c / reference(n_c))**p - 1.0)
            n_next = grid_for(room) if room > 0 else grid_at_least(2 * n_c)
            if n_next <= n_c or n_next > n_max:
                n_c = max(n_c, n_next)
                break
            n_c = n_next
        steps = runs[pilot_n, rtol].stats.get("steps", 1)
        cand = {"rtol": rtol, "time": taus[rtol], "n": n_c,
                "cost_model": n_c * steps}
        candidates.append(cand)
        if n_c <= n_max and rtol >= ROUND_OFF_MARGIN * floor_at(n_c) and (
                best is None or cand["cost_model"] < best["cost_model"]):
            best = cand
    if best is None:
        raise _unreachable(target_error, C, p, n_max, taus)
    rtol = best["rtol"]
    tau_f = taus[rtol]

    # 3. the returned run, a multiple of n_p (or n_p itself); Richardson against the
    #    finest pilot below it; refined until the estimate meets the target
    n_f = best["n"]
    for attempt in range(MAX_REFINES + 1):
        if n_f > n_max:
            raise _unreachable(target_error, C, p, n_max, taus)
        ref = reference(n_f)
        sol = get(n_f, rtol, "returned")
        coarse = runs[ref, RTOL_PILOT]
        k = n_f // ref
        denominator = k**p - 1.0
        d = difference(coarse, sol)
        space_max = space_safety * (float(d.max()) + contamination(rtol)) / denominator
        estimate = space_max + tau_f
        if estimate <= target_error:
            break
        trials[-1]["role"] = "rejected"
        if attempt == MAX_REFINES:
            raise ValueError(
                f"target_error = {target_error:g} was not met after {MAX_REFINES} "
                f"refinements: the best estimate is {estimate:.2g} at n = {n_f}, rtol = "
                f"{rtol:.2g}; admissible: target_error >= {estimate:.2g}")
        # the measured space part, scaled with n^-p, against what the target leaves
        factor = (space_max / (SPACE_AIM * (target_error - tau_f))) ** (1 / p)
        n_f = grid_at_least(max(n_f * factor, n_f + 1))
    for t in trials:
        if (t["n"], t["rtol"]) == (n_f, rtol) and "returned" not in t["role"]:
            t["role"] += ", returned"
    mid = coarse.grid.n // 2
    space_mid = space_safety * (d[:, mid] + contamination(rtol)) / denominator
    sol.error_estimate = {
        "R_max": estimate, "space": space_max, "time": tau_f, "target": target_error,
        "R_mid": (space_mid + tau_f).tolist(),
        "order": p, "observed_orders": orders, "asymptotic": asymptotic,
        "method": (f"space: Richardson of n = {n_f} against the pilot n = {ref} (ratio {k}, "
                   f"order {p:.3g}) plus the time errors of both; time: {TIME_SAFETY:g} * "
                   f"10/9 * max |R(rtol) - R(rtol/10)| on n = {pilot_n}"),
    }
    cost = sum(t["cpu_s"] for t in trials)
    sol.chosen = {
        "n": n_f, "rtol": rtol, "atol": rtol / 100, "max_order": max_order,
        "why": (f"pilots n = {pilots[0]}..{n_p} at rtol {RTOL_PILOT:g} gave C n^-{p:.3g} with "
                f"C = {C:.3g} (observed orders {', '.join(f'{o:.3g}' for o in orders)}); of the "
                f"candidate rtols, {rtol:g} gives the cheapest (n, rtol) by the cost model (n * "
                f"steps on n0); estimate {estimate:.3g} <= target {target_error:g}; "
                f"max_order kept (lower orders did not pay, docs/performance.md)"),
        "candidates": candidates, "trials": trials, "cost_cpu_s": cost,
    }
    return sol


def _unreachable(target_error: float, C: float, p: float, n_max: int,
                 taus: dict[float, float]) -> ValueError:
    """The refusal of a target out of reach, with the best reachable under the model."""
    tightest = min(taus.values()) if taus else float("nan")
    best = C / n_max**p + tightest
    return ValueError(
        f"target_error = {target_error:g} cannot be met: the best reachable is about "
        f"{best:.2g} (space C n^-p = {C / n_max**p:.2g} at n_max = {n_max}, time "
        f"{tightest:.2g} at the tightest rtol above {ROUND_OFF_MARGIN:g} times IDA's "
        f"round-off floor); admissible: target_error >= {best:.2g}, or a larger n_max")


def solve_to(spec: TargetedSpec, target_error: float, *, n_max: int = N_MAX,
             pilot_n: int = PILOT_N) -> Solution:
    """Run ``spec`` (IDA) on the grid and rtol chosen for ``target_error``.

    The spec's n, rtol and atol are replaced (atol = rtol / 100); its other fields,
    max_order included, are kept. See the module docstring for the estimate.

    Raises
    ------
    ValueError
        A spec whose method is not IDA, a bad target, or a target that cannot be met.
    """
    if spec.method != "ida":
        raise ValueError(f"method = {spec.method!r} with target_error; admissible: 'ida' "
                         "(the trapezoid's dt is not chosen)")
    return solve_run_to(spec.build(), target_error, n_max=n_max, pilot_n=pilot_n)


def solve_run_to(run: TargetedRun, target_error: float, *, progress=None, clock=None,
                 n_max: int = N_MAX, pilot_n: int = PILOT_N) -> Solution:
    """:func:`solve_to` for a built :class:`~artery_dae.run.Run` (IDA): its trials are the
    run with n, rtol and atol = rtol / 100 replaced, each solved with ``progress`` and
    ``clock`` (``simulate(..., target_error=...)``)."""
    if run.method != "ida":
        raise ValueError(f"method = {run.method!r} with target_error; admissible: 'ida' "
                         "(the trapezoid's dt is not chosen)")

    def solve_at(n: int, rtol: float) -> Solution:
        trial = replace(run, grid=replace(run.grid, n=n),
                        options=replace(run.options, rtol=rtol, atol=rtol / 100))
        return trial.solve(progress, clock)

    return choose_and_solve(solve_at, target_error, n_max=n_max, pilot_n=pilot_n,
                            max_order=run.options.max_order)
