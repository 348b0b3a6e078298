"""Studies as library calls: convergence under refinement, work-precision, their charts.

- :func:`convergence` (:mod:`.convergence`): the refinements of one run in
  space or time, observed orders, Richardson extrapolation;
- :func:`work_precision` (:mod:`.work_precision`): error against CPU time for
  IDA, the trapezoidal rule and scipy's solve_ivp on the ODE form
  (:mod:`.ode_form`);
- :func:`convergence_to_folder`, :func:`work_precision_to_folder` (:mod:`.folders`):
  either study written into a folder, as ``artery-dae converge`` and ``compare`` do;
- the quantities they measure (:mod:`.quantities`) and their charts
  (:mod:`.charts`, matplotlib Figure objects).

Importing this package loads matplotlib and scipy.integrate: the CLI imports
it only for ``artery-dae converge`` and ``compare``.
"""

from __future__ import annotations

from .charts import plot_convergence, plot_work_precision
from .convergence import ROW_FIELDS as convergence_row_fields
from .convergence import TIME_RTOL, ConvergenceResult, convergence, observed_orders, richardson
from .folders import convergence_to_folder, work_precision_to_folder, write_rows
from .quantities import QUANTITIES, measure
from .work_precision import (
    MAX_WALL_S,
    POINT_FIELDS,
    Method,
    WorkPrecisionResult,
    default_methods,
    read_points,
    reference_spec,
    work_precision,
)

__all__ = ["MAX_WALL_S", "POINT_FIELDS", "QUANTITIES", "TIME_RTOL", "ConvergenceResult",
           "Method", "WorkPrecisionResult", "convergence", "convergence_row_fields",
           "default_methods", "measure", "observed_orders", "plot_convergence",
           "plot_work_precision", "read_points", "reference_spec", "richardson",
           "work_precision", "convergence_to_folder", "work_precision_to_folder",
           "write_rows"]
