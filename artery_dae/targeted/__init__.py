"""Accuracy-targeted runs: the layout, the grid n and IDA's rtol chosen for a target error of R.

:func:`artery_dae.run.solve_to` (and ``simulate(..., target_error=...)``, ``artery-dae run
--target-error``) returns the solution of the chosen (layout, n, rtol) with
``error_estimate``, the estimated max over nodes and output times of
|R - R_exact| of that run, and ``chosen``, the choice and the trials behind it.

**Layouts.** By default a targeted run plans only its own layout. With ``layouts``
given (``solve_to(..., layouts=("staggered", "staggered4"))``, ``artery-dae run
--target-layouts staggered staggered4``; :data:`TARGET_LAYOUTS`) it chooses between
them: a layout that refuses the case (the tube law, flow ends: a ValueError when its
first pilot is built) or whose pilot fails is left out, with the reason, and the
others go on; so is a layout that :func:`unstable_layout` names for the case's wall
(staggered4 at gamma < 0.5 with c >= 100: growing grid-scale modes in its measured
spectrum). Each layout is planned on its own (steps 1 and 2, with its own pilots,
probes and orders); the layouts
are compared by the predicted CPU time of their cheapest candidate, from a cost
model measured on that layout's own trials: CPU per step = b + a n, fitted to the
pilots and probes (relative least squares, a, b >= 0), times the steps of the
probe at the candidate's rtol (:func:`fit_step_cost`). The first layout is planned
first; a later layout's planning stops (``pruned``) before a trial that its
own cost model predicts to take more CPU than the best candidate so far is
predicted to (:func:`next_trial_cpu`; at once if that candidate is a trial
already run): continuing would then cost more than finishing with that candidate,
whatever the layout's own best turns out to be. What a layout has already spent
does not count against it. Within one layout the candidates
are still ranked by n * steps (the same ranking when b is small, and independent
of the machine's load).

The error of a run is taken as a space part C(x, t) n^-p plus a time part
tau(x, t; rtol) that depends on rtol and hardly on n (measured: the time error at
a given rtol varies by at most 1.43 times between n = 32 and n = 1024, no trend
with n; docs/performance.md). Every run is at atol = rtol / 100 and the spec's
max_order (lower orders did not pay: docs/performance.md).

1. **Pilots** n0, 2 n0, 4 n0, ... at the layout's pilot rtol (:func:`pilot_rtol`:
   ``RTOL_PILOT`` for a second-order layout; for a higher order the decade at or
   below the target, from ``RTOL_PILOT`` to ``RTOLS[2]``, since its pilot
   differences fall to the target's size on coarse grids, where a time error of
   rtol 1e-5 would hide them). From three of them the observed order p_obs =
   log2(d1 / d2) of the successive max differences; the doubling stops once p_obs
   is in the layout's asymptotic window (:data:`SCHEME_ORDERS`; for a scheme order
   above 2, the last two observed orders both in it: staggered4's max-norm orders
   overshoot and fall, 3.05, 4.78, 2.78 at c = 100, so one order in the window is not
   yet asymptotic) and the grid
   needed, (C / space budget)^(1/p) with C = d2 / (2^p - 1) n^p, is at most
   ``PILOT_REACH`` times the finest pilot n_p (or n_p reaches ``PILOT_MAX``). The
   order used is p = min(scheme order, p_obs): an order still falling towards the
   scheme's from above makes the estimate larger, one still rising from below is
   taken at its observed value; never an order above the observed one. The
   doubling also stops before a pilot whose difference is below ``PILOT_NOISE``
   times the pilots' time error tau(rtol_pilot) (probed first): it would measure
   rtol, not the grid. Pilots that end with p_obs outside the window (at
   ``PILOT_MAX`` or by the noise) double the space part.
2. **Time probes** on the coarsest pilot n0, rtol in decades from the pilot rtol
   down: tau(rtol) = ``TIME_SAFETY`` * 10/9 * max |R(rtol) - R(rtol / 10)| (a
   global error proportional to rtol gives the 10/9; the safety factor covers
   the variation with n and an error less than proportional). Each candidate rtol
   gives the smallest grid n(rtol) (a pilot from 2 n0 up, or a multiple of n_p or
   n_p / 2) whose predicted space part is ``SPACE_AIM`` of what the target
   leaves; the cheapest by n * (steps at rtol on n0) is the layout's best. The
   probing stops when a tighter rtol cannot beat the best (n can only fall to
   (C / target)^(1/p)), or at ``ROUND_OFF_MARGIN`` times IDA's round-off floor at
   n (:func:`artery_dae.solvers.ida.floor_at`).
3. **Estimate of the returned run** n_f (the chosen layout's): Richardson against
   the finest pilot g below n_f that divides it (k = n_f / g), on g's nodes,
   bounding the pilot's and the run's time errors::

       space = (max |R_g - R_nf| + tau(rtol_pilot) + tau(rtol)) / (k^p - 1)
       R_max = space + tau(rtol)

   (the sum of maxima, an upper bound of the max of the pointwise sum).
   ``R_mid`` per output time: the same at x = L/2 with the differences at each
   time and tau's max. If R_max exceeds the target, n grows by the measured
   space part (at most ``MAX_REFINES`` times).

A target that needs n above ``n_max`` or an rtol below the floor in every layout
raises ValueError with the best reachable under the fitted model (of the run's
own layout).

The modules: :mod:`.settings` (the constants above and the layouts' scheme orders),
:mod:`.plan` (steps 1 to 3 for one layout), :mod:`.cost` (the cost model and the
pruning), :mod:`.screen` (:func:`unstable_layout`), :mod:`.compete` (the layouts
planned in turn, the choice), :mod:`.solve` (:func:`solve_run_to`, for a built run; a
specification's entry, :func:`artery_dae.run.solve_to`, builds the run first).

Where it can fail (what the estimator cannot see): a pilot order that looks
asymptotic on the max differences but is not pointwise; a time error that grows
with n (steep fronts that need small steps only on fine grids) or whose n0 probe
is unrepresentative; errors between output times, and at nodes of n_f that are
not pilot nodes (the Richardson difference is taken on the pilot's nodes); a cost
per step that the pilots' grids do not represent (the fit is extrapolated to n_f).
"""

