"""The targeted run picks the layout (artery_dae.targeted, issue 23): the choice between
layouts on injected pilot measurements (a synthetic error model and an injected clock:
nothing here depends on the machine's speed), the cost model, the fallback when a layout
refuses the case, and one real small run of each kind."""

from __future__ import annotations

import itertools
import math
from types import SimpleNamespace

import numpy as np
import pytest

from artery_dae import PhysicalParameters, RunSpec, cli
from artery_dae.grid_modes import GROWING, growing_grid_modes
from artery_dae.layouts.staggered4 import Staggered4DAE, Staggered4Layout
from artery_dae.run import build_run, solve_run, solve_to
from artery_dae.targeted import (
    TARGET_LAYOUTS,
    candidate_layouts,
    check_layouts,
    choose_layout_and_solve,
    fit_step_cost,
    next_trial_cpu,
    pilot_rtol,
    predicted_cpu,
    run_start,
    unstable_layout,
)

#: A synthetic layout: R = 1 + A n^-order sin(pi x)(1 + t) + tau_coef rtol cos(x) t, steps
#: independent of n, CPU per step b + a n.
LAYOUT_MODELS = {
    "staggered": {"A": 1.0, "order": 2.0, "b": 1e-4, "a": 1e-7},
    "staggered4": {"A": 30.0, "order": 4.0, "b": 3e-4, "a": 5e-7},
}
TAU_COEF = 0.02
T = np.linspace(0.0, 1.0, 6)


def steps_at(rtol: float) -> int:
    """IDA-like steps: about 1000 at rtol 1e-5, 1.3 times more per decade."""
    return int(round(1000 * 1.3 ** (-math.log10(rtol) - 5)))


class Synthetic:
    """``solve_at(layout, n, rtol)`` of the error model, advancing an injected clock by the
    model's CPU; ``refuses`` raise ValueError as a layout that cannot run the case."""

    def __init__(self, models=LAYOUT_MODELS, refuses=()):
        self.models, self.refuses, self.now, self.calls = models, refuses, 0.0, []

    def clock(self) -> float:
        return self.now

    def __call__(self, layout: str, n: int, rtol: float):
        if layout in self.refuses:
            raise ValueError(f"layout = {layout!r} does not take this case")
        m = self.models[layout]
        x = np.linspace(0.0, 1.0, n + 1)
        R = (1.0 + m["A"] * n ** -m["order"] * np.outer(1.0 + T, np.sin(np.pi * x))
             + TAU_COEF * rtol * np.outer(T, np.cos(x)))
        steps = steps_at(rtol)
        self.now += steps * (m["b"] + m["a"] * n)
        self.calls.append((layout, n, rtol))
        return SimpleNamespace(R=R, grid=SimpleNamespace(n=n), stats={"steps": steps},
                               error_estimate=None, chosen=None)

    def true_error(self, layout: str, n: int, rtol: float) -> float:
        m = self.models[layout]
        return float(np.abs(m["A"] * n ** -m["order"] * np.outer(1.0 + T, np.sin(
            np.pi * np.linspace(0.0, 1.0, n + 1))) + TAU_COEF * rtol * np.outer(
            T, np.cos(np.linspace(0.0, 1.0, n + 1)))).max())


def choose(target: float, synthetic: Synthetic | None = None, layouts=TARGET_LAYOUTS):
    synthetic = synthetic or Synthetic()
    sol = choose_layout_and_solve(synthetic, target, layouts, clock=synthetic.clock)
    return sol, synthetic


