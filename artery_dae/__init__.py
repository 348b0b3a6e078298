"""artery_dae: pulse and pressure waves in a deformable artery as an index-1 DAE.

The model is G. Pontrelli's (*Nonlinear problems in arterial flows*): a 1D
cross-section-averaged fluid coupled to a nonlinear viscoelastic membrane,
discretised on the paper's staggered grid and integrated by SUNDIALS IDA.

Quick use::

    import artery_dae as ad
    sol = ad.simulate(ad.PhysicalParameters(c=50, gamma=2), ad.GridParameters(n=200),
                      t_end=10.0)
    sol.R_mid          # R(1, t)
    sol.save("run.npz")

    run = ad.simulate(ad.load_scene("carotid"), n=100)   # a scene in physical units
    run.summary()["sites"]["mid"]                       # mmHg, ml/s, mm (docs/scenes.md)
"""

from __future__ import annotations

from .constants import T0
from .entry import simulate
from .fitting import FitResult, fit
from .params import GridParameters, PhysicalParameters
from .problem import InitialStateError, Problem, build_problem
from .run import Run, build_run, solve_spec
from .scenarios import Scenario
from .scenes.scene import Scene, load_scene
from .solution import RunInterrupted, Solution, SolverFailure
from .solvers import METHODS, IDAOptions, TrapezoidOptions, solve_ida, solve_trapezoid
from .spec import RunSpec

__all__ = [
    "FitResult", "GridParameters", "IDAOptions", "InitialStateError", "METHODS",
    "PhysicalParameters", "Problem", "Run", "RunInterrupted", "RunSpec", "Scenario", "Scene",
    "Solution", "SolverFailure", "T0", "TrapezoidOptions", "build_problem", "build_run", "fit",
    "load_scene", "simulate", "solve_ida", "solve_spec", "solve_trapezoid",
]
