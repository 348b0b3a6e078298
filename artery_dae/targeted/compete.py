"""The layout competition: each candidate layout planned in turn (:mod:`.plan`), a later
one pruned by the cost model (:mod:`.cost`), the cheapest candidate run and its
choice recorded (:mod:`artery_dae.targeted`)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import Any

from ..params import LAYOUT_NAMES
from .cost import Pruned, prune_reason
from .plan import LayoutPlan, TrialSolution
from .settings import N_MAX, PILOT_N, scheme_order


def check_target_error(target_error: float) -> None:
    """ValueError unless ``target_error`` is a positive finite number (not a bool)."""
    if (isinstance(target_error, bool) or not isinstance(target_error, int | float)
            or not math.isfinite(target_error) or target_error <= 0):
        raise ValueError(f"target_error = {target_error!r} is out of range; admissible: a "
                         "positive finite number")


def choose_and_solve(solve_at: Callable[[int, float], TrialSolution], target_error: float, *,
                     n_max: int = N_MAX, pilot_n: int = PILOT_N,
                     max_order: int | None = None,
                     clock: Callable[[], float] = time.process_time,
                     layout: str = "staggered") -> TrialSolution:
    """The core of :func:`~artery_dae.run.solve_to` for one layout: ``solve_at(n, rtol)``
    runs one trial.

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
        docstring of :mod:`artery_dae.targeted`).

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


def choose_layout_and_solve(solve_at: Callable[[str, int, float], TrialSolution],
                            target_error: float, layouts: Sequence[str], *,
                            n_max: int = N_MAX, pilot_n: int = PILOT_N,
                            max_order: int | None = None,
                            clock: Callable[[], float] = time.process_time,
                            screen: Callable[[str], str | None] | None = None) -> TrialSolution:
    """The core of :func:`~artery_dae.run.solve_to`: ``solve_at(layout, n, rtol)`` runs one trial.

    Parameters
    ----------
    solve_at : callable (layout, n, rtol) -> Solution
        One run in that layout on n cells at that rtol (atol = rtol / 100).
    target_error : float
        The target of the max over nodes and output times of |R - R_exact|.
    layouts : sequence of str
        The candidate layouts. They are planned highest scheme order first (the order
        given among equals): a high order's pilots are cheap where it pays, and its
        candidate's predicted CPU then prunes the others' pilots early (measured: the
        second-order layout's pilots to n = 1024 at 1e-8 on c = 100, gamma = 4, when it
        was planned first). A layout whose trials raise ValueError (it refuses the case)
        or RuntimeError (SolverFailure, or a layout that cannot build the grid) is left
        out, with the reason in ``chosen["layouts"]``; if every layout is left out so, the
        error of the first given propagates.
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
    given = check_layouts(layouts)
    layouts = tuple(sorted(given, key=lambda name: -scheme_order(name)[0]))
    refusals: dict[str, Exception] = {}
    trials: list[dict[str, Any]] = []
    plans: list[LayoutPlan] = []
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
    for layout in layouts:
        budget = best_cpu
        mine: list[dict[str, Any]] = []
        pruned: list[str] = []

        def get(n: int, rtol: float, role: str, layout: str = layout,
                mine: list[dict[str, Any]] = mine, budget: float = budget,
                pruned: list[str] = pruned) -> TrialSolution:
            if role != "returned":
                why = prune_reason(mine, n, rtol, budget)
                if why is not None:
                    pruned.append(why)
                    raise Pruned
            start = clock()
            sol = solve_at(layout, n, rtol)
            trial = {"layout": layout, "n": n, "rtol": rtol, "role": role,
                     "cpu_s": clock() - start, "steps": int(sol.stats.get("steps", 0))}
            trials.append(trial)
            mine.append(trial)
            return sol

        def final_check(n: int, rtol: float, mine: list[dict[str, Any]] = mine,
                        budget: float = budget, pruned: list[str] = pruned) -> None:
            why = prune_reason(mine, n, rtol, budget, "final run")
            if why is not None:
                pruned.append(why)
                raise Pruned

        plan = LayoutPlan(layout, get, target_error, n_max, pilot_n,
                          final_check if math.isfinite(budget) else None)
        try:
            plan.prepare()
        except Pruned:
            lines.append({"layout": layout, "status": "pruned", "why": pruned[-1],
                          "observed_orders": plan.orders, "pilots": [
                              t["n"] for t in mine if t["role"] == "pilot"]})
            continue
        except (ValueError, RuntimeError) as exc:  # SolverFailure is a RuntimeError
            if len(layouts) == 1:
                raise
            refusals[layout] = exc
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
    if best_plan is None and refusals and first_error is None:
        raise refusals[next(x for x in given if x in refusals)]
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
    (the competition pays at tight targets, 0.28 to 0.46 of the second-order run at 1e-7,
    but costs 1.9 to 3.3 times the one-layout call at 1e-5 and looser: docs/performance.md).
    """
    if layouts is not None:
        return check_layouts(layouts)
    return (layout,)