def test_a_tight_target_takes_the_fourth_order_layout_and_prunes_the_second_early():
    tight, syn = choose(1e-7)
    assert tight.chosen["layout"] == "staggered4"
    lines = {line["layout"]: line for line in tight.chosen["layouts"]}
    assert lines["staggered4"]["status"] == "chosen"
    # planned second (highest scheme order first), the second-order layout stops at the
    # pilot its cost model prices above staggered4's candidate, and the why says both
    assert [line["layout"] for line in tight.chosen["layouts"]] == ["staggered4", "staggered"]
    assert lines["staggered"]["status"] == "pruned"
    # (here at once: staggered4's candidate is one of its pilots, run already)
    assert max((c[1] for c in syn.calls if c[0] == "staggered"), default=0) < 3162
    assert "layout staggered4" in tight.chosen["why"] and "staggered pruned" in (
        tight.chosen["why"])
    # the estimate is honest against the model's true error and meets the target
    n, rtol = tight.chosen["n"], tight.chosen["rtol"]
    assert tight.error_estimate["R_max"] <= 1e-7
    assert syn.true_error("staggered4", n, rtol) <= tight.error_estimate["R_max"]
    assert tight.error_estimate["layout"] == "staggered4"
    assert syn.calls[-1] == ("staggered4", n, rtol) or ("staggered4", n, rtol) in syn.calls


def test_a_layout_dearer_per_step_is_not_chosen_where_its_order_does_not_pay():
    # a fourth-order layout 200 times dearer per step, with an error constant whose pilots
    # (to n = 256) do not meet 1e-7 (its n would be about 416): the second-order layout is
    # cheaper by the cost models
    dear = {**LAYOUT_MODELS, "staggered4": {**LAYOUT_MODELS["staggered4"], "A": 3000.0,
                                            "b": 6e-2, "a": 1e-4}}
    sol, _ = choose(1e-7, Synthetic(dear))
    assert sol.chosen["layout"] == "staggered"
    line = next(x for x in sol.chosen["layouts"] if x["layout"] == "staggered4")
    assert line["status"] in {"candidate", "pruned"}


def test_the_order_used_is_never_above_the_observed_one():
    # a "fourth-order" layout whose error is third order: the order used is the observed 3
    third = {**LAYOUT_MODELS, "staggered4": {**LAYOUT_MODELS["staggered4"], "order": 3.0}}
    sol, syn = choose(1e-7, Synthetic(third), layouts=("staggered4",))
    est = sol.error_estimate
    assert est["scheme_order"] == 4.0
    assert est["order"] == pytest.approx(3.0, abs=0.01)
    assert est["order"] <= min(est["observed_orders"][-1], 4.0)
    assert syn.true_error("staggered4", sol.chosen["n"], sol.chosen["rtol"]) <= est["R_max"]


def test_a_layout_that_refuses_the_case_is_left_out_and_errors_propagate_when_all_do():
    sol, syn = choose(1e-7, Synthetic(refuses=("staggered4",)))
    assert sol.chosen["layout"] == "staggered"
    line = next(x for x in sol.chosen["layouts"] if x["layout"] == "staggered4")
    assert line["status"] == "refused" and "does not take this case" in line["why"]
    with pytest.raises(ValueError, match="layout = 'staggered' does not take this case"):
        choose(1e-7, Synthetic(refuses=("staggered", "staggered4")))


def test_a_later_layout_is_pruned_before_a_trial_dearer_than_the_best_so_far():
    # at 1e-3 the fourth-order layout (planned first) has its best among its pilots (run
    # already, free): the other layout is not run at all
    sol, syn = choose(1e-3)
    assert sol.chosen["layout"] == "staggered4"
    line = next(x for x in sol.chosen["layouts"] if x["layout"] == "staggered")
    assert line["status"] == "pruned"
    assert not any(call[0] == "staggered" for call in syn.calls)
    # the order given does not matter: the highest scheme order is planned first
    for layouts in (("staggered", "staggered4"), ("staggered4", "staggered")):
        sol, syn = choose(1e-7, layouts=layouts)
        assert sol.chosen["layout"] == "staggered4" and syn.calls[0][0] == "staggered4"


