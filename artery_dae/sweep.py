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
import json
import os
import signal
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .cases import Case, _lost, case_key, grid_cases, run_case, simulate_case
from .checkpoint import Checkpoint
from .threads import passive_openmp

#: ``progress(done, total)``: called after each finished case.
SweepProgress = Callable[[int, int], None]
#: ``runner(case) -> record``: what a worker runs; :func:`run_case` by default.
Runner = Callable[[Case], dict]

__all__ = ["Case", "Runner", "SweepInterrupted", "SweepProgress", "SweepResult", "case_key",
           "grid_cases", "run_case", "run_sweep", "simulate_case"]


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
    log = None if checkpoint is None else Checkpoint(checkpoint)
    todo = list(range(len(cases)))
    if log is not None:
        todo = log.fill_done(cases, records, retry_failed)
    own = executor is None and bool(todo)
    if own:
        executor = ProcessPoolExecutor(
            max_workers=min(len(todo), os.cpu_count() or 1), initializer=_init_worker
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
        if own:
            _stop_own_pool(executor)
        else:
            for future in futures:
                future.cancel()
        _keep_finished(futures, cases, records, log)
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
    futures: Mapping[Future, int], cases: Sequence[Case], records: list, log: Checkpoint | None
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


def _init_worker() -> None:
    """Initializer of the default pool's workers: Ctrl-C reaches the parent only, and
    OpenMP threads sleep rather than spin while they wait (if the worker has not loaded
    the OpenMP runtime yet: a forked worker inherits its parent's)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    passive_openmp()


def _stop_own_pool(executor: ProcessPoolExecutor) -> None:
    """Stop our own pool at once: cancel its pending cases, terminate its workers.

    The pool's manager thread must hear of the shutdown before it can see a
    worker die. A dead worker makes it mark every future it still holds as
    failed (BrokenProcessPool); one cancelled by another thread raises
    InvalidStateError there (CPython 3.11), printed as "Exception in thread
    Thread-1: Traceback ..." when a loaded machine delays the shutdown. So the
    shutdown with ``cancel_futures`` comes first, and the manager cancels the
    pending cases itself; the futures it then holds are running ones.
    """
    # shutdown(wait=False) drops the pool's references to these, so take them first.
    processes = list((getattr(executor, "_processes", None) or {}).values())
    manager = getattr(executor, "_executor_manager_thread", None)
    executor.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.terminate()
    if manager is not None:
        manager.join()  # every future settled: finished, cancelled or BrokenProcessPool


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


def _submit_all(
    executor: Executor,
    runner: Runner,
    cases: Sequence[Case],
    todo: Sequence[int],
    records: list,
    log: Checkpoint | None,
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
