"""Accuracy-targeted runs: the layout, the grid n and IDA's rtol chosen for a target error of R.

:func:`solve_to` (and ``simulate(..., target_error=...)``, ``artery-dae run
--target-error``) returns the solution of the chosen (layout, n, rtol) with
``error_estimate``, the estimated max over nodes and output times of
|R - R_exact| of that run, and ``chosen``, the choice and the trials behind it.

**Layouts.** By default a targeted run plans only its own layout. With ``layouts``
given (``solve_to(..., layouts=("staggered", "staggered4"))``, ``artery-dae run
--target-layouts staggered staggered4``; :data:`TARGET_LAYOUTS`) it chooses between
them: a layout that refuses the case (the tube law, flow ends: a ValueError when its
first pilot is built) or whose pilot fails is left out, with the reason, and the
others go on; so is a layout that :func:`unstable_layout` names for the case's wall
(staggered4 at gamma < 0.5 with c >= 100: growing grid-scale modes in its measured
spectrum). Each layout is planned on its own (steps 1 and 2, with its own pilots,
probes and orders); the layouts
are compared by the predicted CPU time of their cheapest candidate, from a cost
model measured on that layout's own trials: CPU per step = b + a n, fitted to the
pilots and probes (relative least squares, a, b >= 0), times the steps of the
probe at the candidate's rtol (:func:`fit_step_cost`). The first layout is planned
first; a later layout's planning stops (``pruned``) before a trial that its
own cost model predicts to take more CPU than the best candidate so far is
predicted to (:func:`next_trial_cpu`; at once if that candidate is a trial
already run): continuing would then cost more than finishing with that candidate,
whatever the layout's own best turns out to be. What a layout has already spent
does not count against it. Within one layout the candidates
are still ranked by n * steps (the same ranking when b is small, and independent
of the machine's load).

The error of a run is taken as a space part C(x, t) n^-p plus a time part
tau(x, t; rtol) that depends on rtol and hardly on n (measured: the time error at
a given rtol varies by at most 1.43 times between n = 32 and n = 1024, no trend
with n; docs/performance.md). Every run is at atol = rtol / 100 and the spec's
max_order (lower orders did not pay: docs/performance.md).

1. **Pilots** n0, 2 n0, 4 n0, ... at the layout's pilot rtol (:func:`pilot_rtol`:
   ``RTOL_PILOT`` for a second-order layout; for a higher order the decade at or
   below the target, from ``RTOL_PILOT`` to ``RTOLS[2]``, since its pilot
   differences fall to the target's size on coarse grids, where a time error of
   rtol 1e-5 would hide them). From three of them the observed order p_obs =
   log2(d1 / d2) of the successive max differences; the doubling stops once p_obs
   is in the layout's asymptotic window (:data:`SCHEME_ORDERS`; for a scheme order
   above 2, the last two observed orders both in it: staggered4's max-norm orders
   overshoot and fall, 3.05, 4.78, 2.78 at c = 100, so one order in the window is not
   yet asymptotic) and the grid
   needed, (C / space budget)^(1/p) with C = d2 / (2^p - 1) n^p, is at most
   ``PILOT_REACH`` times the finest pilot n_p (or n_p reaches ``PILOT_MAX``). The
   order used is p = min(scheme order, p_obs): an order still falling towards the
   scheme's from above makes the estimate larger, one still rising from below is
   taken at its observed value; never an order above the observed one. The
   doubling also stops before a pilot whose difference is below ``PILOT_NOISE``
   times the pilots' time error tau(rtol_pilot) (probed first): it would measure
   rtol, not the grid. Pilots that end with p_obs outside the window (at
   ``PILOT_MAX`` or by the noise) double the space part.
2. **Time probes** on the coarsest pilot n0, rtol in decades from the pilot rtol
   down: tau(rtol) = ``TIME_SAFETY`` * 10/9 * max |R(rtol) - R(rtol / 10)| (a
   global error proportional to rtol gives the 10/9; the safety factor covers
   the variation with n and an error less than proportional). Each candidate rtol
   gives the smallest grid n(rtol) (a pilot from 2 n0 up, or a multiple of n_p or
   n_p / 2) whose predicted space part is ``SPACE_AIM`` of what the target
   leaves; the cheapest by n * (steps at rtol on n0) is the layout's best. The
   probing stops when a tighter rtol cannot beat the best (n can only fall to
   (C / target)^(1/p)), or at ``ROUND_OFF_MARGIN`` times IDA's round-off floor at
   n (:func:`artery_dae.solvers.ida.floor_at`).
3. **Estimate of the returned run** n_f (the chosen layout's): Richardson against
   the finest pilot g below n_f that divides it (k = n_f / g), on g's nodes,
   bounding the pilot's and the run's time errors::

       space = (max |R_g - R_nf| + tau(rtol_pilot) + tau(rtol)) / (k^p - 1)
       R_max = space + tau(rtol)

   (the sum of maxima, an upper bound of the max of the pointwise sum).
   ``R_mid`` per output time: the same at x = L/2 with the differences at each
   time and tau's max. If R_max exceeds the target, n grows by the measured
   space part (at most ``MAX_REFINES`` times).

A target that needs n above ``n_max`` or an rtol below the floor in every layout
raises ValueError with the best reachable under the fitted model (of the run's
own layout).

Where it can fail (what the estimator cannot see): a pilot order that looks
asymptotic on the max differences but is not pointwise; a time error that grows
with n (steep fronts that need small steps only on fine grids) or whose n0 probe
is unrepresentative; errors between output times, and at nodes of n_f that are
not pilot nodes (the Richardson difference is taken on the pilot's nodes); a cost
per step that the pilots' grids do not represent (the fit is extrapolated to n_f).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

from .grid_modes import GROWING, largest_growth_rate
from .orders import observed_orders
from .params import LAYOUT_NAMES
from .solvers.ida import floor_at

if TYPE_CHECKING:
    from .params import GridParameters
    from .solution import Solution
    from .solvers.ida import IDAOptions

#: The candidate rtols, the pilots' first and decades down (each probed against the next).
RTOLS = (1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
#: rtol of the pilot grids of a second-order layout, and the loosest rtol chosen.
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
#: The pilot doubling stops at a difference below this many times the pilots' time
#: error bound tau(rtol_pilot) (already 2 * 10/9 of the probed difference): it would
#: measure rtol, not the grid. 10 was tried first and stopped the staggered4 pilots of
#: c = 100 at 1e-7 on a genuine space difference (9.5e-8, at t = 0, where the time error
#: is zero) after an overshooting order 4.78: the estimate 9.0e-8 was below the true
#: error 1.02e-7 (docs/performance.md).
PILOT_NOISE = 1.0
#: Observed orders taken as asymptotic for a second-order layout.
ASYMPTOTIC = (1.8, 2.3)
#: layout -> (scheme order, window of observed orders taken as asymptotic); a layout
#: not named here is taken as second order. The window is -10 %, +15 % of the order.
SCHEME_ORDERS: dict[str, tuple[float, tuple[float, float]]] = {
    "staggered": (2.0, ASYMPTOTIC),
    "paper": (2.0, ASYMPTOTIC),
    "staggered4": (4.0, (3.6, 4.6)),
}
#: The layouts of the opt-in competition (``layouts=TARGET_LAYOUTS``, ``--target-layouts
#: staggered staggered4``), the default first.
TARGET_LAYOUTS = ("staggered", "staggered4")
#: Factor on the space estimate when the pilots stop at PILOT_MAX with an observed order
#: outside the window (a guard: none of the measured cases needs it).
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


def scheme_order(layout: str) -> tuple[float, tuple[float, float]]:
    """The scheme order of ``layout`` and its window of asymptotic observed orders
    (:data:`SCHEME_ORDERS`; second order for a layout not named there)."""
    return SCHEME_ORDERS.get(layout, (2.0, ASYMPTOTIC))


def pilot_rtol(order: float, target_error: float) -> float:
    """The rtol of the pilots of a layout of scheme ``order`` for ``target_error``.

    ``RTOL_PILOT`` for a second-order layout (its pilot differences reach the target's
    size only on fine grids, far above the time error of rtol 1e-5). A higher order's
    differences fall to the target's size on the coarse pilots, so its pilots are at the
    decade at or below the target, from ``RTOL_PILOT`` down to ``RTOLS[2]`` (measured,
    c = 100, gamma = 4, t in [0, 5], staggered4: the pilot differences 128/256 are
    6.5e-7 while the time error at rtol 1e-5 is 3e-7 to 4e-7; at 1e-7 it is 6e-9).
    """
    if order <= 2.0:
        return RTOL_PILOT
    decade = 10.0 ** math.floor(math.log10(target_error) + 1e-9)
    return next((r for r in RTOLS[:3] if r <= decade * (1 + 1e-9)), RTOLS[2])


def fit_step_cost(trials: Sequence[dict[str, Any]]) -> tuple[float, float]:
    """The cost model of one layout: CPU per step = b + a n, fitted to its trials.

    Parameters
    ----------
    trials : sequence of dict
        Each with ``n``, ``steps`` and ``cpu_s`` (the pilots and probes of the layout).

    Returns
    -------
    (b, a) : tuple of float
        Seconds per step and seconds per step and cell, both >= 0, minimising the
        relative squared error over the trials with steps > 0 and cpu_s > 0; a = 0
        when the trials are all on one grid; (0, 0) when none has a positive cost.
    """
    rows = [(t["n"], t["cpu_s"] / t["steps"]) for t in trials
            if t["steps"] > 0 and t["cpu_s"] > 0]
    if not rows:
        return 0.0, 0.0
    n = np.array([r[0] for r in rows], dtype=float)
    y = np.array([r[1] for r in rows])
    if np.ptp(n) == 0:
        return float(np.median(y)), 0.0
    # relative residuals: each row divided by its own cost per step; two unknowns, so the
    # non-negative least squares is the free fit or the better of the two one-term fits
    # (scipy.optimize is not loaded at the command line's start-up: tests/test_imports.py)
    M = np.column_stack([1.0 / y, n / y])
    b, a = np.linalg.lstsq(M, np.ones_like(y), rcond=None)[0]
    if b < 0 or a < 0:
        only_b = (np.sum(M[:, 0]) / np.sum(M[:, 0] ** 2), 0.0)
        only_a = (0.0, np.sum(M[:, 1]) / np.sum(M[:, 1] ** 2))
        b, a = min((only_b, only_a),
                   key=lambda x: float(np.sum((M @ np.array(x) - 1.0) ** 2)))
    return float(b), float(a)


def predicted_cpu(cost: tuple[float, float], n: int, steps: float) -> float:
    """The cost model's CPU time of a run of ``steps`` steps on n cells: steps (b + a n)."""
    b, a = cost
    return float(steps * (b + a * n))


