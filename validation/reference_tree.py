"""An earlier commit of the package beside the working tree, for before-and-after scripts.

:func:`reference_tree` checks a commit out into a temporary ``git worktree``;
:func:`run_child` runs code in a fresh interpreter with a given tree's package
first on the path, and checks that it is that tree's package which was
imported (an editable install would otherwise win). Used by
``validation/before_after.py``, ``startup.py`` and ``threads.py``.
"""

from __future__ import annotations

import contextlib
import json
import os
import subprocess
import sys
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


@contextlib.contextmanager
def reference_tree(ref: str) -> Iterator[Path]:
    """A temporary worktree of commit ``ref`` (removed on exit)."""
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "ref"
        subprocess.run(["git", "worktree", "add", "--detach", "-q", str(tree), ref],
                       cwd=ROOT, check=True)
        try:
            yield tree
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=ROOT,
                           check=True)


def run_child(source: Path, code: str, args: Sequence[str] = (),
              env: Mapping[str, str] | None = None) -> dict:
    """Run ``code`` with the package under ``source``; the JSON object of its last line.

    The child must print a JSON object with a ``file`` key (``artery_dae.__file__``)
    on its last line.

    Raises
    ------
    RuntimeError
        The child imported another tree's package.
    """
    base = dict(os.environ if env is None else env)
    proc = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                          cwd=source, env={**base, "PYTHONPATH": str(source)}, check=True)
    record = json.loads(proc.stdout.strip().splitlines()[-1])
    if not record["file"].startswith(str(source)):
        raise RuntimeError(f"imported {record['file']}, not the package under {source}")
    return record
