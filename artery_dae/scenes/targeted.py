"""A periodic scene to a target error of its midpoint pressure, in the scene's units.

``artery-dae run --scene carotid --target-error 0.05`` (mmHg, the scene's pressure unit):
the error of the last cycle's midpoint pressure, max over the cycle, has three parts,
each estimated on pilot runs on a coarse grid n_p (the scene's n / :data:`PILOT_DIVISOR`,
at least :data:`PILOT_MIN`) over the K cycles
that the first pilot needs until periodic at the scene's tolerance:

- space: Richardson of n_p and 2 n_p at second order (the carotid's observed order 2.02,
  ``docs/scenes.md``): e_s(n) = max |p_(n_p) - p_(2 n_p)| / 3 (2 n_p / n)^2;
- time: max |p(rtol) - p(rtol / 10)| at n_p, taken as the error at rtol (it includes the
  floor of the grid's odd-even mode, so it is a bound, not an order);
- periodic: the tail of the approach, the last change times the pulse pressure times
  r / (1 - r), r the ratio of the last two changes (a geometric approach).

Each part gets a third of the target: n is the smallest even n >= n_p with
e_s(n) <= target / 3, rtol is divided by 10 (at most :data:`MAX_RTOL_CUTS` times) until
the time part is, and the periodic tolerance is the one whose tail is. The run is then
the scene at (n, rtol, tolerance) until periodic; its SceneRun carries ``estimate``.
"""

from __future__ import annotations

import dataclasses
import math
import tempfile
from collections.abc import Callable
from typing import Any

import numpy as np

from artery_dae.scenes import report
from artery_dae.scenes.cycles import run_cycles
from artery_dae.scenes.scene import Scene
from artery_dae.scenes.simulate import SceneRun, check_changes, scene_spec, simulate_scene

#: The pilots' grid: the scene's n over this (even), at least :data:`PILOT_MIN` (a
#: membrane's steady start is not found on 16 cells of the carotid).
PILOT_DIVISOR = 4
PILOT_MIN = 16
#: The most divisions of rtol by 10 for the time part.
MAX_RTOL_CUTS = 2
#: The bounds of the approach's ratio r (a pilot with two changes only, or r near 1).
RATIO_BOUNDS = (0.01, 0.9)


def _midpoint_pressure(run, scene: Scene) -> np.ndarray:
    """The last cycle's midpoint pressure in the scene's output unit."""
    sol = run.solution
    series = report.site_series(sol, scene)
    return series["P_mid"][report.last_cycle(sol, scene)]


def space_n(difference: float, n_pilot: int, budget: float) -> int:
    """The smallest even n >= n_pilot whose Richardson space error
    ``difference`` / 3 (2 n_pilot / n)^2 is at most ``budget``."""
    if not budget > 0:
        raise ValueError(f"budget = {budget!r} is out of range; admissible: > 0")
    need = 2 * n_pilot * math.sqrt(difference / 3.0 / budget)
    return max(n_pilot, 2 * math.ceil(need / 2))


def periodic_tolerance(changes: list[float], pulse: float, budget: float) -> tuple[float, float]:
    """(tolerance, r): the change below which the tail of a geometric approach of ratio r
    (the last two changes' ratio, within :data:`RATIO_BOUNDS`), change pulse r / (1 - r),
    is at most ``budget``."""
    known = [c for c in changes if not math.isnan(c)]
    r = known[-1] / known[-2] if len(known) >= 2 and known[-2] > 0 else RATIO_BOUNDS[1]
    r = min(max(r, RATIO_BOUNDS[0]), RATIO_BOUNDS[1])
    return budget / pulse * (1.0 - r) / r, r


