"""Time integrators on the same residual; each returns a Solution."""

from .ida import IDAOptions, solve_ida

#: method name -> (options class, solve function)
METHODS = {"ida": (IDAOptions, solve_ida)}

__all__ = ["METHODS", "IDAOptions", "solve_ida"]
