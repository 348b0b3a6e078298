"""Time integrators on the same residual; each returns a Solution."""

from .ida import IDAOptions, ToleranceWarning, solve_ida
from .trapezoid import TrapezoidOptions, solve_trapezoid

#: method name -> (options class, solve function)
METHODS = {
    "ida": (IDAOptions, solve_ida),
    "trapezoid": (TrapezoidOptions, solve_trapezoid),
}

__all__ = ["METHODS", "IDAOptions", "ToleranceWarning", "TrapezoidOptions", "solve_ida",
           "solve_trapezoid"]
