"""The command line shows every warning once, as one line, and returns (issue: a
recorder that printed through ``showwarning`` inside its own ``catch_warnings`` looped
forever and ate memory)."""

import subprocess
import sys

import pytest

# A guard against a hang, not a timing: the blocks below take well under a second; before
# the fix the first never returned.
HANG_GUARD_S = 120

SCRIPT = """
import warnings
from artery_dae.cli.console import warnings_as_lines
from artery_dae.solvers.trapezoid import StepWarning
with warnings_as_lines():
    warnings.warn("overflow in exp", RuntimeWarning)
    warnings.warn("overflow in exp", RuntimeWarning)
    warnings.warn("two\\nlines", UserWarning)
    warnings.warn("a step too long", StepWarning)
print("returned")
"""


def test_warnings_in_the_cli_block_are_one_line_each_and_the_block_returns():
    try:
        done = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                              timeout=HANG_GUARD_S)
    except subprocess.TimeoutExpired:
        pytest.fail(f"_warnings_as_lines did not return within {HANG_GUARD_S} s")
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "returned"
    lines = done.stderr.splitlines()
    assert lines == [
        "artery-dae: warning: RuntimeWarning: overflow in exp",
        "artery-dae: warning: UserWarning: two lines",
        "artery-dae: warning: a step too long",
    ]


def test_a_run_with_a_tolerance_warning_finishes_and_warns_once(tmp_path):
    """The ToleranceWarning of an rtol below the round-off floor (cheap at n = 20)."""
    argv = [sys.executable, "-m", "artery_dae", "run", "--n", "20", "--rtol", "1e-14",
            "--t-end", "0.001", "--no-plots", "--out", str(tmp_path / "out")]
    try:
        done = subprocess.run(argv, capture_output=True, text=True, timeout=HANG_GUARD_S)
    except subprocess.TimeoutExpired:
        pytest.fail(f"artery-dae run did not return within {HANG_GUARD_S} s")
    assert done.returncode == 0, done.stderr
    floor = [line for line in done.stderr.splitlines() if "round-off floor" in line]
    assert len(floor) == 1
    assert floor[0].startswith("artery-dae: warning: rtol = 1e-14 is below")