from __future__ import annotations

from .compete import (
    candidate_layouts,
    check_layouts,
    check_target_error,
    choose_and_solve,
    choose_layout_and_solve,
)
from .cost import fit_step_cost, next_trial_cpu, predicted_cpu
from .screen import unstable_layout
from .settings import (
    ASYMPTOTIC,
    MAX_REFINES,
    N_MAX,
    NOT_ASYMPTOTIC_SAFETY,
    PILOT_MAX,
    PILOT_N,
    PILOT_NOISE,
    PILOT_REACH,
    ROUND_OFF_MARGIN,
    RTOL_PILOT,
    RTOLS,
    SCHEME_ORDERS,
    SPACE_AIM,
    TARGET_LAYOUTS,
    TIME_SAFETY,
    pilot_rtol,
    scheme_order,
)
from .solve import TargetedRun, run_start, solve_run_to

__all__ = ["ASYMPTOTIC", "MAX_REFINES", "NOT_ASYMPTOTIC_SAFETY", "N_MAX", "PILOT_MAX",
           "PILOT_N", "PILOT_NOISE", "PILOT_REACH", "ROUND_OFF_MARGIN", "RTOLS", "RTOL_PILOT",
           "SCHEME_ORDERS", "SPACE_AIM", "TARGET_LAYOUTS", "TIME_SAFETY", "TargetedRun",
           "candidate_layouts", "check_layouts", "check_target_error",
           "choose_and_solve", "choose_layout_and_solve", "fit_step_cost", "next_trial_cpu",
           "pilot_rtol", "predicted_cpu", "run_start", "scheme_order", "solve_run_to",
           "unstable_layout"]
