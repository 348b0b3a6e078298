"""Parameter sweeps: many runs through any :class:`concurrent.futures.Executor`.

A :class:`Case` holds the parameters of one run, :func:`grid_cases` builds the
Cartesian product of some of them, :func:`run_case` runs one case and never
raises for a failed one, and :func:`run_sweep` sends every case through
``executor.submit`` and collects one record per case, in the order of the
cases, into a :class:`SweepResult`. A case that fails (bad input, a failed
integration, a failed initial state, a worker that died, an argument that
could not be pickled) comes back with ``status = "failed"`` and its reason:
nothing is dropped.

On a process pool (the default: one worker per core)::

    from artery_dae.sweep import grid_cases, run_sweep

    if __name__ == "__main__":   # needed wherever workers start by spawn/forkserver
        cases = grid_cases(c=[5, 20, 50, 200, 1000], gamma=[0.5, 2.0],
                           St=[0.8, 1.0, 1.2], scenario="forced", n=100, t_end=10.0)
        result = run_sweep(cases)                # ProcessPoolExecutor(min(30, cpu_count))
        print(result.summary_line())             # "30 cases: 30 ok, 0 failed (...)"
        result.to_csv("sweep.csv")               # one row per case, failures with their reason
        for record in result.failed:
            print(record["label"], record["error_type"], record["reason"])

On a dask.distributed cluster (``pip install 'artery_dae[dask]'``), through
the Client's ``concurrent.futures`` interface, :meth:`Client.get_executor`::

    from dask.distributed import Client, LocalCluster

    if __name__ == "__main__":
        with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
            result = run_sweep(cases, client.get_executor())

For a real cluster replace the LocalCluster by ``Client("tcp://scheduler:8786")``;
``artery_dae`` must be installed on the workers. Use one thread per worker
process: a case is single-threaded and holds the GIL most of the time.

Interruption and resume: with ``checkpoint="sweep.jsonl"`` every finished
case's record is appended to that file (JSON lines, flushed and synced as it
arrives), and a later call with the same file skips the cases recorded there
as ok::

    try:
        result = run_sweep(cases, checkpoint="sweep.jsonl")
    except SweepInterrupted as stop:       # Ctrl-C: the finished cases are kept
        print(stop)                        # "sweep interrupted: 12 of 30 cases finished ..."
        result = stop.result               # finished records, the rest "interrupted"
    result = run_sweep(cases, checkpoint="sweep.jsonl")   # runs only the other 18
"""

from __future__ import annotations

import csv
import itertools
import json
import os
import signal
import time
import traceback
import warnings
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from .analysis import summary
from .params import GridParameters, PhysicalParameters
from .scenarios import InitialStateError, Scenario, build_problem
from .solution import RunInterrupted, SolverFailure
from .solvers import METHODS

#: ``progress(done, total)``: called after each finished case.
SweepProgress = Callable[[int, int], None]
#: ``runner(case) -> record``: what a worker runs; :func:`run_case` by default.
Runner = Callable[["Case"], dict]

#: Case fields that each method turns into its options (all others keep the options' defaults).
_OPTION_FIELDS = {"ida": ("rtol", "atol", "max_order"), "trapezoid": ("dt",)}
_LIMIT_FIELDS = ("max_steps", "max_wall_s")
#: Fields always named in a label; the others only when they differ from their default.
_LABEL_FIELDS = ("c", "gamma", "n", "scenario")
#: Values that :func:`grid_cases` takes as an axis of the product.
_AXIS_TYPES = (list, tuple, range, np.ndarray)