def test_a_later_layout_stops_when_its_least_final_run_is_dearer_than_the_best():
    # at 1e-9 staggered4's grid is beyond its pilots (a budget above 0), and the
    # second-order layout's grid (about 31 600, beyond n_max) is priced from its first
    # pilots: it stops there instead of doubling its pilots to n_max
    sol, syn = choose(1e-9)
    assert sol.chosen["layout"] == "staggered4"
    line = next(x for x in sol.chosen["layouts"] if x["layout"] == "staggered")
    assert line["status"] == "pruned" and "its final run, n >= " in line["why"]
    assert max(c[1] for c in syn.calls if c[0] == "staggered") <= 128


def test_the_cost_model_is_fitted_to_the_trials():
    trials = [{"n": n, "rtol": r, "steps": s, "cpu_s": s * (2e-4 + 3e-7 * n)}
              for n, r, s in [(32, 1e-5, 900), (64, 1e-5, 950), (128, 1e-5, 1000),
                              (32, 1e-6, 2000)]]
    b, a = fit_step_cost(trials)
    assert b == pytest.approx(2e-4, rel=1e-6) and a == pytest.approx(3e-7, rel=1e-6)
    assert predicted_cpu((b, a), 1000, 100) == pytest.approx(100 * (2e-4 + 3e-4))
    assert fit_step_cost([{"n": 32, "steps": 10, "cpu_s": 1.0}]) == (0.1, 0.0)
    assert fit_step_cost([{"n": 32, "steps": 0, "cpu_s": 1.0}]) == (0.0, 0.0)
    # the next trial: the fewest steps at its rtol (or of all, at a new rtol)
    assert next_trial_cpu([], 64, 1e-5) == 0.0
    assert next_trial_cpu(trials, 256, 1e-5) == pytest.approx(900 * (2e-4 + 3e-7 * 256))
    assert next_trial_cpu(trials, 32, 1e-6) == pytest.approx(2000 * (2e-4 + 3e-7 * 32))
    assert next_trial_cpu(trials, 32, 1e-7) == pytest.approx(900 * (2e-4 + 3e-7 * 32))


def test_the_candidate_layouts_and_the_pilot_rtol():
    # the competition is opt-in: by default a run plans its own layout alone
    assert candidate_layouts("staggered") == ("staggered",)
    assert candidate_layouts("staggered", TARGET_LAYOUTS) == ("staggered", "staggered4")
    assert candidate_layouts("staggered4") == ("staggered4",)
    assert candidate_layouts("paper") == ("paper",)
    assert candidate_layouts("staggered", ["staggered"]) == ("staggered",)
    for bad in ([], "staggered", ("staggered", "staggered"), ("nope",)):
        with pytest.raises(ValueError, match="layouts = .* admissible: distinct names"):
            check_layouts(bad)
    assert pilot_rtol(2.0, 1e-9) == 1e-5
    assert [pilot_rtol(4.0, t) for t in (1e-3, 1e-5, 3e-6, 1e-6, 1e-7, 1e-9)] == [
        1e-5, 1e-5, 1e-6, 1e-6, 1e-7, 1e-7]


SPEC = RunSpec(c=100, gamma=4, t_end=0.5, dt_out=0.05)


def test_a_real_run_in_the_fourth_order_layout_is_honest():
    # the tiny case forced to staggered4: its estimate meets the target and bounds the
    # true error (Richardson of 2 n and 4 n at rtol / 100, order 4) within a factor 10
    # (measured: 4.1e-5 against 1.8e-5 at n = 64; the pilot 256 is at the time noise)
    sol = solve_to(SPEC, 1e-4, layouts=("staggered4",))
    n, rtol = sol.chosen["n"], sol.chosen["rtol"]
    assert sol.grid.layout == "staggered4" == sol.chosen["layout"]
    assert sol.error_estimate["R_max"] <= 1e-4
    a, b = (build_run(SPEC.replace(n=m * n, rtol=rtol / 100, atol=rtol / 1e4,
                                   layout="staggered4")).solve() for m in (2, 4))
    exact = (b.R[:, ::2] + (b.R[:, ::2] - a.R) / 15.0)[:, ::2]
    true = float(np.abs(sol.R - exact).max())
    assert true <= sol.error_estimate["R_max"] <= 10 * true
    assert all(t["layout"] == "staggered4" for t in sol.chosen["trials"])


