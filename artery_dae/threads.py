"""Thread settings of the native libraries: BLAS thread pools and the OpenMP runtime.

Three OpenBLAS copies (numpy's, scipy's, scikit-sundae's) and scikit-sundae's
libgomp each start one thread per core. The set-up (steady state by Newton
with banded LU, consistent start) works on banded matrices of bandwidth ~10,
where extra BLAS threads only wait; a sweep runs one case per core already;
and SuperLU_MT's OpenMP threads spin while they wait (libgomp's default
OMP_WAIT_POLICY), burning the CPU time of the other runs on a shared machine
(``validation/threads.py``: n = 3200, sparse IDA). threadpoolctl sets the
pools' sizes at run time, in the process; the OpenMP wait policy is read from
the environment once, when libgomp is loaded (with scikit-sundae), so it must
be set before that.
"""

from __future__ import annotations

import os

from threadpoolctl import threadpool_limits

#: The OpenMP wait policy the CLI and a sweep's workers set when the environment has none.
OMP_WAIT_POLICY = "PASSIVE"


def one_blas_thread() -> threadpool_limits:
    """A context manager: every loaded BLAS library uses one thread inside it.

    Process-wide (threadpoolctl sets the libraries' own settings) and restored
    on exit.
    """
    return threadpool_limits(limits=1, user_api="blas")


def single_threaded() -> threadpool_limits:
    """A context manager: one thread for every BLAS library and OpenMP runtime loaded.

    For a sweep's workers, which run one case per core already.
    """
    return threadpool_limits(limits=1)


def passive_openmp() -> bool:
    """Set OMP_WAIT_POLICY = PASSIVE in the environment unless it is set already.

    Effective only before the OpenMP runtime is loaded (scikit-sundae's import),
    which in artery_dae happens when the first IDA stepper is made.

    Returns
    -------
    bool
        Whether the policy was set here (False: the environment already had one,
        which is kept).
    """
    if "OMP_WAIT_POLICY" in os.environ:
        return False
    os.environ["OMP_WAIT_POLICY"] = OMP_WAIT_POLICY
    return True