@dataclass(frozen=True)
class Case:
    """The parameters of one run (nondimensional, as in the paper).

    A Case is plain data: it is not validated when built, so that a sweep
    containing a bad case still runs and reports it; :func:`run_case`
    validates (through the parameter classes) and reports a ValueError as a
    failed case. Numpy scalars are stored as Python numbers.

    Parameters
    ----------
    c : float
        Wall material parameter of w = c (e^Q - 1); the paper: 5 <= c <= 1000.
    gamma : float
        Wall viscosity coefficient: 0, or at least 1e-12.
    n : int
        Number of grid cells, even, >= 4.
    layout : {"staggered", "paper"}
        Grid layout (:class:`artery_dae.GridParameters`).
    t_end : float
        Final time.
    scenario : {"relaxation", "forced"}
        Relaxation from the viscous steady flow (3.6), or an oscillating end
        pressure (3.7).
    eps, St, end : float, float, {"right", "left"}
        Amplitude, Strouhal number and end of the forcing (forced only).
    dp : float
        Pressure drop of the initial viscous steady flow.
    method : {"ida", "trapezoid"}
        The integrator.
    rtol, atol : float
        IDA's tolerances (the trapezoid's Newton tolerances keep their defaults).
    max_order : int
        IDA's largest BDF order, 1..5 (ignored by the trapezoid).
    dt : float
        Time step of the trapezoidal rule (ignored by IDA).
    dt_out : float or None
        Spacing of the output times; None: (t_end - t0) / 1000.
    max_steps, max_wall_s : int or None, float or None
        Step budget and wall-clock limit (s) of the integration; None keeps the
        method's defaults. A case over its limit fails with SolverFailure.
    allow_inadmissible_c : bool
        Accept 0 < c < 5.
    """

    c: float = 50.0
    gamma: float = 2.0
    n: int = 200
    layout: str = "staggered"
    t_end: float = 10.0
    scenario: str = "relaxation"
    eps: float = 1.0
    St: float = 1.0
    end: str = "right"
    dp: float = 1.0
    method: str = "ida"
    rtol: float = 1e-6
    atol: float = 1e-8
    max_order: int = 5
    dt: float = 1e-3
    dt_out: float | None = 0.01
    max_steps: int | None = None
    max_wall_s: float | None = None
    allow_inadmissible_c: bool = False

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, np.generic):
                object.__setattr__(self, f.name, value.item())

    def to_dict(self) -> dict[str, Any]:
        """The fields as a JSON-able dict (``Case(**d)`` gives the case back)."""
        return asdict(self)

    def label(self) -> str:
        """A short id: c, gamma, n, scenario, then every field that is not its default.

        Example: ``"c=50,gamma=2,n=16,forced,t_end=0.1,St=1.2"``.
        """
        parts = [f"{name}={_fmt(getattr(self, name))}" for name in _LABEL_FIELDS[:-1]]
        parts.append(self.scenario)
        parts += [
            f"{f.name}={_fmt(getattr(self, f.name))}"
            for f in fields(self)
            if f.name not in _LABEL_FIELDS and getattr(self, f.name) != f.default
        ]
        return ",".join(parts)

    def options(self):
        """The method's options object (IDAOptions or TrapezoidOptions).

        Raises
        ------
        ValueError
            An unknown method or bad option values (those of the other method
            too, as on the command line: a bad value is refused whichever
            method runs).
        """
        if not isinstance(self.method, str) or self.method not in METHODS:
            raise ValueError(
                f"method = {self.method!r} is not known; admissible: {', '.join(METHODS)}"
            )
        built = {}
        for method, (options_type, _) in METHODS.items():
            names = _OPTION_FIELDS[method] + _LIMIT_FIELDS
            values = {name: getattr(self, name) for name in names}
            built[method] = options_type(**{k: v for k, v in values.items() if v is not None})
        return built[self.method]


def _fmt(value: Any) -> str:
    """Shortest readable form of a value that still tells distinct floats apart."""
    if isinstance(value, float):
        short = f"{value:g}"
        return short if float(short) == value else repr(value)
    return str(value)


