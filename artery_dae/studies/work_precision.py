"""Work-precision: error against CPU time for IDA, the trapezoidal rule and scipy's solve_ivp.

:func:`work_precision` runs one :class:`~artery_dae.spec.RunSpec` with each
:class:`Method` (IDA at an rtol and largest BDF order, the trapezoid at a dt,
scipy's BDF or Radau on the ODE form :class:`~artery_dae.studies.ode_form.OdeForm`
at an rtol) and measures, against a reference run on the same grid and output
times (default: IDA at rtol 1e-10, atol 1e-12), the errors of R:

- ``final_error``: max over x of |R(x, T) - R_ref(x, T)|;
- ``mid_error``: max over t of |R(L/2, t) - R_ref(L/2, t)|;
- ``l2_error``: sqrt of the mean over the output times and nodes of (R - R_ref)^2;
- ``max_error``: max over x and t of |R - R_ref|;
- ``mid_p_error``: max over t of |p(L/2, t) - p_ref(L/2, t)| (IDA and the
  trapezoid; None for solve_ivp, whose ODE form has no pressure unknowns);

with the CPU time of the solve (``time.process_time``; the problem's set-up,
shared by all runs, excluded): the median of ``repeats`` runs, and its ratio to the
CPU time of the reference run measured in the same study (``cpu_ratio``), the
figure to compare across machines and loads. Each point is appended to the caller's file
(CSV, or JSON lines for ``.jsonl``/``.json``) as soon as it is measured, flushed
and synced, so a killed study keeps its points. Every run has a wall-clock
limit: IDA's and the trapezoid's ``max_wall_s``; solve_ivp's right-hand side
raises once the limit has passed. A run that fails or hits the limit is a
point with ``status`` "failed" or "wall limit" and its reason, and the study
goes on.
"""

from __future__ import annotations

import csv
import json
import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from ..params import LAYOUT_NAMES
from ..problem import Problem
from ..run import build_run
from ..solution import Solution, SolverFailure
from ..solvers.base import WallClock, check_clock
from ..spec import RunSpec
from .ode_form import OdeForm
from .quantities import atol_of

KINDS = ("ida", "trapezoid", "BDF", "Radau")
#: The reference's default tolerance (atol = rtol / 100).
REFERENCE_RTOL = 1e-10
#: Default per-run wall-clock limit, seconds.
MAX_WALL_S = 120.0
POINT_FIELDS = ("family", "kind", "setting_name", "setting", "max_order", "status", "reason",
                "cpu_s", "wall_s", "steps", "final_error", "mid_error", "l2_error", "case",
                "repeats", "cpu_ratio", "max_error", "mid_p_error", "error_test_failures",
                "nonlinear_conv_failures", "layout")


@dataclass(frozen=True)
class Method:
    """One point of a work-precision study.

    Attributes
    ----------
    kind : {"ida", "trapezoid", "BDF", "Radau"}
    setting : float
        rtol (IDA, solve_ivp; atol = rtol / 100) or dt (trapezoid).
    max_order : int
        IDA's largest BDF order (1..5; ignored by the others).
    layout : str, optional
        The grid layout of the run (IDA and the trapezoid; ``docs/layouts.md``); None: the
        spec's. A study of several layouts needs a reference finer in space too
        (``work_precision(..., reference_refine=4)``).
    """

    kind: str
    setting: float
    max_order: int = 5
    layout: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"kind = {self.kind!r} is not known; admissible: "
                             f"{', '.join(KINDS)}")
        if not (isinstance(self.setting, int | float) and math.isfinite(self.setting)
                and 0 < self.setting < 1):
            raise ValueError(f"setting = {self.setting!r} is out of range; admissible: "
                             "numbers in (0, 1)")
        if self.max_order not in (1, 2, 3, 4, 5):
            raise ValueError(f"max_order = {self.max_order!r} is out of range; admissible: "
                             "1..5")
        if self.layout is not None and (self.layout not in LAYOUT_NAMES
                                        or self.kind not in ("ida", "trapezoid")):
            raise ValueError(f"layout = {self.layout!r} with kind = {self.kind!r} is out of "
                             f"range; admissible: None, or one of {', '.join(LAYOUT_NAMES)} "
                             "for kind 'ida' or 'trapezoid'")

    @property
    def family(self) -> str:
        """The line of the chart: ``IDA order 5``, ``trapezoid``, ``solve_ivp BDF``, with
        `` (staggered4)`` when the method names its layout."""
        if self.kind == "ida":
            name = f"IDA order {self.max_order}"
        else:
            name = "trapezoid" if self.kind == "trapezoid" else f"solve_ivp {self.kind}"
        return name if self.layout is None else f"{name} ({self.layout})"

    @property
    def setting_name(self) -> str:
        return "dt" if self.kind == "trapezoid" else "rtol"


