"""One layout's plan: its pilots and observed order (step 1 of :mod:`artery_dae.targeted`),
its time probes and candidates (step 2), and the returned run with its error estimate
(step 3)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any, Protocol

import numpy as np

from ..orders import observed_orders
from ..solvers.ida import floor_at
from .cost import fit_step_cost, predicted_cpu
from .settings import (
    MAX_REFINES,
    NOT_ASYMPTOTIC_SAFETY,
    PILOT_MAX,
    PILOT_NOISE,
    PILOT_REACH,
    ROUND_OFF_MARGIN,
    RTOLS,
    SPACE_AIM,
    TIME_SAFETY,
    pilot_rtol,
    scheme_order,
)


class TrialGrid(Protocol):
    """What the targeted run reads of a run's grid (:class:`artery_dae.params.GridParameters`
    is one; the trials replace n and layout)."""

    n: int
    layout: str


class TrialSolution(Protocol):
    """What the targeted run reads of a trial's solution, and sets on the returned one
    (:class:`artery_dae.solution.Solution` is one)."""

    R: np.ndarray
    grid: TrialGrid
    stats: dict[str, Any]
    error_estimate: dict[str, Any] | None
    chosen: dict[str, Any] | None


class LayoutPlan:
    """Steps 1 and 2 of :mod:`artery_dae.targeted` for one layout, and step 3 if it is chosen.

    ``get(n, rtol, role)`` runs (or returns the stored) trial of this layout;
    ``final_check(n, rtol)``, if given, may raise :class:`~artery_dae.targeted.cost.Pruned`
    when a final run on at least n cells at rtol would cost too much (the competition's
    budget), asked after each pilot with the smallest grid the pilots allow.
    """

    def __init__(self, layout: str, get: Callable[[int, float, str], TrialSolution],
                 target_error: float, n_max: int, pilot_n: int,
                 final_check: Callable[[int, float], None] | None = None) -> None:
        self.layout, self.get, self.target = layout, get, target_error
        self.final_check = final_check
        self.n_max, self.pilot_n = n_max, pilot_n
        self.scheme, window = scheme_order(layout)
        self.rtol_pilot = pilot_rtol(self.scheme, target_error)
        self.rtols = RTOLS[RTOLS.index(self.rtol_pilot):]
        self.runs: dict[tuple[int, float], TrialSolution] = {}
        self.window = window
        # a higher order's max-norm orders overshoot and fall (c = 50, gamma = 2: one order
        # 4.47 in the window on 32/64/128 and an estimate 3 times below the true error)
        self.orders_needed = 1 if self.scheme <= 2.0 else 2
        self.orders: list[float] = []
        self.pilots: list[int] = []

    def prepare(self) -> LayoutPlan:
        """Steps 1 and 2 (the trials may raise :class:`~artery_dae.targeted.cost.Pruned`)."""
        self._pilots(self.window)
        self._candidates()
        return self

    def run(self, n: int, rtol: float, role: str) -> TrialSolution:
        if (n, rtol) not in self.runs:
            self.runs[n, rtol] = self.get(n, rtol, role)
        return self.runs[n, rtol]

    @staticmethod
    def difference(coarse: TrialSolution, fine: TrialSolution) -> np.ndarray:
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
            if self.final_check is not None:
                # the least grid the target can need: the scheme's order, the largest the
                # estimator could take (a smaller observed order asks for more)
                q = self.scheme
                n_least = n * (diffs[-1] / ((2.0**q - 1.0) * SPACE_AIM * target)) ** (1 / q)
                if n_least > n:
                    self.final_check(math.ceil(n_least), rtol)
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

    def finish(self, trials: list[dict[str, Any]]) -> TrialSolution:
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