def test_a_real_run_chooses_between_both_layouts_on_an_injected_clock():
    # every trial costs 1 s on this clock; the choice is named and is the returned run's
    ticks = itertools.count()
    sol = solve_to(SPEC, 1e-5, layouts=TARGET_LAYOUTS, cpu_clock=lambda: float(next(ticks)))
    lines = {line["layout"]: line["status"] for line in sol.chosen["layouts"]}
    assert set(lines) == {"staggered", "staggered4"} and "chosen" in lines.values()
    assert sol.grid.layout == sol.chosen["layout"] and sol.grid.n == sol.chosen["n"]
    assert sol.chosen["why"].startswith(f"layout {sol.chosen['layout']}:")
    assert sol.error_estimate["R_max"] <= 1e-5


def test_a_tube_law_run_falls_back_to_the_second_order_layout(tmp_path, capsys):
    code = cli.main(["run", "--wall", "tube", "--beta", "20", "--t-end", "0.3", "--dt-out", "0.05",
                     "--target-error", "1e-3", "--target-layouts", "staggered", "staggered4",
                     "--json", "--no-plots", "--out", str(tmp_path)])
    out = capsys.readouterr()
    assert code == 0, out.err
    import json
    summary = json.loads(out.out)
    assert summary["layout"] == "staggered" == summary["chosen"]["layout"]
    line = next(x for x in summary["chosen"]["layouts"] if x["layout"] == "staggered4")
    assert line["status"] in {"refused", "pruned"}


def test_an_explicit_layout_on_the_command_line_is_kept(tmp_path, capsys):
    code = cli.main(["run", "--c", "100", "--gamma", "4", "--t-end", "0.5", "--dt-out", "0.05",
                     "--layout", "staggered", "--target-error", "1e-3", "--json",
                     "--no-plots", "--out", str(tmp_path)])
    assert code == 0
    import json
    chosen = json.loads(capsys.readouterr().out)["chosen"]
    assert [line["layout"] for line in chosen["layouts"]] == ["staggered"]


def test_a_run_plans_only_its_own_layout_unless_the_competition_is_asked_for(tmp_path, capsys):
    # the default: one layout, the run's own, and no staggered4 trial
    sol = solve_to(SPEC, 1e-3)
    assert [line["layout"] for line in sol.chosen["layouts"]] == ["staggered"]
    assert {t["layout"] for t in sol.chosen["trials"]} == {"staggered"}
    import json
    code = cli.main(["run", "--c", "100", "--gamma", "4", "--t-end", "0.5", "--dt-out", "0.05",
                     "--target-error", "1e-3", "--json", "--no-plots", "--out",
                     str(tmp_path / "a")])
    assert code == 0
    assert [x["layout"] for x in json.loads(capsys.readouterr().out)["chosen"]["layouts"]] \
        == ["staggered"]
    # asked for on the command line: both are planned (staggered4 pruned or a candidate)
    code = cli.main(["run", "--c", "100", "--gamma", "4", "--t-end", "0.5", "--dt-out", "0.05",
                     "--target-error", "1e-3", "--target-layouts", "staggered", "staggered4",
                     "--json", "--no-plots", "--out", str(tmp_path / "b")])
    assert code == 0
    lines = json.loads(capsys.readouterr().out)["chosen"]["layouts"]
    assert [x["layout"] for x in lines] == ["staggered4", "staggered"]
    # --target-layouts needs --target-error, and does not go with --layout
    for extra, message in ((["--t-end", "0.5"], "without --target-error"),
                           (["--target-error", "1e-3", "--layout", "staggered"],
                            "--layout staggered with --target-layouts")):
        code = cli.main(["run", *extra, "--target-layouts", "staggered", "staggered4",
                         "--no-plots", "--out", str(tmp_path / "c")])
        assert code != 0 and message in capsys.readouterr().err
    with pytest.raises(ValueError, match="target_layouts .* without target_error"):
        solve_run(build_run(SPEC), target_layouts=TARGET_LAYOUTS)


