"""The cases of a sweep: a case is a run specification, and running one never raises.

A case is a :class:`~artery_dae.spec.RunSpec` (``Case`` is the same class):
plain data, not validated when built, so that a sweep holding a bad case
still runs and reports it. :func:`grid_cases` builds the Cartesian product
of some fields, :func:`run_case` runs one case and turns a failure into a
record, :func:`case_key` is a case's identity in a checkpoint.
"""

from __future__ import annotations

import itertools
import json
import traceback
from collections.abc import Mapping
from dataclasses import fields
from typing import Any

import numpy as np

from .analysis import summary
from .problem import InitialStateError
from .run import solve_spec
from .solution import RunInterrupted, Solution, SolverFailure
from .spec import RunSpec
from .threads import single_threaded

#: A sweep's case: the run specification.
Case = RunSpec

#: Every field at its default (of a recorded case written before the field existed).
_DEFAULTS = RunSpec().to_dict()
#: Values that :func:`grid_cases` takes as an axis of the product.
_AXIS_TYPES = (list, tuple, range, np.ndarray)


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


def simulate_case(case: Case) -> Solution:
    """The Solution of one case: :func:`artery_dae.run.solve_spec`, with its target error or
    sensitivities (raises on bad input or a failed run)."""
    return solve_spec(case)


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

    The case runs with one thread for every BLAS library and OpenMP runtime
    (:func:`artery_dae.threads.single_threaded`): process-wide, so a thread
    pool running several cases shares the setting.

    Raises
    ------
    RunInterrupted
        Ctrl-C during the integration: not a failure of the case, so it is
        not turned into a record.
    """
    record: dict[str, Any] = {"case": case.to_dict(), "label": case.label()}
    try:
        # A sweep runs one case per core: one thread per BLAS library and OpenMP runtime.
        with single_threaded():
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




def case_key(case: Mapping[str, Any] | Case) -> str:
    """The identity of a case in a checkpoint: its fields as canonical JSON (a recorded
    case lacking a field newer than its checkpoint has that field's default)."""
    data = case.to_dict() if isinstance(case, Case) else {**_DEFAULTS, **case}
    return json.dumps(data, sort_keys=True)