def default_methods(
    ida_rtols: Sequence[float] = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8),
    max_orders: Sequence[int] = (5,),
    dts: Sequence[float] = (4e-3, 2e-3, 1e-3, 5e-4),
    ivp_rtols: Sequence[float] = (),
    ivp_kinds: Sequence[str] = ("BDF", "Radau"),
    layouts: Sequence[str | None] = (None,),
) -> list[Method]:
    """IDA at each rtol and order and the trapezoid at each dt, in each of ``layouts``
    (None: the spec's), and solve_ivp at each rtol (none by default: a dense-Jacobian ODE
    solve is slow at n = 200)."""
    return ([Method("ida", r, o, lay) for lay in layouts for o in max_orders for r in ida_rtols]
            + [Method("trapezoid", dt, layout=lay) for lay in layouts for dt in dts]
            + [Method(k, r) for k in ivp_kinds for r in ivp_rtols])


class PointLog:
    """Appends one point per call to a CSV or JSON-lines file, flushed and synced.

    A ``.jsonl``/``.json`` path gets JSON lines; any other a CSV with the header
    :data:`POINT_FIELDS` (written when the file is new or empty).
    """

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)
        self.jsonl = self.path.suffix in (".jsonl", ".json")
        try:
            self.fh = open(self.path, "a", newline="")
        except OSError as exc:
            raise ValueError(f"out = {str(path)!r} cannot be written ({exc.strerror}); "
                             "admissible: a writable file path") from None
        if not self.jsonl and self.fh.tell() == 0:
            csv.writer(self.fh).writerow(POINT_FIELDS)
            self._sync()

    def append(self, point: dict[str, Any]) -> None:
        if self.jsonl:
            self.fh.write(json.dumps(point) + "\n")
        else:
            csv.DictWriter(self.fh, POINT_FIELDS, extrasaction="ignore").writerow(
                {k: "" if point.get(k) is None else point[k] for k in POINT_FIELDS})
        self._sync()

    def _sync(self) -> None:
        self.fh.flush()
        os.fsync(self.fh.fileno())

    def close(self) -> None:
        self.fh.close()


def read_points(path: str | os.PathLike) -> list[dict[str, Any]]:
    """The points of a file written by :class:`PointLog` (numbers as floats, "" as None)."""
    path = Path(path)
    if path.suffix in (".jsonl", ".json"):
        return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    numeric = ("setting", "max_order", "cpu_s", "wall_s", "steps", "final_error", "mid_error",
               "l2_error", "repeats", "cpu_ratio", "max_error", "mid_p_error",
               "error_test_failures", "nonlinear_conv_failures")
    return [{k: (None if v == "" else float(v) if k in numeric else v) for k, v in r.items()}
            for r in rows]


class WallLimit(RuntimeError):
    """solve_ivp's run passed its wall-clock limit."""


class Deadline:
    """A function (solve_ivp's right-hand side or Jacobian) that raises :class:`WallLimit`
    once ``max_wall_s`` has passed on ``clock`` since it was made."""

    def __init__(self, f: Callable, max_wall_s: float, clock: WallClock | None = None) -> None:
        self.f, self.max_wall_s, self.clock = f, max_wall_s, check_clock(clock)
        self.t0 = self.clock()

    def __call__(self, *args: Any) -> Any:
        if self.clock() - self.t0 > self.max_wall_s:
            raise WallLimit(f"wall-clock limit max_wall_s = {self.max_wall_s:g} s reached")
        return self.f(*args)


@dataclass
class WorkPrecisionResult:
    """The points of :func:`work_precision`, in the order measured.

    Attributes
    ----------
    points : list of dict
        Keys :data:`POINT_FIELDS`.
    reference : dict
        ``label``, ``method``, ``rtol``, ``cpu_s``, ``steps`` of the reference run.
    out : str or None
        The file the points were appended to.
    """

    points: list[dict[str, Any]]
    reference: dict[str, Any]
    out: str | None = None

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def rows(self) -> list[dict[str, Any]]:
        return list(self.points)