def next_trial_cpu(trials: Sequence[dict[str, Any]], n: int, rtol: float) -> float:
    """The least CPU a layout's next trial (n, rtol) is expected to take, from the cost
    model of its ``trials`` so far (:func:`fit_step_cost`) and the fewest steps any of them
    at that rtol took (at another rtol, the fewest of all: a tighter rtol takes more);
    0 before the first trial (nothing to predict from)."""
    if not trials:
        return 0.0
    same = [t["steps"] for t in trials if t["rtol"] == rtol] or [t["steps"] for t in trials]
    return predicted_cpu(fit_step_cost(trials), n, min(same))


class _Pruned(Exception):
    """A layout's trials took more CPU than the best candidate so far is predicted to."""


class _LayoutPlan:
    """Steps 1 and 2 of the module docstring for one layout, and step 3 if it is chosen.

    ``get(n, rtol, role)`` runs (or returns the stored) trial of this layout.
    """

    def __init__(self, layout: str, get: Callable[[int, float, str], Solution],
                 target_error: float, n_max: int, pilot_n: int) -> None:
        self.layout, self.get, self.target = layout, get, target_error
        self.n_max, self.pilot_n = n_max, pilot_n
        self.scheme, window = scheme_order(layout)
        self.rtol_pilot = pilot_rtol(self.scheme, target_error)
        self.rtols = RTOLS[RTOLS.index(self.rtol_pilot):]
        self.runs: dict[tuple[int, float], Solution] = {}
        self.window = window
        # a higher order's max-norm orders overshoot and fall (c = 50, gamma = 2: one order
        # 4.47 in the window on 32/64/128 and an estimate 3 times below the true error)
        self.orders_needed = 1 if self.scheme <= 2.0 else 2
        self.orders: list[float] = []
        self.pilots: list[int] = []

    def prepare(self) -> _LayoutPlan:
        """Steps 1 and 2 (the trials may raise :class:`_Pruned`)."""
        self._pilots(self.window)
        self._candidates()
        return self

    def run(self, n: int, rtol: float, role: str) -> Solution:
        if (n, rtol) not in self.runs:
            self.runs[n, rtol] = self.get(n, rtol, role)
        return self.runs[n, rtol]

    @staticmethod
    def difference(coarse: Solution, fine: Solution) -> np.ndarray:
        """|R_coarse - R_fine| on the coarse nodes, shape (m, n_coarse + 1)."""
        return np.abs(coarse.R - fine.R[:, ::fine.grid.n // coarse.grid.n])

    def _pilots(self, window: tuple[float, float]) -> None:
        """1. pilots, doubling until the order looks asymptotic and the grid needed is in
        reach."""
        rtol, target = self.rtol_pilot, self.target
        # the pilots' own time error, to tell a space difference from time noise
        self.run(self.pilot_n, rtol, "pilot")
        self.taus = {rtol: self.tau(0)}
        pilots = self.pilots
        pilots += [self.pilot_n, 2 * self.pilot_n]
        for n in pilots:
            self.run(n, rtol, "pilot")
        diffs = [float(self.difference(self.runs[pilots[0], rtol],
                                       self.runs[pilots[1], rtol]).max())]
        orders = self.orders
        self.noisy = False
        while True:
            n = 2 * pilots[-1]
            d = float(self.difference(self.runs[pilots[-1], rtol],
                                      self.run(n, rtol, "pilot")).max())
            if d < PILOT_NOISE * self.taus[rtol] and orders:
                # the difference is at the pilots' time-error level: it measures rtol,
                # not the grid; the pilots end at the grid before (still run and stored)
                self.noisy = True
                break
            diffs.append(d)
            pilots.append(n)
            orders.append(float(observed_orders(diffs[-2:], 1.0 / np.array(pilots[-3:]))[0]))
            p_obs = orders[-1]
            p = min(self.scheme, p_obs) if math.isfinite(p_obs) and p_obs > 0.5 else 0.5
            C = diffs[-1] / (2.0**p - 1.0) * n**p
            n_need = (C / (SPACE_AIM * target)) ** (1 / p)
            asymptotic = all(window[0] <= q <= window[1]
                             for q in orders[-self.orders_needed:]) and (
                len(orders) >= self.orders_needed)
            if (asymptotic and n_need <= PILOT_REACH * n) or 2 * n > min(PILOT_MAX, self.n_max):
                break
        self.asymptotic, self.n_p = asymptotic, pilots[-1]
        # not asymptotic: the Richardson estimate is only a guess; doubled
        self.space_safety = 1.0 if asymptotic else NOT_ASYMPTOTIC_SAFETY
        self.p, self.C = p, C

    def tau(self, j: int) -> float:
        loose = self.run(self.pilot_n, self.rtols[j], "time probe")
        tight = self.run(self.pilot_n, self.rtols[j + 1], "time probe")
        return TIME_SAFETY * 10.0 / 9.0 * float(np.abs(loose.R - tight.R).max())

    def grid_for(self, space_budget: float) -> int:
        """The smallest grid with C n^-p <= SPACE_AIM * space_budget: a pilot from 2 n0 up
        (Richardson against the pilot below it), or a multiple of n_p."""
        return self.grid_at_least((self.space_safety * self.C / (SPACE_AIM * space_budget))
                                  ** (1 / self.p))

    def grid_at_least(self, need: float) -> int:
        """The smallest pilot from 2 n0 up, or multiple of n_p or n_p / 2, >= need."""
        if need <= self.n_p:
            return next(g for g in self.pilots[1:] if g >= need)
        return min(g * math.ceil(need / g - 1e-9) for g in (self.n_p, self.n_p // 2))

    def reference(self, n: int) -> int:
        """The pilot the returned grid n is compared with: the finest below n dividing n."""
        return max(g for g in self.pilots if g < n and n % g == 0)

    def contamination(self, rtol: float) -> float:
        return self.taus[self.rtol_pilot] + self.taus[rtol]

    def _candidates(self) -> None:
        """2. time probes on the coarsest pilot; candidates rtol -> (n, cost model)."""
        C, p, target, n_max, pilot_n = self.C, self.p, self.target, self.n_max, self.pilot_n
        candidates: list[dict[str, Any]] = []
        best: dict[str, Any] | None = None
        for j, rtol in enumerate(self.rtols[:-1]):
            n_floor = self.grid_at_least((C / target) ** (1 / p))
            if rtol < ROUND_OFF_MARGIN * floor_at(max(n_floor, pilot_n)):
                break
            if best is not None:
                # a tighter rtol costs more steps; n cannot fall below n_floor
                steps_here = self.runs[pilot_n, rtol].stats.get("steps", 1)
                if n_floor * steps_here >= best["cost_model"]:
                    break
            if rtol not in self.taus:
                self.taus[rtol] = self.tau(j)
            left = target - self.taus[rtol]
            if left <= 0:
                candidates.append({"layout": self.layout, "rtol": rtol,
                                   "time": self.taus[rtol], "n": None})
                continue
            # the Richardson contamination takes a share of the budget too: the grid
            # that leaves room for it (a fixed point; n grows while the room is short)
            n_c = self.grid_for(left)
            for _ in range(8):
                room = left - self.contamination(rtol) / ((n_c / self.reference(n_c))**p - 1.0)
                n_next = self.grid_for(room) if room > 0 else self.grid_at_least(2 * n_c)
                if n_next <= n_c or n_next > n_max:
                    n_c = max(n_c, n_next)
                    break
                n_c = n_next
            steps = self.runs[pilot_n, rtol].stats.get("steps", 1)
            cand = {"layout": self.layout, "rtol": rtol, "time": self.taus[rtol], "n": n_c,
                    "cost_model": n_c * steps, "steps": steps}
            candidates.append(cand)
            if n_c <= n_max and rtol >= ROUND_OFF_MARGIN * floor_at(n_c) and (
                    best is None or cand["cost_model"] < best["cost_model"]):
                best = cand
        self.candidates, self.best = candidates, best

    def price(self, trials: Sequence[dict[str, Any]]) -> float:
        """The predicted CPU of the best candidate (0 if it is one of the trials), from the
        cost model fitted to ``trials`` (this layout's); sets ``cost`` and the
        candidates' ``cpu_model``."""
        self.cost = fit_step_cost(trials)
        for cand in self.candidates:
            if cand["n"] is not None:
                cand["cpu_model"] = predicted_cpu(self.cost, cand["n"], cand["steps"])
        if self.best is None:
            return math.inf
        if (self.best["n"], self.best["rtol"]) in self.runs:
            return 0.0
        return self.best["cpu_model"]

    def unreachable(self) -> ValueError:
        return _unreachable(self.target, self.C, self.p, self.n_max, self.taus)

    def finish(self, trials: list[dict[str, Any]]) -> Solution:
        """3. the returned run, a multiple of n_p (or n_p itself); Richardson against the
        finest pilot below it; refined until the estimate meets the target."""
        target, p = self.target, self.p
        rtol = self.best["rtol"]
        tau_f = self.taus[rtol]
        n_f = self.best["n"]
        for attempt in range(MAX_REFINES + 1):
            if n_f > self.n_max:
                raise self.unreachable()
            ref = self.reference(n_f)
            sol = self.run(n_f, rtol, "returned")
            coarse = self.runs[ref, self.rtol_pilot]
            k = n_f // ref
            denominator = k**p - 1.0
            d = self.difference(coarse, sol)
            space_max = self.space_safety * (float(d.max()) + self.contamination(rtol)) \
                / denominator
            estimate = space_max + tau_f
            if estimate <= target:
                break
            trials[-1]["role"] = "rejected"
            if attempt == MAX_REFINES:
                raise ValueError(
                    f"target_error = {target:g} was not met after {MAX_REFINES} "
                    f"refinements: the best estimate is {estimate:.2g} at n = {n_f}, rtol = "
                    f"{rtol:.2g} (layout {self.layout}); admissible: target_error >= "
                    f"{estimate:.2g}")
            # the measured space part, scaled with n^-p, against what the target leaves
            factor = (space_max / (SPACE_AIM * (target - tau_f))) ** (1 / p)
            n_f = self.grid_at_least(max(n_f * factor, n_f + 1))
        for t in trials:
            if ((t["layout"], t["n"], t["rtol"]) == (self.layout, n_f, rtol)
                    and "returned" not in t["role"]):
                t["role"] += ", returned"
        mid = coarse.grid.n // 2
        space_mid = self.space_safety * (d[:, mid] + self.contamination(rtol)) / denominator
        sol.error_estimate = {
            "R_max": estimate, "space": space_max, "time": tau_f, "target": target,
            "R_mid": (space_mid + tau_f).tolist(), "layout": self.layout,
            "order": p, "scheme_order": self.scheme, "observed_orders": self.orders,
            "asymptotic": self.asymptotic, "pilots_stopped_by_time_noise": self.noisy,
            "method": (f"space: Richardson of n = {n_f} against the pilot n = {ref} (ratio "
                       f"{k}, order {p:.3g}) plus the time errors of both; time: "
                       f"{TIME_SAFETY:g} * 10/9 * max |R(rtol) - R(rtol/10)| on n = "
                       f"{self.pilot_n}"),
        }
        self.estimate, self.n_f, self.rtol_f = estimate, n_f, rtol
        return sol

    def summary(self, status: str, predicted: float | None) -> dict[str, Any]:
        """The layout's line of ``chosen["layouts"]``."""
        best = self.best or {}
        return {"layout": self.layout, "status": status, "scheme_order": self.scheme,
                "order": self.p, "observed_orders": self.orders,
                "pilots": self.pilots, "pilot_rtol": self.rtol_pilot, "C": self.C,
                "n": best.get("n"), "rtol": best.get("rtol"),
                "cost_per_step_s": list(self.cost), "predicted_cpu_s": predicted}

    def why(self) -> str:
        orders = ", ".join(f"{o:.3g}" for o in self.orders)
        return (f"pilots n = {self.pilots[0]}..{self.n_p} at rtol {self.rtol_pilot:g} gave C "
                f"n^-{self.p:.3g} with C = {self.C:.3g} (observed orders {orders}; scheme "
                f"order {self.scheme:g}, the order used is never above the observed); of "
                f"the candidate rtols, {self.rtol_f:g} gives the cheapest (n, rtol) by the "
                f"cost model (n * steps on n0); estimate {self.estimate:.3g} <= target "
                f"{self.target:g}")


def choose_and_solve(solve_at: Callable[[int, float], Solution], target_error: float, *,
                     n_max: int = N_MAX, pilot_n: int = PILOT_N,
                     max_order: int | None = None,
                     clock: Callable[[], float] = time.process_time,
                     layout: str = "staggered") -> Solution:
    """The core of :func:`solve_to` for one layout: ``solve_at(n, rtol)`` runs one trial.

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
    layout : str
        The layout of the runs of ``solve_at`` (its scheme order, :data:`SCHEME_ORDERS`).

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
    return choose_layout_and_solve(lambda _layout, n, rtol: solve_at(n, rtol), target_error,
                                   (layout,), n_max=n_max, pilot_n=pilot_n,
                                   max_order=max_order, clock=clock)


def choose_layout_and_solve(solve_at: Callable[[str, int, float], Solution],
                            target_error: float, layouts: Sequence[str], *,
                            n_max: int = N_MAX, pilot_n: int = PILOT_N,
                            max_order: int | None = None,
                            clock: Callable[[], float] = time.process_time,
                            screen: Callable[[str], str | None] | None = None) -> Solution:
    """The core of :func:`solve_to`: ``solve_at(layout, n, rtol)`` runs one trial.

    Parameters
    ----------
    solve_at : callable (layout, n, rtol) -> Solution
        One run in that layout on n cells at that rtol (atol = rtol / 100).
    target_error : float
        The target of the max over nodes and output times of |R - R_exact|.
    layouts : sequence of str
        The candidate layouts, planned in this order. Errors of the first propagate; a
        later one whose trials raise ValueError (it refuses the case) or RuntimeError
        (SolverFailure, or a layout that cannot build the grid) is left out, with the
        reason in ``chosen["layouts"]``.
    n_max, pilot_n, max_order, clock :
        As :func:`choose_and_solve`.
    screen : callable layout -> str or None, optional
        With two or more layouts, the reason to leave a layout out before any of its
        trials (``refused``, with that reason), or None to plan it
        (:func:`unstable_layout` in :func:`solve_run_to`). Not applied to a single layout.

    Returns
    -------
    Solution
        The returned run of the chosen layout, with ``error_estimate`` and ``chosen``
        (``layout``, ``n``, ``rtol``, ``atol``, ``max_order``, ``why``, ``layouts``: one
        line per layout, ``candidates``, ``trials``, ``cost_cpu_s``).

    Raises
    ------
    ValueError
        Bad arguments, or a target that no layout can meet (the first layout's message).
    """
    check_target_error(target_error)
    if isinstance(pilot_n, bool) or not isinstance(pilot_n, int) or pilot_n < 8 or pilot_n % 2:
        raise ValueError(f"pilot_n = {pilot_n!r} is out of range; admissible: an even "
                         "integer >= 8")
    if isinstance(n_max, bool) or not isinstance(n_max, int) or n_max < 4 * pilot_n:
        raise ValueError(f"n_max = {n_max!r} is out of range; admissible: an integer >= "
                         f"4 pilot_n = {4 * pilot_n}")
    layouts = check_layouts(layouts)
    trials: list[dict[str, Any]] = []
    plans: list[_LayoutPlan] = []
    lines: list[dict[str, Any]] = []
    first_error: ValueError | None = None
    best_plan, best_cpu = None, math.inf

    if screen is not None and len(layouts) > 1:
        reasons = {layout: screen(layout) for layout in layouts}
        lines += [{"layout": layout, "status": "refused", "why": why}
                  for layout, why in reasons.items() if why]
        layouts = tuple(layout for layout in layouts if not reasons[layout])
        if not layouts:
            raise ValueError(
                f"target_error = {target_error:g}: every layout was left out ("
                + "; ".join(f"{x['layout']}: {x['why']}" for x in lines)
                + "); admissible: a layout that takes the case")
    for i, layout in enumerate(layouts):
        budget = best_cpu
        mine: list[dict[str, Any]] = []
        pruned: list[str] = []

        def get(n: int, rtol: float, role: str, layout: str = layout,
                mine: list[dict[str, Any]] = mine, budget: float = budget,
                pruned: list[str] = pruned) -> Solution:
            if role != "returned":
                guess = next_trial_cpu(mine, n, rtol) if budget > 0 else math.inf
                if guess > budget:
                    pruned.append(f"its next trial, n = {n} at rtol {rtol:g}, would take "
                                  + (f"about {guess:.3g} s CPU by its cost model" if
                                     math.isfinite(guess) else "CPU")
                                  + f", more than the predicted {budget:.3g} s of the best "
                                  "candidate so far")
                    raise _Pruned
            start = clock()
            sol = solve_at(layout, n, rtol)
            trial = {"layout": layout, "n": n, "rtol": rtol, "role": role,
                     "cpu_s": clock() - start, "steps": int(sol.stats.get("steps", 0))}
            trials.append(trial)
            mine.append(trial)
            return sol

        plan = _LayoutPlan(layout, get, target_error, n_max, pilot_n)
        try:
            plan.prepare()
        except _Pruned:
            lines.append({"layout": layout, "status": "pruned", "why": pruned[-1],
                          "observed_orders": plan.orders, "pilots": [
                              t["n"] for t in mine if t["role"] == "pilot"]})
            continue
        except (ValueError, RuntimeError) as exc:  # SolverFailure is a RuntimeError
            if i == 0:
                raise
            lines.append({"layout": layout, "status": "refused",
                          "why": f"{type(exc).__name__}: {exc}"[:300]})
            continue
        plans.append(plan)
        cpu = plan.price(mine)
        if plan.best is None:
            first_error = first_error or plan.unreachable()
            lines.append({**plan.summary("unreachable", None), "why": str(plan.unreachable())})
            continue
        lines.append(plan.summary("candidate", cpu))
        if cpu < best_cpu:
            best_plan, best_cpu = plan, cpu
    if best_plan is None:
        raise first_error or ValueError(
            f"target_error = {target_error:g}: no layout of {', '.join(layouts)} can run the "
            f"case; admissible: a layout that takes it")
    sol = best_plan.finish(trials)
    for line in lines:
        if line["layout"] == best_plan.layout:
            line["status"] = "chosen"
    others = [f"{line['layout']} {line['status']}" + (
        f" (predicted {line['predicted_cpu_s']:.3g} s CPU for n = {line['n']}, rtol "
        f"{line['rtol']:g})" if line["status"] == "candidate" else f" ({line['why']})")
        for line in lines if line["layout"] != best_plan.layout]
    why = (f"layout {best_plan.layout}: " + best_plan.why()
           + f"; predicted {best_cpu:.3g} s CPU by its cost model (CPU per step = "
           f"{best_plan.cost[0]:.3g} + {best_plan.cost[1]:.3g} n s from its trials)"
           + (f"; against {'; '.join(others)}" if others else "")
           + "; max_order kept (lower orders did not pay, docs/performance.md)")
    sol.chosen = {
        "layout": best_plan.layout, "n": best_plan.n_f, "rtol": best_plan.rtol_f,
        "atol": best_plan.rtol_f / 100, "max_order": max_order, "why": why,
        "layouts": lines,
        "candidates": [c for plan in plans for c in plan.candidates], "trials": trials,
        "cost_cpu_s": sum(t["cpu_s"] for t in trials),
    }
    return sol


def check_layouts(layouts: Sequence[str]) -> tuple[str, ...]:
    """``layouts`` as a tuple; ValueError unless a non-empty sequence of distinct known
    layout names (:data:`artery_dae.params.LAYOUT_NAMES`)."""
    if isinstance(layouts, str) or not isinstance(layouts, Sequence) or not layouts or any(
            name not in LAYOUT_NAMES for name in layouts) or len(set(layouts)) < len(layouts):
        raise ValueError(f"layouts = {layouts!r} is out of range; admissible: distinct names "
                         f"of {', '.join(LAYOUT_NAMES)}, at least one")
    return tuple(layouts)


def candidate_layouts(layout: str, layouts: Sequence[str] | None = None) -> tuple[str, ...]:
    """The layouts a targeted run of a run in ``layout`` chooses between.

    ``layouts`` given: those (checked; the competition is opt-in, e.g.
    :data:`TARGET_LAYOUTS`). Otherwise ``layout`` alone: a run plans only its own layout
    (staggered4's max-norm orders and its spectrum at small gamma on stiff walls make it
    unsafe as a default choice: docs/performance.md).
    """
    if layouts is not None:
        return check_layouts(layouts)
    return (layout,)


def unstable_layout(layout: str, physics: Any, n: int = PILOT_N) -> str | None:
    """The reason to leave ``layout`` out of a layout competition for ``physics``, or None.

    A layout of scheme order above 2 whose model on n cells has a growing mode about the
    static state, grid-scale or not (:func:`artery_dae.grid_modes.largest_growth_rate`,
    about 0.1 s at n = 32), is left out: measured, staggered4 at c = 100 grows at +83
    (gamma = 0), +65 (0.1), +30 (0.3) on n = 32, and at c = 1000, gamma = 0.3 at +3.9 in a
    mode that is not grid-scale (its run grows: docs/layouts.md, the stability map); none
    at gamma >= 0.5 or c <= 20. The second-order layouts have none, and are not checked. A
    spectrum that cannot be computed (a case the layout's model does not take, no static
    state) gives None: the layout's first pilot then refuses the case itself.
    """
    if scheme_order(layout)[0] <= 2.0:
        return None
    try:
        rate = largest_growth_rate(layout, physics, n)
    except (ValueError, RuntimeError):
        return None
    if rate <= GROWING:
        return None
    return (f"its linear spectrum on n = {n} about the static state (c = {physics.c:g}, "
            f"gamma = {physics.gamma:g}) has a growing mode, Re(s) = {rate:.3g} "
            "(staggered4 grows at gamma <= 0.3 for c >= 50 on n = 32: docs/layouts.md)")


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
             pilot_n: int = PILOT_N, layouts: Sequence[str] | None = None,
             cpu_clock: Callable[[], float] = time.process_time) -> Solution:
    """Run ``spec`` (IDA) in the layout, on the grid and at the rtol chosen for
    ``target_error``.

    The spec's n, rtol and atol are replaced (atol = rtol / 100), and its layout by the
    chosen one of :func:`candidate_layouts` (``layouts``: the candidates, e.g.
    :data:`TARGET_LAYOUTS`; default: the spec's ``target_layouts`` if it has them, else
    its own layout alone); its other
    fields, max_order included, are kept. ``cpu_clock`` measures the trials' costs. See
    the module docstring for the estimate.

    Raises
    ------
    ValueError
        A spec whose method is not IDA, a bad target, or a target that cannot be met.
    """
    if spec.method != "ida":
        raise ValueError(f"method = {spec.method!r} with target_error; admissible: 'ida' "
                         "(the trapezoid's dt is not chosen)")
    if layouts is None:
        layouts = getattr(spec, "target_layouts", None)
    return solve_run_to(spec.build(), target_error, n_max=n_max, pilot_n=pilot_n,
                        layouts=layouts, cpu_clock=cpu_clock)


def solve_run_to(run: TargetedRun, target_error: float, *, progress=None, clock=None,
                 n_max: int = N_MAX, pilot_n: int = PILOT_N,
                 layouts: Sequence[str] | None = None,
                 cpu_clock: Callable[[], float] = time.process_time) -> Solution:
    """:func:`solve_to` for a built :class:`~artery_dae.run.Run` (IDA): its trials are the
    run with layout, n, rtol and atol = rtol / 100 replaced, each solved with ``progress``
    and ``clock`` (``simulate(..., target_error=...)``)."""
    if run.method != "ida":
        raise ValueError(f"method = {run.method!r} with target_error; admissible: 'ida' "
                         "(the trapezoid's dt is not chosen)")

    def solve_at(layout: str, n: int, rtol: float) -> Solution:
        trial = replace(run, grid=replace(run.grid, n=n, layout=layout),
                        options=replace(run.options, rtol=rtol, atol=rtol / 100))
        return trial.solve(progress, clock)

    return choose_layout_and_solve(solve_at, target_error,
                                   candidate_layouts(run.grid.layout, layouts), n_max=n_max,
                                   pilot_n=pilot_n, max_order=run.options.max_order,
                                   clock=cpu_clock,
                                   screen=lambda layout: unstable_layout(layout, run.physics,
                                                                         pilot_n))