def grid_cases(**fields_: Any) -> list[Case]:
    """Cases on the Cartesian product of the fields given as sequences.

    Every keyword is a :class:`Case` field. A list, tuple, range or array is
    an axis of the product; any other value (a number, a string, None) is
    common to all cases. The first axis varies slowest.

    Examples
    --------
    >>> cases = grid_cases(c=[5, 50], gamma=[0.5, 2.0], St=[0.9, 1.1],
    ...                    scenario="forced", n=16, t_end=0.1)
    >>> len(cases), cases[1].label()
    (8, 'c=5,gamma=0.5,n=16,forced,t_end=0.1,St=1.1')

    Raises
    ------
    ValueError
        An unknown field, or an empty axis.
    """
    known = {f.name for f in fields(Case)}
    unknown = sorted(set(fields_) - known)
    if unknown:
        raise ValueError(
            f"fields {', '.join(unknown)} are not known; admissible: {', '.join(sorted(known))}"
        )
    axes = {k: list(v) for k, v in fields_.items() if isinstance(v, _AXIS_TYPES)}
    common = {k: v for k, v in fields_.items() if k not in axes}
    for name, values in axes.items():
        if not values:
            raise ValueError(f"{name} = [] is empty; admissible: a non-empty sequence")
    return [
        Case(**common, **dict(zip(axes, values, strict=True)))
        for values in itertools.product(*axes.values())
    ]


def simulate_case(case: Case):
    """The Solution of one case (raises on bad input or a failed run)."""
    physics = PhysicalParameters(
        c=case.c, gamma=case.gamma, allow_inadmissible_c=case.allow_inadmissible_c
    )
    scenario = Scenario(kind=case.scenario, eps=case.eps, St=case.St, end=case.end, dp=case.dp)
    options = case.options()
    _, solve = METHODS[case.method]
    problem = build_problem(physics, GridParameters(n=case.n, layout=case.layout), scenario)
    return solve(problem, case.t_end, options, dt_out=case.dt_out)


def run_case(case: Case) -> dict[str, Any]:
    """Run one case; a failure is a record, not an exception.

    Returns
    -------
    dict
        ``case`` (``case.to_dict()``), ``label`` and ``status``. With status
        "ok": ``result``, the run summary of :func:`artery_dae.analysis.summary`.
        With status "failed": ``error_type`` (ValueError for bad input,
        SolverFailure, InitialStateError, or any other exception's type name)
        and ``reason``; a SolverFailure adds ``t_reached``, any unexpected
        exception its ``traceback``.

    Raises
    ------
    RunInterrupted
        Ctrl-C during the integration: not a failure of the case, so it is
        not turned into a record.
    """
    record: dict[str, Any] = {"case": case.to_dict(), "label": case.label()}
    try:
        result = summary(simulate_case(case))
    except RunInterrupted:
        raise  # Ctrl-C is not a result of the case: the sweep stops (see run_sweep)
    except SolverFailure as exc:
        return {**record, **_failure(exc, exc.reason), "t_reached": float(exc.t_reached)}
    except (ValueError, InitialStateError) as exc:
        return {**record, **_failure(exc)}
    except Exception as exc:  # a bug or an unforeseen failure: still one case's record
        return {**record, **_failure(exc), "traceback": traceback.format_exc()}
    return {**record, "status": "ok", "result": result}


def _failure(exc: BaseException, reason: str | None = None) -> dict[str, Any]:
    return {
        "status": "failed",
        "error_type": type(exc).__name__,
        "reason": str(exc) if reason is None else reason,
    }


def _lost(case: Any, exc: BaseException) -> dict[str, Any]:
    """The record of a case whose future raised (worker died, pickling error, runner bug)."""
    if isinstance(case, Case):
        record = {"case": case.to_dict(), "label": case.label()}
    else:
        record = {"case": repr(case), "label": repr(case)}
    return {**record, **_failure(exc, str(exc) or repr(exc))}


