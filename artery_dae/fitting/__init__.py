"""Fitting the wall's parameters to measured records (issue 15).

- :mod:`.record`: the measured record (CSV, mapping, DataFrame), checked;
- :mod:`.parameters`: the fitted parameters, their coordinates (log c, log gamma) and
  bounds;
- :mod:`.model`: the model at the record's times and its Jacobian (finite differences
  or forward sensitivities);
- :mod:`.least_squares`: weighted least squares from one start, the covariance;
- :mod:`.estimate`: :func:`fit` and :class:`FitResult`;
- :mod:`.charts`: the figure of data, fitted model and residuals.

Importing it loads neither matplotlib nor scipy.optimize (:mod:`.charts` is imported on
its own).
"""

from __future__ import annotations

from .estimate import (
    FIT_DEFAULTS,
    FitProgress,
    FitResult,
    fit,
    identifiability_remarks,
    matched_start,
)
from .model import JACOBIANS, ModelEvaluation
from .parameters import FIT_PARAMETERS, Coordinates, default_bounds
from .record import Record, as_record, read_record

__all__ = ["FIT_DEFAULTS", "FIT_PARAMETERS", "JACOBIANS", "Coordinates", "FitProgress",
           "FitResult", "ModelEvaluation", "Record", "as_record", "default_bounds", "fit",
           "identifiability_remarks", "matched_start", "read_record"]
