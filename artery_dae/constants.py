"""Constants every layer shares, at the bottom of the import graph (it imports nothing).

The start time lives here, not in :mod:`artery_dae.problem` which sets a run up with it,
so that the readers of a solution's times (:mod:`artery_dae.interpolation`) need not
load the problem, the model and the Newton solver.
"""

#: Start time of every run (nondimensional).
T0 = 0.0