def check_target(scene: Scene, target: Any, changes: dict[str, Any]) -> None:
    """Refuse a target the scene cannot take: a scene without a period or units, a target
    that is not a number > 0, an ``n`` among the changes (the target chooses it).

    Raises
    ------
    ValueError
        Naming the field and what is admissible.
    """
    if scene.cycles.period is None or scene.scaling is None:
        raise ValueError(f"target_error with scene {scene.name!r}, which has no "
                         "period or no units; admissible: a periodic scene in physical units")
    if isinstance(target, bool) or not isinstance(target, (int, float)) or \
            not math.isfinite(target) or target <= 0:
        raise ValueError(f"target_error = {target!r} is out of range; admissible: > 0 (in "
                         f"{scene.output_units.pressure})")
    if "n" in changes:
        raise ValueError(f"n = {changes['n']!r} with target_error; admissible: no n (the "
                         "target chooses it)")


def simulate_scene_to(scene: Scene, target: float, folder=None, *,
                      progress: Callable[[int, float], None] | None = None,
                      **changes: Any) -> SceneRun:
    """The scene run so that the estimated error of its last cycle's midpoint pressure is
    at most ``target`` (the scene's pressure unit; module docstring).

    Parameters
    ----------
    scene : Scene
        A periodic scene in physical units.
    target : float
        > 0, in the scene's output unit of pressure.
    folder, progress
        As :func:`~artery_dae.scenes.simulate.simulate_scene` (progress: the final run's).
    **changes
        RunSpec fields other than n (chosen here).

    Returns
    -------
    SceneRun
        With ``estimate``: the target, the parts, the pilots' numbers and the choices.

    Raises
    ------
    ValueError
        A scene without a period or without units, a bad target, ``n`` among the changes.
    """
    check_target(scene, target, changes)
    check_changes(scene, changes)
    c = scene.cycles
    mean_flow = scene.inflow.mean if c.start == "charged" else None
    with tempfile.TemporaryDirectory() as tmp:
        spec = scene_spec(scene, tmp, **changes)
        n_p = max(PILOT_MIN, 2 * (spec.n // (2 * PILOT_DIVISOR)))
        rtol = spec.rtol

        def cycles(n, rtol_, count=None, tolerance=c.tolerance):
            return run_cycles(spec.replace(n=n, rtol=rtol_, atol=rtol_ * spec.atol / spec.rtol),
                              c.period, count=count, tolerance=tolerance,
                              max_cycles=c.max_cycles, samples=c.samples,
                              mean_flow=mean_flow)

        pilot = cycles(n_p, rtol)
        K = pilot.cycles
        p0 = _midpoint_pressure(pilot, scene)
        pulse = float(np.ptp(p0))
        d_space = float(np.max(np.abs(p0 - _midpoint_pressure(
            cycles(2 * n_p, rtol, count=K), scene))))
        budget = target / 3.0
        n = space_n(d_space, n_p, budget)
        e_time, cuts = float("inf"), 0
        while True:
            finer = _midpoint_pressure(cycles(n_p, rtol / 10, count=K), scene)
            e_time = float(np.max(np.abs(p0 - finer)))
            if e_time <= budget or cuts == MAX_RTOL_CUTS:
                break
            rtol, p0, cuts = rtol / 10, finer, cuts + 1
        tolerance, r = periodic_tolerance(pilot.changes, pulse, budget)
        tolerance = min(tolerance, c.tolerance)
    final = dataclasses.replace(scene, cycles=dataclasses.replace(c, tolerance=tolerance))
    result = simulate_scene(final, folder, progress=progress, n=n, rtol=rtol,
                            atol=rtol * spec.atol / spec.rtol,
                            **{k: v for k, v in changes.items() if k not in ("rtol", "atol")})
    e_space = d_space / 3.0 * (2 * n_p / n) ** 2
    tail = result.cycles.last_change * pulse * r / (1.0 - r)
    result.estimate = {
        "target": target, "unit": scene.output_units.pressure,
        "estimate": e_space + e_time + tail,
        "parts": {"space": e_space, "time": e_time, "periodic": tail},
        "chosen": {"n": n, "rtol": rtol, "tolerance": tolerance},
        "pilot": {"n": n_p, "cycles": K, "pulse": pulse, "ratio": r,
                  "space_difference": d_space},
        "met": bool(e_space <= budget and e_time <= budget and tail <= budget),
    }
    return result