def reference_spec(spec: RunSpec, rtol: float = REFERENCE_RTOL) -> RunSpec:
    """IDA at ``rtol`` (atol = rtol / 100) on the spec's grid and output times, unlimited."""
    d = RunSpec()
    return spec.replace(method="ida", rtol=rtol, atol=atol_of(rtol), max_order=5, dt=d.dt,
                        max_wall_s=None, max_steps=None)


def _method_spec(spec: RunSpec, method: Method, max_wall_s: float) -> RunSpec:
    d = RunSpec()
    if method.layout is not None:
        spec = spec.replace(layout=method.layout)
    if method.kind == "ida":
        return spec.replace(method="ida", rtol=method.setting, atol=atol_of(method.setting),
                            max_order=method.max_order, dt=d.dt, max_wall_s=max_wall_s)
    return spec.replace(method="trapezoid", dt=method.setting, rtol=d.rtol, atol=d.atol,
                        max_order=d.max_order, max_wall_s=max_wall_s)


def errors(R: np.ndarray, R_ref: np.ndarray, mid: int, p_mid: np.ndarray | None = None,
           p_mid_ref: np.ndarray | None = None) -> dict[str, float | None]:
    """final_error, mid_error, l2_error and max_error of R (shape (m, n + 1)) against
    R_ref; mid_p_error of p(L/2, t) against p_mid_ref when both are given (else None)."""
    if R.shape != R_ref.shape:
        raise ValueError(f"R of shape {R.shape} against a reference of shape {R_ref.shape}; "
                         "admissible: the same output times and grid")
    e = R - R_ref
    p_error = (None if p_mid is None or p_mid_ref is None
               else float(np.max(np.abs(p_mid - p_mid_ref))))
    return {"final_error": float(np.max(np.abs(e[-1]))),
            "mid_error": float(np.max(np.abs(e[:, mid]))),
            "l2_error": float(np.sqrt(np.mean(e ** 2))),
            "max_error": float(np.max(np.abs(e))), "mid_p_error": p_error}


def reference_on_nodes(reference: Solution, k: int, x: np.ndarray) -> np.ndarray:
    """R of the reference (on k times the cells) at the nodes ``x`` of a run.

    Every k-th node when the grids nest (the same layout's grid, uniform or graded);
    otherwise (a graded grid against a uniform one: staggered4 against staggered) a cubic
    spline in x of each output time (x = L / 2 is a node of both, so R(L / 2, t) and
    p(L / 2, t) need none).
    """
    nested = reference.x[::k]
    if nested.shape == x.shape and np.allclose(nested, x, rtol=0.0, atol=1e-12 * x[-1]):
        return reference.R[:, ::k]
    return CubicSpline(reference.x, reference.R, axis=1)(x)


def _status(reason: str) -> str:
    return "wall limit" if reason.startswith("wall-clock limit") else "failed"


def _run_dae(spec: RunSpec, method: Method, problem: Problem, max_wall_s: float,
             clock: WallClock | None) -> tuple[np.ndarray, np.ndarray | None, dict[str, Any]]:
    sol = build_run(_method_spec(spec, method, max_wall_s)).integrate(problem, clock=clock)
    counts = ("steps", "error_test_failures", "nonlinear_conv_failures")
    return sol.R, sol.p_mid, {"cpu_s": sol.stats["cpu_s"], "wall_s": sol.stats["wall_s"],
                              **{k: sol.stats[k] for k in counts if k in sol.stats}}


def _run_ivp(spec: RunSpec, method: Method, problem: Problem, max_wall_s: float,
             clock: WallClock | None) -> tuple[np.ndarray, np.ndarray | None, dict[str, Any]]:
    ode = OdeForm(problem)
    t_eval = build_run(spec).output_times
    f, jac = Deadline(ode.f, max_wall_s, clock), Deadline(ode.jac, max_wall_s, clock)
    jac.t0 = f.t0
    wall0, cpu0 = time.perf_counter(), time.process_time()
    r = solve_ivp(f, (float(t_eval[0]), float(t_eval[-1])), ode.x0, method=method.kind,
                  rtol=method.setting, atol=atol_of(method.setting), jac=jac, t_eval=t_eval)
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    if r.status != 0:
        raise RuntimeError(f"solve_ivp: {r.message}")
    return ode.radius(r.t, r.y), None, {"cpu_s": cpu, "wall_s": wall, "steps": int(r.nfev)}