def test_a_screened_layout_is_refused_with_the_reason_before_any_trial():
    syn = Synthetic()
    sol = choose_layout_and_solve(
        syn, 1e-7, TARGET_LAYOUTS, clock=syn.clock,
        screen=lambda layout: "it grows" if layout == "staggered4" else None)
    # without the screen this case takes staggered4 (the first test): now staggered
    assert sol.chosen["layout"] == "staggered"
    line = next(x for x in sol.chosen["layouts"] if x["layout"] == "staggered4")
    assert line == {"layout": "staggered4", "status": "refused", "why": "it grows"}
    assert not any(call[0] == "staggered4" for call in syn.calls)
    # a single layout is not screened (asked for by name); every layout screened: refused
    alone = choose_layout_and_solve(Synthetic(), 1e-7, ("staggered4",), clock=syn.clock,
                                    screen=lambda layout: "it grows")
    assert alone.chosen["layout"] == "staggered4"
    with pytest.raises(ValueError, match="every layout was left out"):
        choose_layout_and_solve(Synthetic(), 1e-7, TARGET_LAYOUTS, clock=syn.clock,
                                screen=lambda layout: "it grows")


def screen(layout: str, **fields) -> str | None:
    """unstable_layout of ``layout`` for the run of RunSpec(**fields) (n = 32)."""
    return unstable_layout(layout, run_start(build_run(RunSpec(**fields))))


def test_staggered4_is_left_out_where_its_spectrum_about_the_runs_start_grows(monkeypatch):
    # measured on n = 32, graded grid: about the viscous steady flow a relaxation run starts
    # from, staggered4 without its flow dissipation grows at gamma = 0 (+3.4 at c = 50,
    # against staggered's +0.001); with it (the layout's) it decays (-1e-5); gamma = 0.1
    # decays, and so does every mode about the static state
    assert screen("staggered4", c=50.0, gamma=0.0) is None
    with monkeypatch.context() as m:
        m.setattr(Staggered4DAE, "flow_dissipation", 0.0)
        why = screen("staggered4", c=50.0, gamma=0.0)
    assert why is not None and "growing mode" in why and "against" in why
    assert screen("staggered4", c=50.0, gamma=0.1) is None
    assert screen("staggered4", c=100.0, gamma=4.0) is None
    assert growing_grid_modes("staggered4", PhysicalParameters(c=50.0, gamma=0.0)) < GROWING
    assert screen("staggered", c=100.0, gamma=0.0) is None  # second order: not checked
    # the tube law: no start for staggered4 (its model refuses the case): not screened
    assert screen("staggered4", wall="tube", beta=20.0) is None
    # on the uniform grid (the closure studies' stretch 0) it grew at gamma = 0.1 too (+65
    # about the static state), and at c = 1000, gamma = 0.3 in a mode that is not grid-scale
    monkeypatch.setattr(Staggered4Layout, "stretch", 0.0)
    # (its end cells would be refused before the screen: Staggered4DAE.max_end_cell)
    monkeypatch.setattr(Staggered4DAE, "max_end_cell", None)
    assert screen("staggered4", c=100.0, gamma=0.1) is not None
    assert screen("staggered4", c=1000.0, gamma=0.3) is not None
    assert growing_grid_modes("staggered4", PhysicalParameters(c=1000.0, gamma=0.3)) < GROWING
    # in a real competition it is refused with the reason, and staggered runs (a case
    # whose staggered pilots are cheap: at gamma = 0 they would ring up to n = 1024)
    spec = RunSpec(c=100, gamma=0.1, t_end=0.3, dt_out=0.05)
    sol = solve_to(spec, 1e-3, layouts=TARGET_LAYOUTS)
    line = next(x for x in sol.chosen["layouts"] if x["layout"] == "staggered4")
    assert line["status"] == "refused" and "growing mode" in line["why"]
    assert sol.chosen["layout"] == "staggered"
    assert {t["layout"] for t in sol.chosen["trials"]} == {"staggered"}