@dataclass
class SweepResult:
    """One record per case, in the order of the cases.

    Attributes
    ----------
    records : list of dict
        As returned by :func:`run_case` (``status`` "ok" or "failed").
    wall_s : float
        Wall-clock time of the whole sweep, in seconds.
    """

    records: list[dict[str, Any]]
    wall_s: float = float("nan")

    def __len__(self) -> int:
        return len(self.records)

    def __iter__(self) -> Iterator[dict[str, Any]]:
        return iter(self.records)

    def __getitem__(self, i: int) -> dict[str, Any]:
        return self.records[i]

    @property
    def ok(self) -> list[dict[str, Any]]:
        """The records of the cases that ran to their final time."""
        return [r for r in self.records if r.get("status") == "ok"]

    @property
    def failed(self) -> list[dict[str, Any]]:
        """The records of the failed cases, each with ``error_type`` and ``reason``.

        In the partial result of an interrupted sweep this includes the cases
        that did not finish (status "interrupted").
        """
        return [r for r in self.records if r.get("status") != "ok"]

    @property
    def interrupted(self) -> list[dict[str, Any]]:
        """The records of the cases an interruption left unfinished (status "interrupted")."""
        return [r for r in self.records if r.get("status") == INTERRUPTED]

    def summary_line(self) -> str:
        """E.g. ``"20 cases: 19 ok, 1 failed (3.2 s)"`` (plus ", 8 interrupted")."""
        stopped = len(self.interrupted)
        failed = len(self.failed) - stopped
        extra = f", {stopped} interrupted" if stopped else ""
        return (
            f"{len(self.records)} cases: {len(self.ok)} ok, {failed} failed{extra} "
            f"({self.wall_s:.3g} s)"
        )

    def table(self) -> list[dict[str, Any]]:
        """Flat rows for a CSV: label, status, the case fields, then the result.

        The result's own copies of the case parameters (c, gamma, n, ...) are
        not repeated; a failed case has ``error_type``, ``reason`` (and
        ``t_reached`` for a SolverFailure) instead of the result.
        """
        rows = []
        for r in self.records:
            case = r["case"] if isinstance(r.get("case"), Mapping) else {"case": r.get("case")}
            row = {"label": r.get("label"), "status": r.get("status"), **case}
            extra = (
                r.get("result", {})
                if r.get("status") == "ok"
                else {k: r[k] for k in ("error_type", "reason", "t_reached") if k in r}
            )
            row.update({k: v for k, v in extra.items() if k not in row})
            rows.append(row)
        return rows

    def to_csv(self, path: str | os.PathLike) -> Path:
        """Write :meth:`table` as CSV (columns: the union of all rows' keys)."""
        rows = self.table()
        columns = list(dict.fromkeys(k for row in rows for k in row))
        path = Path(path)
        with path.open("w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=columns, restval="")
            writer.writeheader()
            writer.writerows(rows)
        return path

    def to_json(self, path: str | os.PathLike) -> Path:
        """Write the summary line, the wall time and all records as JSON."""
        path = Path(path)
        doc = {"summary": self.summary_line(), "wall_s": self.wall_s, "records": self.records}
        path.write_text(json.dumps(doc, indent=1))
        return path


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C during :func:`run_sweep`; a KeyboardInterrupt carrying what was done.

    Attributes
    ----------
    result : SweepResult
        One record per case: the finished ones (also in the checkpoint, if
        any), status "interrupted" for the others.
    checkpoint : Path or None
        The checkpoint file that holds the finished records.
    """

    def __init__(self, result: SweepResult, checkpoint: Path | None) -> None:
        done = len(result) - len(result.interrupted)
        where = f"; finished cases recorded in {checkpoint}" if checkpoint else ""
        super().__init__(f"sweep interrupted: {done} of {len(result)} cases finished{where}")
        self.result = result
        self.checkpoint = checkpoint

    def __reduce__(self):
        return type(self), (self.result, self.checkpoint)


def run_sweep(
    cases: Iterable[Case],
    executor: Executor | None = None,
    *,
    runner: Runner = run_case,
    progress: SweepProgress | None = None,
    checkpoint: str | os.PathLike | None = None,
    retry_failed: bool = True,
) -> SweepResult:
    """Run every case through ``executor.submit(runner, case)``.

    Parameters
    ----------
    cases : iterable of Case
    executor : concurrent.futures.Executor, optional
        Any executor: a process or thread pool, or a dask.distributed
        ``client.get_executor()``. It is left running. Default: a
        ``ProcessPoolExecutor`` with min(len(cases), cpu_count) workers,
        shut down at the end; its workers ignore SIGINT (Ctrl-C is handled
        here, once).
    runner : callable(Case) -> dict
        What each worker runs; must be picklable for a process pool (a
        module-level function). Default :func:`run_case`.
    progress : callable(done, total), optional
        Called in the caller's process after each finished case.
    checkpoint : path, optional
        A JSON-lines file: each finished case's record is appended (one
        line, flushed and synced) as it arrives. Cases already recorded there
        as ok (same :meth:`Case.to_dict`) are not run again: their records
        are taken from the file. A missing file is created.
    retry_failed : bool
        With a checkpoint: run the cases recorded as failed again (default
        True: a failure may be transient, a dead worker or a wall-clock
        limit); False takes their failed records from the file too.

    Returns
    -------
    SweepResult
        One record per case, in the order of ``cases``. A case whose submit
        or future raised (a worker died: BrokenProcessPool, KilledWorker; a
        pickling error; an exception in the runner) is a failed record with
        the exception's type and message.

    Raises
    ------
    ValueError
        A case that is not a :class:`Case`, a runner or progress that is not
        callable, an executor without ``submit``, a checkpoint that cannot
        be read or written.
    SweepInterrupted
        Ctrl-C (KeyboardInterrupt, also one from a worker's RunInterrupted):
        the pending cases are cancelled, the workers of the default pool are
        stopped (the running cases are abandoned: a resume runs them again),
        the finished records stay in the checkpoint, and the exception's
        ``result`` holds them. A caller's executor keeps running its busy
        workers; their records are not collected.
    """
    cases = _check_sweep_arguments(cases, executor, runner, progress)
    start = time.perf_counter()
    records: list[dict[str, Any] | None] = [None] * len(cases)
    log = None if checkpoint is None else _Checkpoint(checkpoint)
    todo = list(range(len(cases)))
    if log is not None:
        todo = log.fill_done(cases, records, retry_failed)
    own = executor is None and bool(todo)
    if own:
        executor = ProcessPoolExecutor(
            max_workers=min(len(todo), os.cpu_count() or 1), initializer=_ignore_sigint
        )
    futures: dict[Future, int] = {}
    try:
        futures = _submit_all(executor, runner, cases, todo, records, log)
        done = len(cases) - len(futures)
        for future in as_completed(futures):
            i = futures[future]
            records[i] = _collect(future, cases[i])
            if log is not None:
                log.append(records[i])
            done += 1
            if progress is not None:
                progress(done, len(cases))
    except KeyboardInterrupt:
        for future in futures:
            future.cancel()
        _keep_finished(futures, cases, records, log)
        if own:
            _stop_workers(executor)
        partial = [r if r is not None else _interrupted(cases[i]) for i, r in enumerate(records)]
        result = SweepResult(partial, time.perf_counter() - start)
        raise SweepInterrupted(result, None if log is None else log.path) from None
    finally:
        if own:
            executor.shutdown(wait=True, cancel_futures=True)
        if log is not None:
            log.close()
    return SweepResult(records, time.perf_counter() - start)


#: Status of a case that an interrupted sweep left unfinished (never written to a checkpoint).
INTERRUPTED = "interrupted"


def _interrupted(case: Case) -> dict[str, Any]:
    return {"case": case.to_dict(), "label": case.label(), "status": INTERRUPTED,
            "reason": "the sweep was interrupted before this case finished"}


def _keep_finished(
    futures: Mapping[Future, int], cases: Sequence[Case], records: list, log: _Checkpoint | None
) -> None:
    """After an interruption: collect the cases that finished but were not collected yet."""
    for future, i in futures.items():
        if records[i] is not None or not future.done() or future.cancelled():
            continue
        if future.exception() is not None:
            continue  # interrupted, or a worker that died with the pool: run it again
        records[i] = _collect(future, cases[i])
        if log is not None:
            log.append(records[i])


def _ignore_sigint() -> None:
    """Initializer of the default pool's workers: Ctrl-C reaches the parent only."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _stop_workers(executor: Executor) -> None:
    """Terminate the worker processes of our own pool (an interrupted sweep abandons them)."""
    processes = getattr(executor, "_processes", None) or {}
    for process in list(processes.values()):
        if hasattr(process, "terminate"):
            process.terminate()


def _check_sweep_arguments(cases, executor, runner, progress) -> list[Case]:
    cases = list(cases)
    for i, case in enumerate(cases):
        if not isinstance(case, Case):
            raise ValueError(
                f"cases[{i}] = {case!r:.80} is not a Case; admissible: Case objects "
                "(see grid_cases)"
            )
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise ValueError(
            f"executor = {executor!r:.80} has no submit method; admissible: a "
            "concurrent.futures.Executor or None"
        )
    if not callable(runner):
        raise ValueError(f"runner = {runner!r:.80} is not callable; admissible: a function")
    if progress is not None and not callable(progress):
        raise ValueError(
            f"progress = {progress!r:.80} is not callable; admissible: None or a function"
        )
    return cases


def case_key(case: Mapping[str, Any] | Case) -> str:
    """The identity of a case in a checkpoint: its fields as canonical JSON."""
    data = case.to_dict() if isinstance(case, Case) else dict(case)
    return json.dumps(data, sort_keys=True)


class _Checkpoint:
    """The JSON-lines file of finished records: read on start, appended as cases finish."""

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)
        self.done = self._read()
        try:
            self._fh = self.path.open("a", encoding="utf-8")
        except OSError as exc:
            raise ValueError(
                f"checkpoint = {str(self.path)!r} cannot be written ({exc.strerror or exc}); "
                "admissible: a writable file path"
            ) from None

    def _read(self) -> dict[str, dict[str, Any]]:
        """Records by case key; the last line of a case wins. Unreadable lines are skipped."""
        if not self.path.exists():
            return {}
        try:
            text = self.path.read_text(encoding="utf-8", errors="replace")
        except OSError as exc:
            raise ValueError(
                f"checkpoint = {str(self.path)!r} cannot be read ({exc.strerror or exc}); "
                "admissible: a JSON-lines file written by run_sweep"
            ) from None
        done, skipped = {}, 0
        for line in text.splitlines():
            if not line.strip():
                continue
            try:
                record = json.loads(line)
                key = case_key(record["case"])
                if record["status"] not in ("ok", "failed"):
                    raise ValueError(record["status"])
            except (ValueError, KeyError, TypeError):
                skipped += 1  # e.g. the last line cut short by a killed process
                continue
            done[key] = record
        if skipped:
            warnings.warn(f"checkpoint {self.path}: {skipped} unreadable line(s) skipped",
                          RuntimeWarning, stacklevel=3)
        return done

    def fill_done(self, cases: Sequence[Case], records: list, retry_failed: bool) -> list[int]:
        """Copy the recorded results into ``records``; the indices still to run."""
        todo = []
        for i, case in enumerate(cases):
            record = self.done.get(case_key(case))
            if record is not None and (record["status"] == "ok" or not retry_failed):
                records[i] = record
            else:
                todo.append(i)
        return todo

    def append(self, record: dict[str, Any]) -> None:
        self._fh.write(json.dumps(record, default=_json_default) + "\n")
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def close(self) -> None:
        self._fh.close()


def _json_default(value: Any) -> Any:
    """JSON for what a runner may put in a record: numpy values as numbers, the rest as text."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return repr(value)


def _submit_all(
    executor: Executor,
    runner: Runner,
    cases: Sequence[Case],
    todo: Sequence[int],
    records: list,
    log: _Checkpoint | None,
) -> dict[Future, int]:
    """Submit each case to run; a case whose submit itself raises gets its failed record now."""
    futures = {}
    for i in todo:
        try:
            futures[executor.submit(runner, cases[i])] = i
        except Exception as exc:  # e.g. a broken pool, an argument dask cannot serialise
            records[i] = _lost(cases[i], exc)
            if log is not None:
                log.append(records[i])
    return futures


def _collect(future: Future, case: Case) -> dict[str, Any]:
    try:
        record = future.result()
    except KeyboardInterrupt:
        raise  # a worker's RunInterrupted (or KeyboardInterrupt): the sweep stops
    except Exception as exc:
        return _lost(case, exc)
    if not isinstance(record, dict) or record.get("status") not in ("ok", "failed"):
        bad = TypeError(f"runner returned {record!r:.200}, not a record with status ok/failed")
        return _lost(case, bad)
    return record
