"""The runs behind the paper's figures and claims, computed once and cached.

Shared by ``paper_figures.py`` and ``paper_claims.py``. Each case is run
through :func:`artery_dae.sweep.run_sweep` (a process pool), its summary and
R(1, t), p(1, t) series are cached as JSON in ``validation/out/paper_cache/``
under a key made of the case's parameters, so the second script (or a rerun)
only computes what is missing. Delete the folder to recompute.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from artery_dae.analysis import Oscillation, damped_oscillation_fit, stretches, summary
from artery_dae.sweep import Case, run_sweep, simulate_case

CACHE = Path(__file__).parent / "out" / "paper_cache"
#: Wall parameters of Fig. 2 and 3 (the paper's range 5 <= c <= 1000).
C_VALUES = (5.0, 7.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0)


def _key(case: Case) -> str:
    return hashlib.sha1(json.dumps(case.to_dict(), sort_keys=True).encode()).hexdigest()[:16]


def run_with_series(case: Case) -> dict:
    """Run one case; its summary plus the R(1, t) and p(1, t) series (picklable runner)."""
    sol = simulate_case(case)
    _, lambda2 = stretches(sol)
    return {
        "case": case.to_dict(), "label": case.label(), "status": "ok",
        "result": summary(sol),
        "series": {"t": sol.t.tolist(), "R_mid": sol.R_mid.tolist(),
                   "p_mid": sol.p_mid.tolist()},
        "max_S_dev": float(np.max(np.abs(sol.S - sol.x))),
        "max_R_dev": float(np.max(np.abs(sol.R - 1.0))),
        "argmax_lambda2_t": float(sol.t[np.unravel_index(lambda2.argmax(), lambda2.shape)[0]]),
    }


def run_cases(cases: list[Case], progress: bool = True) -> list[dict]:
    """Results of ``cases`` in order, from the cache or computed (in parallel)."""
    CACHE.mkdir(parents=True, exist_ok=True)
    missing = [c for c in cases if not (CACHE / f"{_key(c)}.json").exists()]
    if missing:
        if progress:
            print(f"  computing {len(missing)} of {len(cases)} runs "
                  f"({len(cases) - len(missing)} cached)", flush=True)
        result = run_sweep(missing, runner=run_with_series,
                           progress=(lambda d, n: print(f"    {d}/{n} done", flush=True))
                           if progress else None)
        for case, rec in zip(missing, result.records, strict=True):
            if rec["status"] == "ok":
                (CACHE / f"{_key(case)}.json").write_text(json.dumps(rec))
            else:
                print(f"  FAILED {case.label()}: {rec.get('error_type')}: {rec.get('reason')}")
    out = []
    for c in cases:
        path = CACHE / f"{_key(c)}.json"
        out.append(json.loads(path.read_text()) if path.exists()
                   else {"case": c.to_dict(), "status": "failed"})
    return out


def oscillation(record: dict) -> Oscillation:
    """St*, decay rate and R(1, inf) of a cached relaxation run, from its R(1, t) series."""
    series = record["series"]
    return damped_oscillation_fit(np.asarray(series["t"]), np.asarray(series["R_mid"]))