class Overshooting(Synthetic):
    """staggered4 whose pilot differences 32/64, 64/128, 128/256, ... fall by 2^orders (the
    observed orders): the max-norm orders of staggered4 at c = 100
    overshoot and fall (3.05, 4.78, 2.78), and at c = 50 one order 4.47 was taken."""

    def __init__(self, orders):
        super().__init__()
        self.orders = orders

    def __call__(self, layout, n, rtol):
        sol = super().__call__(layout, n, rtol)
        if layout == "staggered4":
            # the differences D_k of pilots 32 * 2^k and 2^(k+1) fall by 2^orders[k]; the
            # error of grid 32 * 2^k is the tail sum of D_j, j >= k
            k = int(round(math.log2(n / 32)))
            logs = np.cumsum([0.0] + [self.orders[min(i, len(self.orders) - 1)]
                                      for i in range(60)])
            A = float(np.sum(1e-4 * 2.0 ** -logs[k:]))
            x = np.linspace(0.0, 1.0, n + 1)
            sol.R = (1.0 + A * np.outer(1.0 + T, np.sin(np.pi * x))
                     + TAU_COEF * rtol * np.outer(T, np.cos(x)))
        return sol


def test_a_fourth_order_layout_needs_two_consecutive_orders_in_the_window():
    # orders 4.47 (in the window 3.6..4.6) then 2.78 then 2.0: one order in the window
    # is not asymptotic for a scheme order above 2; the pilots go on and see the fall
    syn = Overshooting([4.47, 2.78, 2.0])
    sol = choose_layout_and_solve(syn, 1e-7, ("staggered4",), clock=syn.clock)
    est = sol.error_estimate
    assert est["observed_orders"][:2] == pytest.approx([4.47, 2.78], abs=0.01)
    assert len(est["observed_orders"]) >= 2
    # the order used is at most the last observed (not the 4.47 of the first three)
    assert est["order"] <= est["observed_orders"][-1] + 1e-9 < 4.0
    pilots = [t["n"] for t in sol.chosen["trials"] if t["role"].startswith("pilot")]
    assert max(pilots) >= 256
    # two orders in the window: accepted after the second (pilots 32 ... 256)
    syn = Overshooting([4.47, 4.1, 4.0])
    sol = choose_layout_and_solve(syn, 1e-7, ("staggered4",), clock=syn.clock)
    assert sol.error_estimate["asymptotic"] is True
    assert sol.error_estimate["observed_orders"] == pytest.approx([4.47, 4.1], abs=0.01)
    # a second-order layout still takes one order in its window
    syn = Synthetic()
    sol = choose_layout_and_solve(syn, 1e-4, ("staggered",), clock=syn.clock)
    assert len(sol.error_estimate["observed_orders"]) == 1


def test_the_start_growth_rate_about_the_static_state_is_the_static_spectrums():
    from artery_dae.grid_modes import finite_modes, largest_growth_rate, static_state
    from artery_dae.params import GridParameters
    from artery_dae.targeted.screen import start_growth_rate

    physics = PhysicalParameters(c=50.0, gamma=0.5)
    model, y = static_state(physics, GridParameters(n=16, layout="staggered4"))
    rate = start_growth_rate(model, y, np.zeros(model.size))
    assert rate == pytest.approx(largest_growth_rate("staggered4", physics, 16), abs=1e-9)
    # gamma = 0.5 damps every mode but the neutral s = 0 of the uniform flow (u = const:
    # docs/layouts.md, "Spectrum over gamma and c"), whose Re(s) is round-off of either sign
    # (-2.2e-16 without staggered4's flow dissipation, 0.0 with it)
    assert abs(rate) < 1e-12
    s = finite_modes(model, y, yp=np.zeros(model.size))[0]
    assert s[np.abs(s) > 1e-9].real.max() < -0.1