def _check_reference_rtol(reference_rtol: Any, methods: Sequence[Method],
                          reference: Solution | None) -> None:
    """A reference run (when it is made here) tighter than every tolerance it measures: the
    "error" of a point at a tighter tolerance than the reference's is the reference's own.

    Raises
    ------
    ValueError
        ``reference_rtol`` not below the smallest rtol of the IDA and solve_ivp points.
    """
    if reference is not None:
        return
    rtols = [m.setting for m in methods if m.kind != "trapezoid"]
    if rtols and not (isinstance(reference_rtol, int | float)
                      and reference_rtol < min(rtols)):
        raise ValueError(
            f"reference_rtol = {reference_rtol!r} is not below the tightest tolerance it "
            f"measures, rtol {min(rtols):g}: each error would be the reference's own; "
            f"admissible: reference_rtol < {min(rtols):g} (100 times smaller or more is advised)")


def work_precision(
    spec: RunSpec,
    methods: Sequence[Method] | None = None,
    *,
    reference: Solution | None = None,
    reference_rtol: float = REFERENCE_RTOL,
    out: str | os.PathLike | None = None,
    max_wall_s: float = MAX_WALL_S,
    clock: WallClock | None = None,
    progress: Callable[[dict[str, Any]], None] | None = None,
    repeats: int = 1,
    repeat_below_s: float = math.inf,
    reference_refine: int = 1,
    reference_layout: str | None = None,
) -> WorkPrecisionResult:
    """Error against CPU time of each method on ``spec``'s case.

    Parameters
    ----------
    spec : RunSpec
        The case (physics, grid, scenario, t_end, dt_out); its method fields are
        replaced by each method's.
    methods : sequence of Method, optional
        Default :func:`default_methods` (IDA order 5 at rtol 1e-3 ... 1e-8, the
        trapezoid at dt 4e-3 ... 5e-4).
    reference : Solution, optional
        The reference run, on the same grid and output times; default: IDA at
        ``reference_rtol`` (atol = rtol / 100), run here without a limit.
    out : path, optional
        Each point is appended there as it is measured (CSV; JSON lines for a
        ``.jsonl`` or ``.json`` suffix).
    max_wall_s : float
        The wall-clock limit of each run, seconds (> 0).
    clock : callable() -> float, optional
        The wall clock of the limits (default ``time.perf_counter``): inject one in tests.
    progress : callable(point), optional
        Called with each point once it is written.
    repeats : int
        Runs of each method (>= 1): ``cpu_s`` and ``wall_s`` are their medians (the
        machines are shared and noisy); a method that fails is not repeated.
    repeat_below_s : float
        A method whose first run takes longer (CPU seconds) is not repeated: the
        noise of a long run is small against its time.
    reference_refine : int
        The reference (made here, or given) is on ``reference_refine`` times the spec's
        cells, read at the spec's nodes: 1 (default) measures the time error alone; a
        study of layouts at equal tolerances needs the space error too (4, say).
    reference_layout : str, optional
        The reference's layout (default the spec's).

    Returns
    -------
    WorkPrecisionResult

    Raises
    ------
    ValueError
        A bad spec, method, limit or reference, a reference_rtol not below every rtol
        measured (checked before any run).
    InitialStateError
        The case has no consistent start.
    """
    if not isinstance(spec, RunSpec):
        raise ValueError(f"spec = {spec!r:.60} is not a RunSpec; admissible: a RunSpec")
    methods = default_methods() if methods is None else list(methods)
    if not methods or not all(isinstance(m, Method) for m in methods):
        raise ValueError(f"methods = {methods!r:.80} is not a non-empty list of Method; "
                         "admissible: Method(kind, setting, max_order) items")
    if not (isinstance(max_wall_s, int | float) and math.isfinite(max_wall_s)
            and max_wall_s > 0):
        raise ValueError(f"max_wall_s = {max_wall_s!r} is out of range; admissible: finite "
                         "numbers > 0")
    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
        raise ValueError(f"repeats = {repeats!r} is out of range; admissible: integers >= 1")
    for m in methods:
        if m.kind in ("ida", "trapezoid"):
            build_run(_method_spec(spec, m, max_wall_s))
    _check_reference_rtol(reference_rtol, methods, reference)
    if (isinstance(reference_refine, bool) or not isinstance(reference_refine, int)
            or reference_refine < 1):
        raise ValueError(f"reference_refine = {reference_refine!r} is out of range; "
                         "admissible: integers >= 1")
    k = reference_refine
    base = reference_spec(spec, reference_rtol)
    ref_base = base.replace(n=spec.n * k, layout=reference_layout or spec.layout)
    ref_run = build_run(ref_base)
    if reference is not None and (not isinstance(reference, Solution)
                                  or reference.R.shape != (ref_run.output_times.size,
                                                           spec.n * k + 1)):
        raise ValueError("reference is not a Solution on the spec's grid (times "
                         "reference_refine) and output times; admissible: a Solution of n = "
                         f"{spec.n * k}, the same t_end and dt_out")
    problems: dict[str, Problem] = {}

    def problem_of(layout: str) -> Problem:
        if layout not in problems:
            problems[layout] = build_run(base.replace(layout=layout)).problem()
        return problems[layout]

    if reference is None:
        reference = ref_run.integrate(problem_of(ref_base.layout) if k == 1
                                      else ref_run.problem())
    p_mid_ref, mid = reference.p_mid, spec.n // 2
    refs: dict[str, np.ndarray] = {}

    def reference_R(layout: str) -> np.ndarray:
        if layout not in refs:
            refs[layout] = reference_on_nodes(reference, k, problem_of(layout).model.layout.x)
        return refs[layout]
    ref_info = {"label": ref_base.label(), "method": reference.method,
                "rtol": reference.options.get("rtol"),
                "cpu_s": float(reference.stats.get("cpu_s", float("nan"))),
                "steps": int(reference.stats.get("steps", 0))}
    log = None if out is None else PointLog(out)
    points: list[dict[str, Any]] = []
    try:
        for m in methods:
            point: dict[str, Any] = {
                "family": m.family, "kind": m.kind, "setting_name": m.setting_name,
                "setting": m.setting, "max_order": m.max_order if m.kind == "ida" else None,
                "status": "ok", "reason": "", "cpu_s": None, "wall_s": None, "steps": None,
                "final_error": None, "mid_error": None, "l2_error": None, "case": spec.label(),
                "repeats": 0, "cpu_ratio": None, "max_error": None, "mid_p_error": None,
                "error_test_failures": None, "nonlinear_conv_failures": None,
                "layout": m.layout or spec.layout}
            runner = _run_dae if m.kind in ("ida", "trapezoid") else _run_ivp
            problem = problem_of(m.layout or spec.layout)
            try:
                R, p_mid, stats = runner(spec, m, problem, max_wall_s, clock)
                point.update(errors(R, reference_R(m.layout or spec.layout), mid, p_mid,
                                    p_mid_ref))
                runs = [stats]
                if stats["cpu_s"] <= repeat_below_s:
                    runs += [runner(spec, m, problem, max_wall_s, clock)[2]
                             for _ in range(repeats - 1)]
                point.update(stats, repeats=len(runs),
                             cpu_s=float(np.median([r["cpu_s"] for r in runs])),
                             wall_s=float(np.median([r["wall_s"] for r in runs])))
                if ref_info["cpu_s"] > 0:
                    point["cpu_ratio"] = point["cpu_s"] / ref_info["cpu_s"]
            except (SolverFailure, WallLimit, RuntimeError, ValueError,
                    np.linalg.LinAlgError) as exc:
                reason = exc.reason if isinstance(exc, SolverFailure) else str(exc)
                point.update(status=_status(reason), reason=reason)
                if isinstance(exc, SolverFailure):
                    point.update(cpu_s=exc.stats.get("cpu_s"), wall_s=exc.stats.get("wall_s"),
                                 steps=exc.stats.get("steps"))
            points.append(point)
            if log is not None:
                log.append(point)
            if progress is not None:
                progress(point)
    finally:
        if log is not None:
            log.close()
    return WorkPrecisionResult(points, ref_info, None if out is None else str(out))
