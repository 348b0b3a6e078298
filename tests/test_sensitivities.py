"""Forward sensitivities: validation, exact starts, the complex-step residual, whole runs
against central differences of whole runs (both solvers), the Solution's API."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from helpers import random_state

import artery_dae as ad
import artery_dae.solvers.trapezoid as trapezoid
from artery_dae.problem import build_problem
from artery_dae.solvers.sensitivity import SensitivitySystem, check_sensitivities

PHYSICS = ad.PhysicalParameters(c=50.0, gamma=2.0)
GRID = ad.GridParameters(n=20)
RELAX = ad.Scenario("relaxation", dp=1.0)
FORCED = ad.Scenario("forced", eps=1.0, St=2.5, dp=0.5)
IDA = ad.IDAOptions(rtol=1e-6, atol=1e-8)
IDA_FD = ad.IDAOptions(rtol=1e-10, atol=1e-12)
TRAP = ad.TrapezoidOptions(dt=2e-3)


#: The Windkessel outflow with a prescribed inflow (the start carries Q_in through R1 + R2)
#: and with the paper's pressure inflow (the start's P_c = p(L) - R1 Q depends on R1).
FLOW_WK = ad.Scenario(inflow="flow", q_in=0.5, outflow="windkessel", r1=0.5, r2=4.0,
                      compliance=0.2, p_out=10.0)
PRESSURE_WK = ad.Scenario(outflow="windkessel", r1=0.5, r2=4.0, compliance=0.2)


def _vary(name, value, physics=PHYSICS, scenario=RELAX):
    if hasattr(physics, name):
        return physics.replace(**{name: value}), scenario
    return physics, dataclasses.replace(scenario, **{name: value})


@pytest.mark.parametrize(("names", "match"), [
    ("c", "is a string"),
    (("c", "Re"), "'Re' is not a parameter; admissible: a tuple of names from c, c1"),
    (("c", "c"), "repeats a name"),
    (("eps",), "'eps' does not enter a relaxation run"),
    (3, "is not a sequence"),
    (("r1",), "'r1' is an option of outflow 'windkessel', which this run does not use; "
              "admissible: one of c, c1, c3, gamma, dp$"),
])
def test_check_sensitivities_refuses_bad_names(names, match):
    with pytest.raises(ValueError, match=match):
        check_sensitivities(names, PHYSICS, RELAX)


def test_sensitivity_names_come_from_the_declarations():
    # The wall law's, the scenario's and the end conditions' fields declared sensitivity=True,
    # and nothing else: one list for simulate, --sensitivities and fit --params.
    from artery_dae.fitting import FIT_PARAMETERS
    from artery_dae.scenarios import sensitivity_parameters
    from artery_dae.solvers.sensitivity import SENSITIVITY_PARAMETERS

    declared = sensitivity_parameters()
    assert SENSITIVITY_PARAMETERS == FIT_PARAMETERS == tuple(declared)
    assert {"c", "c1", "c3", "gamma", "beta", "dp", "eps", "St", "r1", "r2", "compliance",
            "r_out", "q_in"} == set(declared)
    assert all(p.sensitivity for p in declared.values())
    assert check_sensitivities(("r2", "compliance", "q_in"), PHYSICS, FLOW_WK) == (
        "r2", "compliance", "q_in")
    # dp does not enter a start that carries a prescribed inflow.
    with pytest.raises(ValueError, match="sensitivities: 'dp' does not enter a run with "
                       "inflow 'flow'.*admissible: one of c, c1, c3, gamma, q_in, r1, r2, "
                       "compliance$"):
        check_sensitivities(("dp",), PHYSICS, FLOW_WK)


def test_gamma_sensitivity_is_refused_at_gamma_zero_before_anything_is_computed():
    run = ad.Run(ad.PhysicalParameters(gamma=0.0), GRID, RELAX, t_end=0.1)
    with pytest.raises(ValueError, match="'gamma' at gamma = 0 is refused"):
        run.solve(sensitivities=("c", "gamma"))
    assert check_sensitivities(None, PHYSICS, RELAX) == ()
    assert check_sensitivities(["St", "eps"], PHYSICS, FORCED) == ("St", "eps")


@pytest.mark.parametrize(("name", "scenario"), [
    ("c", RELAX), ("c3", RELAX), ("gamma", RELAX), ("dp", RELAX), ("St", FORCED),
    ("r1", FLOW_WK), ("r2", FLOW_WK), ("q_in", FLOW_WK), ("c", FLOW_WK), ("r1", PRESSURE_WK),
])
def test_initial_sensitivities_match_differences_of_build_problem(name, scenario):
    problem = build_problem(PHYSICS, GRID, scenario)
    system = SensitivitySystem(problem, (name,))
    value = system.values[0]
    h = 1e-3 * max(abs(value), 1.0)
    up = build_problem(*_vary(name, value + h, scenario=scenario)[:1], GRID,
                       _vary(name, value + h, scenario=scenario)[1])
    down = build_problem(*_vary(name, value - h, scenario=scenario)[:1], GRID,
                         _vary(name, value - h, scenario=scenario)[1])
    for got, fd in ((system.S0[0], (up.y0 - down.y0) / (2 * h)),
                    (system.SP0[0], (up.yp0 - down.yp0) / (2 * h))):
        scale = max(np.abs(fd).max(), np.abs(got).max())
        # The differences' own error: O(h^2) and the Newton tolerances over h.
        assert np.abs(got - fd).max() <= 1e-5 * scale + 1e-9
    assert np.abs(system.S0[0]).max() + np.abs(system.SP0[0]).max() > 0 or name == "St"


@pytest.mark.parametrize("layout", ["staggered", "paper"])
@pytest.mark.parametrize("scenario", [RELAX, FORCED, ad.Scenario(
    "forced", eps=0.5, St=1.5, end="left", outflow="resistance", r_out=5.0)])
def test_complex_step_residual_is_the_analytic_directional_derivative(layout, scenario):
    problem = build_problem(PHYSICS, ad.GridParameters(n=12, layout=layout), scenario)
    model = problem.model
    names = ("c", "c1", "c3", "gamma", "dp") + (("eps", "St") if scenario.kind == "forced"
                                                 else ())
    system = SensitivitySystem(problem, names)
    rng = np.random.default_rng(5)
    y, yp = random_state(model, rng)
    y[model.layout.end_slots[1]] = 10.2  # the resistance outflow's end pressure, if owned
    J_y, J_yp = model.jacobian_values(0.3, y, yp)
    for i, name in enumerate(names):
        s, sp = rng.standard_normal(model.size), rng.standard_normal(model.size)
        expected = np.bincount(model.rows, J_y * s[model.cols] + J_yp * sp[model.cols],
                               minlength=model.size)
        if name != "dp":
            expected += model.parameter_derivative(0.3, y, yp, name)
        got = system.residual(0.3, y, yp, s, sp, i)
        assert np.abs(got - expected).max() <= 1e-11 * np.abs(expected).max(), name
    # All parameters at once: one batched evaluation in the staggered layout, whose
    # residual slices the first axis only; the paper's reshapes y and loops instead.
    assert system.batched == (layout == "staggered")
    S = rng.standard_normal((system.p, model.size))
    SP = rng.standard_normal((system.p, model.size))
    together = system.residuals(0.3, y, yp, S, SP)
    for i in range(system.p):
        alone = system.residual(0.3, y, yp, S[i], SP[i], i)
        assert np.abs(together[i] - alone).max() <= 1e-12 * np.abs(alone).max()


def _fd_error(sol, name, method, options, scenario=RELAX, t_end=0.5, rel=1e-3):
    value = {"dp": scenario.dp, "eps": scenario.eps, "St": scenario.St}.get(
        name, getattr(PHYSICS, name, None))
    h = rel * value
    runs = [ad.simulate(*_vary(name, v, scenario=scenario)[:1], GRID,
                        _vary(name, v, scenario=scenario)[1], t_end=t_end, method=method,
                        options=options, dt_out=0.01) for v in (value + h, value - h)]
    fd = (runs[0].R_mid - runs[1].R_mid) / (2 * h)
    got = sol.sensitivity(name, "R_mid")
    return np.abs(got - fd).max() / np.abs(fd).max()


@pytest.mark.parametrize("method", ["ida", "trapezoid"])
def test_whole_run_sensitivities_match_central_differences(method):
    options = IDA if method == "ida" else TRAP
    sol = ad.simulate(PHYSICS, GRID, RELAX, t_end=0.5, method=method, options=options,
                      dt_out=0.01, sensitivities=("c", "gamma", "dp"))
    plain = ad.simulate(PHYSICS, GRID, RELAX, t_end=0.5, method=method, options=options,
                        dt_out=0.01)
    # The state is that of the plain run: IDA to its tolerance (with other steps), the
    # trapezoid to its Newton tolerance (rtol 1e-10: the sensitivities may refresh the
    # factorisation the state's iteration reuses).
    assert np.abs(sol.R_mid - plain.R_mid).max() <= (1e-5 if method == "ida" else 1e-9)
    for name in ("c", "gamma", "dp"):
        # IDA at rtol 1e-6 against differences of runs at rtol 1e-10; the trapezoid's
        # sensitivities are those of its own discrete map (its differences: same dt).
        err = _fd_error(sol, name, method, IDA_FD if method == "ida" else TRAP)
        assert err < (1e-3 if method == "ida" else 1e-4), (name, err)


@pytest.mark.parametrize(("scenario", "names"), [
    (FLOW_WK, ("r1", "r2", "compliance", "q_in")),
    (PRESSURE_WK, ("r1", "r2", "compliance")),
    # The forcing of a prescribed inflow (before: refused with a TypeError, no forced side).
    (dataclasses.replace(FLOW_WK, kind="forced", eps=0.2, St=1.5, end="left"), ("eps", "St")),
])
def test_end_condition_sensitivities_match_differences_of_whole_runs(scenario, names, tmp_path):
    sol = ad.simulate(PHYSICS, GRID, scenario, t_end=0.5, options=IDA, dt_out=0.01,
                      sensitivities=names)
    tight = ad.simulate(PHYSICS, GRID, scenario, t_end=0.5, dt_out=0.01, sensitivities=names,
                        options=ad.IDAOptions(rtol=1e-9, atol=1e-11))
    for name in names:
        value = getattr(scenario, name)
        h = 1e-3 * value
        runs = [ad.simulate(PHYSICS, GRID, dataclasses.replace(scenario, **{name: v}),
                            t_end=0.5, options=IDA_FD, dt_out=0.01) for v in (value + h,
                                                                               value - h)]
        for field in ("R_mid", "p_mid"):
            fd = (getattr(runs[0], field) - getattr(runs[1], field)) / (2 * h)
            got, ref = sol.sensitivity(name, field), tight.sensitivity(name, field)
            # Measured: at most 2.3e-4 against the differences (r2 with the pressure inflow,
            # whose sensitivity is 3e-6: the differences' noise), 1.2e-4 against the tight run.
            assert np.abs(got - fd).max() <= 1e-3 * np.abs(fd).max(), (name, field)
            assert np.abs(got - ref).max() <= 1e-3 * np.abs(ref).max(), (name, field)
    # The end pressure p(L) is the Windkessel's own unknown: its sensitivity is that of p(L).
    assert np.abs(sol.sensitivity(names[0], "p")[:, -1]).max() > 0
    again = ad.Solution.load(sol.save(tmp_path / "s"))
    assert again == sol and tuple(again.sensitivities) == names


def test_forced_run_sensitivities_to_the_forcing_match_differences():
    sol = ad.simulate(PHYSICS, GRID, FORCED, t_end=0.5, options=IDA, dt_out=0.01,
                      sensitivities=("eps", "St"))
    for name in ("eps", "St"):
        assert _fd_error(sol, name, "ida", IDA_FD, FORCED) < 1e-3
    # The end pressure's own sensitivity: d/deps of eps sin(2 pi St t) at the forced end.
    t = sol.t
    np.testing.assert_allclose(sol.sensitivity("eps", "p")[:, -1], np.sin(2 * np.pi * 2.5 * t),
                               atol=1e-12)


def test_elastic_wall_sensitivities_with_the_sparse_solver():
    physics = ad.PhysicalParameters(gamma=0.0)
    band = ad.simulate(physics, GRID, RELAX, t_end=0.3, options=IDA, dt_out=0.01,
                       sensitivities=("c",))
    sparse = ad.simulate(physics, GRID, RELAX, t_end=0.3, dt_out=0.01, sensitivities=("c",),
                         options=dataclasses.replace(IDA, linear_solver="sparse"))
    s_band, s_sparse = band.sensitivity("c", "R_mid"), sparse.sensitivity("c", "R_mid")
    assert np.abs(s_band - s_sparse).max() <= 1e-4 * np.abs(s_band).max()
    with pytest.raises(ValueError, match="jacobian = 'finite-difference' with sensitivities"):
        ad.simulate(physics, GRID, RELAX, t_end=0.3, sensitivities=("c",),
                    options=dataclasses.replace(IDA, jacobian="finite-difference"))


def test_solution_sensitivity_api_and_save_load(tmp_path):
    sol = ad.simulate(PHYSICS, GRID, RELAX, t_end=0.2, options=IDA, dt_out=0.02,
                      sensitivities=("c", "dp"))
    assert sol.sensitivity("c", "R_mid").shape == sol.R_mid.shape
    assert sol.sensitivity("dp", "p_mid").shape == sol.p_mid.shape
    for field in ("u", "R", "S", "p"):
        assert sol.sensitivity("c", field).shape == sol[field].shape
    assert sol.sensitivity("c", "u_midpoints").shape == sol.u_midpoints.shape
    # The clamp does not move; dp changes the start, whose left pressure was p_ref + dp.
    assert not sol.sensitivity("dp", "R")[:, [0, -1]].any()
    assert np.abs(sol.sensitivity("dp", "R_mid")[0]) > 0
    again = ad.Solution.load(sol.save(tmp_path / "s"))
    assert again == sol and again.sensitivities.keys() == {"c", "dp"}
    with pytest.raises(ValueError, match="param = 'gamma' is not among"):
        sol.sensitivity("gamma", "R_mid")
    with pytest.raises(ValueError, match="quantity = 'Q' is not known"):
        sol.sensitivity("c", "Q")
    plain = ad.simulate(PHYSICS, GRID, RELAX, t_end=0.2, options=IDA, dt_out=0.02)
    assert plain.sensitivities is None and plain != sol
    with pytest.raises(ValueError, match="this solution has no sensitivities"):
        plain.sensitivity("c", "R_mid")


@pytest.mark.parametrize("layout", ["staggered", "paper"])
def test_state_residual_is_the_real_part_of_the_complex_step(layout):
    # IDA's augmented residual takes F(t, y, y') from the complex evaluation of (S): equal
    # to the real residual to a small fraction of the round-off of each row's terms.
    problem = build_problem(PHYSICS, ad.GridParameters(n=12, layout=layout), FORCED)
    model = problem.model
    system = SensitivitySystem(problem, ("c", "gamma", "eps"))
    rng = np.random.default_rng(7)
    y, yp = random_state(model, rng)
    S = rng.standard_normal((system.p, model.size))
    SP = rng.standard_normal((system.p, model.size))
    want = model.residual(0.3, y, yp, np.empty(model.size))
    got = np.full(model.size, np.nan)
    sens = system.residuals(0.3, y, yp, S, SP, state_out=got)
    assert np.array_equal(sens, system.residuals(0.3, y, yp, S, SP))  # unchanged
    J_y, J_yp = model.jacobian_values(0.3, y, yp)
    terms = np.bincount(model.rows, np.abs(J_y * y[model.cols]) + np.abs(J_yp * yp[model.cols]),
                        minlength=model.size)
    assert np.all(np.abs(got - want) <= 4.0 * np.finfo(float).eps * terms)


def test_sensitivity_error_control_off_keeps_the_plain_steps():
    plain = ad.simulate(PHYSICS, GRID, RELAX, t_end=0.5, options=IDA)
    on = ad.simulate(PHYSICS, GRID, RELAX, t_end=0.5, options=IDA, sensitivities=("c",))
    off = ad.simulate(PHYSICS, GRID, RELAX, t_end=0.5, sensitivities=("c",),
                      options=dataclasses.replace(IDA, sensitivity_error_control=False))
    assert on.stats["steps"] > 1.2 * plain.stats["steps"]
    assert off.stats["steps"] <= 1.05 * plain.stats["steps"]
    s_on, s_off = on.sensitivity("c", "R_mid"), off.sensitivity("c", "R_mid")
    assert np.abs(s_on - s_off).max() <= 0.05 * np.abs(s_on).max()
    with pytest.raises(ValueError, match="sensitivity_error_control"):
        ad.IDAOptions(sensitivity_error_control=1)


def test_trapezoid_sensitivities_with_a_refreshed_factorisation_agree(monkeypatch):
    default = ad.simulate(PHYSICS, GRID, RELAX, t_end=0.2, method="trapezoid", options=TRAP,
                          dt_out=0.02, sensitivities=("c", "dp"))
    # Every slow contraction (any, at rate 0) refreshes the factorisation: the state's
    # Newton and the sensitivities' linear iteration then run on fresh matrices.
    monkeypatch.setattr(trapezoid, "SLOW_RATE", 0.0)
    fresh = ad.simulate(PHYSICS, GRID, RELAX, t_end=0.2, method="trapezoid", options=TRAP,
                        dt_out=0.02, sensitivities=("c", "dp"))
    assert fresh.stats["jacobian_evals"] > 10 * default.stats["jacobian_evals"]
    for name in ("c", "dp"):
        a, b = default.sensitivity(name, "R_mid"), fresh.sensitivity(name, "R_mid")
        assert np.abs(a - b).max() <= 1e-5 * np.abs(a).max()


@pytest.mark.parametrize(("layout", "physics", "names", "diagonal"), [
    ("staggered", PHYSICS, ("c", "gamma"), True),
    ("paper", PHYSICS, ("c", "gamma"), True),
    # gamma = 0: S is algebraic too, coupled to its neighbours through (X): F_aa is banded.
    ("staggered", ad.PhysicalParameters(gamma=0.0), ("c",), False),
])
def test_projection_makes_the_algebraic_rows_of_s_hold(layout, physics, names, diagonal):
    problem = build_problem(physics, ad.GridParameters(n=12, layout=layout), RELAX)
    model = problem.model
    system = SensitivitySystem(problem, names)
    rng = np.random.default_rng(3)
    y, yp = random_state(model, rng)
    S = rng.standard_normal((system.p, model.size))
    SP = rng.standard_normal((system.p, model.size))
    before = S.copy()
    a = model.algebraic_idx
    assert (system.algebraic_diagonal is not None) == diagonal
    scale = np.abs(system.residuals(0.3, y, yp, S, SP)[:, a]).max()
    system.project_algebraic(0.3, y, yp, S, SP)
    after = system.residuals(0.3, y, yp, S, SP)[:, a]
    assert np.abs(after).max() <= 1e-10 * scale
    np.testing.assert_array_equal(S[:, model.differential], before[:, model.differential])


def test_ida_sensitivities_of_p_are_as_accurate_as_those_of_r():
    # Before the algebraic sensitivities were projected at the outputs, IDA's interpolant
    # of them (out of its error and Newton tests) put d p(1, t)/d gamma 9 % and
    # d p(1, t)/dc 0.25 % from a tight run here (1e-4 and 1e-5 after; R's 4e-5 and 3e-6).
    def run(options):
        return ad.simulate(PHYSICS, ad.GridParameters(n=24), RELAX, t_end=1.0,
                           options=options, dt_out=0.01, sensitivities=("c", "gamma"))

    sol, ref = run(IDA), run(ad.IDAOptions(rtol=1e-8, atol=1e-10, max_order=4))
    for name in ("c", "gamma"):
        errors = {}
        for field in ("R_mid", "p_mid"):
            s_ref = ref.sensitivity(name, field)
            errors[field] = np.abs(sol.sensitivity(name, field) - s_ref).max() / np.abs(
                s_ref).max()
        assert errors["p_mid"] <= 5 * max(errors["R_mid"], 1e-5), (name, errors)


def test_a_larger_sensitivity_atol_factor_buys_steps_with_sensitivity_accuracy_only():
    def run(factor, names=("c", "gamma")):
        return ad.simulate(PHYSICS, GRID, RELAX, t_end=0.5, dt_out=0.01, sensitivities=names,
                           options=dataclasses.replace(IDA, sensitivity_atol_factor=factor))

    default, loose, plain = run(1.0), run(100.0), run(1.0, ())
    assert loose.stats["steps"] < default.stats["steps"]
    # The state keeps its own tolerances: as close to the plain run as the default is.
    assert np.abs(loose.R_mid - plain.R_mid).max() <= 1e-5
    for name in ("c", "gamma"):
        s, s_default = loose.sensitivity(name, "R_mid"), default.sensitivity(name, "R_mid")
        err = np.abs(s - s_default).max() / np.abs(s_default).max()
        assert 0.0 < err < 1e-2, (name, err)
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="sensitivity_atol_factor"):
            ad.IDAOptions(sensitivity_atol_factor=bad)
