"""What a result records of where it came from: the versions of the package, its
dependencies, Python and the platform (run.json, a saved Solution, an exported Dataset)."""

from __future__ import annotations

import platform
import sys
from importlib import metadata

#: The distributions whose versions every run records.
DEPENDENCIES = ("artery_dae", "numpy", "scipy", "scikit-sundae", "matplotlib", "threadpoolctl")


def package_version() -> str:
    """The installed version of artery_dae ("unknown" when run from a source tree)."""
    try:
        return metadata.version("artery_dae")
    except metadata.PackageNotFoundError:  # running from a source tree
        return "unknown"


def versions(extra: tuple[str, ...] = ()) -> dict[str, str]:
    """Python, the package, :data:`DEPENDENCIES` and ``extra`` distributions ("not
    installed" for a missing one), the platform and the interpreter."""
    found = {"python": platform.python_version()}
    for name in (*DEPENDENCIES, *extra):
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "not installed"
    found["platform"] = platform.platform()
    found["executable"] = sys.executable
    return found
