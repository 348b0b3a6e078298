"""The fourth-order staggered layout (issue 23): stencils, closures, Jacobian, refusals."""

import numpy as np
import pytest
from helpers import assert_jacobians_match, make_model, random_state

from artery_dae.ends import EndPressures, Ends, ResistanceOutflow
from artery_dae.ends_flow import PrescribedFlow
from artery_dae.ends_windkessel import Windkessel
from artery_dae.grid_modes import finite_modes, static_state
from artery_dae.layouts import LAYOUTS
from artery_dae.layouts import make_model as build
from artery_dae.layouts.staggered4 import (
    HOOP_MEAN_CLOSURE,
    Operator,
    Staggered4DAE,
    Staggered4Layout,
    closure_orders,
    operators,
    stencil_weights,
    truncation_order,
)
from artery_dae.params import GridParameters, PhysicalParameters
from artery_dae.run import build_run


def test_interior_stencils_are_the_fourth_order_ones():
    assert np.allclose(stencil_weights([-1.5, -0.5, 0.5, 1.5], 0.0, 1) * 24,
                       [1, -27, 27, -1])
    assert np.allclose(stencil_weights([-1.5, -0.5, 0.5, 1.5], 0.0, 0) * 16, [-1, 9, 9, -1])
    assert np.allclose(stencil_weights([-2, -1, 0, 1, 2], 0.0, 1) * 12, [1, -8, 0, 8, -1])
    assert np.allclose(stencil_weights([-2, -1, 0, 1, 2], 0.0, 2) * 12, [-1, 16, -30, 16, -1])
    assert truncation_order([-1.5, -0.5, 0.5, 1.5], 0.0, 1) == 4
    assert truncation_order([0, 1, 2], 0.5, 1) == 2


def test_every_closure_is_of_order_four():
    assert closure_orders() == {name: (4, 4) for name in
                                ("n2m_d", "n2m_i", "m2n_d", "m2n_i", "m2n_i_hoop", "d1", "d2")}


def test_the_variants_hoop_mean_differs_from_the_node_mean_at_nodes_1_and_n_minus_1_only():
    """HOOP_MEAN_CLOSURE's rows at nodes 1 and n - 1: the least-norm weights on midpoints
    1/2..9/2 exact for quadratics (mirrored); every other row that of "m2n_i"; order 3."""
    n = 16
    layout = operators(n, 0.1)
    assert layout["m2n_i_hoop"] is layout["m2n_i"]  # the layout's own: no separate rows
    ops = operators(n, 0.1, HOOP_MEAN_CLOSURE)
    assert ops["m2n_i_hoop"].orders[[1, n - 1]].tolist() == [3, 3]
    A, B = ops["m2n_i"].matrix().toarray(), ops["m2n_i_hoop"].matrix().toarray()
    differ = np.flatnonzero(np.abs(A - B).max(axis=1) > 0)
    assert list(differ) == [1, n - 1]
    x = np.arange(5) - 0.5
    w = B[1, :5]
    assert np.allclose([w @ x**k for k in range(3)], [1, 0, 0]) and abs(w @ x**3) > 1e-3
    V = np.array([x**k for k in range(3)])
    assert np.allclose(w, V.T @ np.linalg.solve(V @ V.T, [1.0, 0, 0]))
    assert np.allclose(B[n - 1, n - 5:], w[::-1])
    errs = []
    for m in (40, 80):
        dx = 2.0 / m
        op = operators(m, dx, HOOP_MEAN_CLOSURE)["m2n_i_hoop"]
        mids = (np.arange(m) + 0.5) * dx
        errs.append(abs(op(np.sin(3 * mids) + mids**5)[1] - (np.sin(3 * dx) + dx**5)))
    assert 2.7 < np.log2(errs[0] / errs[1]) < 3.3, errs


STIFF_CASES = [(32, 100.0, 0.0), (32, 100.0, 0.3), (32, 50.0, 0.1), (50, 1000.0, 0.0)]


def largest_growth(n: int, c: float, gamma: float) -> float:
    """The largest Re(s) of staggered4's linear modes about the static state."""
    grid = GridParameters(n=n, layout="staggered4")
    model, y = static_state(PhysicalParameters(c=c, gamma=gamma), grid)
    return finite_modes(model, y)[0].real.max()


@pytest.mark.parametrize("n, c, gamma", STIFF_CASES)
def test_the_variants_hoop_mean_removes_the_growing_modes(n, c, gamma, monkeypatch):
    monkeypatch.setattr(Staggered4DAE, "max_end_cell", None)  # the uniform grid's growth
    """On the uniform grid the layout's spectrum about the static state grows by +28 to +83
    at small gamma on stiff walls; with HOOP_MEAN_CLOSURE every finite mode decays or is
    neutral (round-off: 1e-10; docs/layouts.md, "The closures and the spectrum")."""
    monkeypatch.setattr(Staggered4Layout, "stretch", 0.0)
    assert largest_growth(n, c, gamma) > 10.0
    monkeypatch.setattr(Staggered4DAE, "hoop_mean_closure", HOOP_MEAN_CLOSURE)
    assert largest_growth(n, c, gamma) < 1e-8


@pytest.mark.parametrize("n, c, gamma", STIFF_CASES + [(100, 1000.0, 0.3), (16, 1000.0, 0.0)])
def test_the_graded_grid_has_no_growing_mode_where_the_uniform_one_grows(n, c, gamma,
                                                                        monkeypatch):
    """The layout's own grid (stretch 0.8: end cells 0.2 dx) resolves the clamped-end layers,
    and no linear mode grows (round-off: 1e-7 at n = 100, c = 1000) where the uniform grid's
    grow at +15 to +204 (docs/layouts.md, "The graded grid")."""
    monkeypatch.setattr(Staggered4DAE, "max_end_cell", None)  # the uniform grid's growth
    assert largest_growth(n, c, gamma) < 1e-6
    monkeypatch.setattr(Staggered4Layout, "stretch", 0.0)
    assert largest_growth(n, c, gamma) > 1.0


@pytest.mark.parametrize("name", ["n2m_d", "n2m_i", "m2n_d", "m2n_i", "d1", "d2"])
def test_operators_converge_at_order_four_up_to_the_ends(name):
    # f = sin(3x) + x^5 on [0, 2]: the largest error over all rows (closures included).
    def f(x, k):
        return [np.sin(3 * x) + x**5, 3 * np.cos(3 * x) + 5 * x**4,
                -9 * np.sin(3 * x) + 20 * x**3][k]

    errs = []
    for n in (20, 40, 80):
        dx = 2.0 / n
        op = operators(n, dx)[name]
        nodes, mids = np.arange(n + 1) * dx, (np.arange(n) + 0.5) * dx
        src = mids if name.startswith("m2n") else nodes
        tgt = {"n2m": mids, "m2n": nodes if name == "m2n_i" else nodes[1:-1]}.get(
            name[:3], nodes[1:-1])
        k = {"d": 1, "i": 0, "1": 1, "2": 2}[name[-1]]
        errs.append(np.abs(op(f(src, 0)) - f(tgt, k)).max())
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert orders.min() > 3.7, orders


def test_operator_applies_along_the_first_axis_of_a_batch():
    op = Operator(np.arange(6) + 0.5, np.arange(7.0), 1, 4, 5, 0.1)
    f = np.random.default_rng(0).random((7, 3))
    assert np.allclose(op(f), np.stack([op(f[:, j]) for j in range(3)], axis=1))
    assert np.allclose(op.matrix() @ f, op(f))
    part = op.rows(1, 4)
    assert np.array_equal(part.W, op.W[1:4]) and part.shape == (3, 7)


def test_with_row_replaces_a_closure_and_its_mirror():
    op = Operator(np.arange(6) + 0.5, np.arange(7.0), 1, 4, 5, 0.1)
    two = op.with_row(0, [0, 1], [-1.0, 1.0])
    f = np.random.default_rng(1).random(7)
    got = two(f)
    assert np.isclose(got[0], (f[1] - f[0]) / 0.1) and np.isclose(got[-1], (f[6] - f[5]) / 0.1)
    assert np.allclose(got[1:-1], op(f)[1:-1]) and np.allclose(two.matrix() @ f, got)
    assert list(two.orders[[0, -1]]) == [2, 2] and list(op.orders[[0, -1]]) == [4, 4]
    wide = op.with_row(0, np.arange(6), stencil_weights(np.arange(6.0), 0.5, 1))
    assert wide.cols.shape[1] == 6 and wide.orders[0] == 5


#: sigma of the flow dissipation in the Jacobian tests: none, the layout's, and one large
#: enough that its terms (of the size sigma |v| / h) dominate the tolerance.
SIGMAS = [0.0, Staggered4DAE.flow_dissipation, 10.0]


@pytest.mark.parametrize("gamma", [0.0, 2.0])
@pytest.mark.parametrize("Re", [None, 1.0])
@pytest.mark.parametrize("forced", [False, True])
@pytest.mark.parametrize("sigma", SIGMAS)
def test_jacobian_matches_finite_differences(gamma, Re, forced, sigma, monkeypatch):
    monkeypatch.setattr(Staggered4DAE, "flow_dissipation", sigma)
    pressures = EndPressures(10.0, 10.0, eps=1.0, St=2.5, end="right") if forced else None
    model = make_model(n=12, pressures=pressures, layout="staggered4", c=50.0, gamma=gamma,
                       Re=Re)
    rng = np.random.default_rng(3)
    for t in (0.0, 0.13):
        y, yp = random_state(model, rng)
        assert_jacobians_match(model, t, y, yp)


def test_the_band_is_the_stencils_reach():
    model = make_model(n=16, layout="staggered4", c=50.0, gamma=2.0)
    # Node i's equations reach nodes i - 5 .. i + 5 at the closures (4 unknowns a node).
    assert 12 <= model.lband <= 24 and 12 <= model.uband <= 24
    assert make_model(n=40, layout="staggered4").lband == model.lband


def test_the_default_layout_stays_staggered():
    assert next(iter(LAYOUTS)) == "staggered"
    assert GridParameters().layout == "staggered"


END_CASES = {
    "flow-in, windkessel-out": lambda: Ends(PrescribedFlow(Q=0.3, eps=0.1, St=1.5),
                                             Windkessel(9.0, 0.5, 4.0, 0.2)),
    "pressure-in, resistance-out": lambda: Ends(EndPressures(10.0, 10.0, eps=1.0, St=2.5,
                                                             end="left").left,
                                                ResistanceOutflow(9.0, 2.0)),
}


@pytest.mark.parametrize("case", list(END_CASES))
@pytest.mark.parametrize("gamma", [0.0, 2.0])
@pytest.mark.parametrize("Re", [None, 1.0])
@pytest.mark.parametrize("sigma", SIGMAS)
def test_jacobian_with_flux_and_owned_ends_matches_finite_differences(case, gamma, Re, sigma,
                                                                      monkeypatch):
    monkeypatch.setattr(Staggered4DAE, "flow_dissipation", sigma)
    model = build(PhysicalParameters(c=50.0, gamma=gamma, Re=Re),
                  GridParameters(n=12, layout="staggered4"), END_CASES[case]())
    rng = np.random.default_rng(7)
    for t in (0.05, 0.27):
        y, yp = random_state(model, rng)
        for side in (0, 1):
            slots = model.layout.end_slots[side]
            y[slots] = 10.0 + 0.3 * rng.standard_normal(slots.size)
        assert_jacobians_match(model, t, y, yp)


def test_a_flux_end_holds_the_extrapolated_flow_and_its_rate():
    """The flux row is R_end^2 u_end - Q with u_end the fourth-order extrapolation of the
    midpoint velocities; the end pressure's row is its time derivative with each v_j' taken
    from (M), so it does not depend on the velocities' rates, and it is algebraic."""
    model = build(PhysicalParameters(c=50.0, gamma=2.0), GridParameters(n=12, layout="staggered4"),
                  END_CASES["flow-in, windkessel-out"]())
    cond = model.ends.left
    y, yp = random_state(model, np.random.default_rng(2))
    t = 0.1
    F = model.residual(t, y, yp)
    points, w = model.layout.end_velocity_weights(0)
    u = model.layout.index("u", points)
    assert np.isclose(F[u[0]], w @ y[u] - cond.value(t), rtol=1e-13)
    p0 = model.end_pressure_slot(0)
    yp2 = yp.copy()
    yp2[model.layout.indices("u")] += 0.37
    assert np.isclose(model.residual(t, y, yp2)[p0], F[p0], rtol=1e-13)
    assert not model.differential[p0] and not model.differential[u[0]]


def test_the_tube_law_is_refused():
    from artery_dae.layouts import model_class

    with pytest.raises(ValueError):
        model_class("staggered4", "tube")


def test_too_few_cells_are_refused():
    with pytest.raises(ValueError, match="n = 6"):
        build(PhysicalParameters(), GridParameters(n=6, layout="staggered4"),
              EndPressures(10.0, 10.0))


@pytest.mark.parametrize("c", [50.0, 300.0, 1000.0])
def test_end_cells_coarser_than_the_layer_allows_are_refused(c):
    """The message's smallest n is taken and the even n below it refused."""
    with pytest.raises(ValueError, match="admissible: even n >= ") as err:
        build(PhysicalParameters(c=c), GridParameters(n=8, layout="staggered4"),
              EndPressures(10.0, 10.0))
    assert "n = 8" in str(err.value) and "clamped-end layer" in str(err.value)
    n_min = int(str(err.value).split("even n >= ")[1].split(",")[0])
    build(PhysicalParameters(c=c), GridParameters(n=n_min, layout="staggered4"),
          EndPressures(10.0, 10.0))
    if n_min - 2 > 8:
        with pytest.raises(ValueError, match=f"n = {n_min - 2} "):
            build(PhysicalParameters(c=c), GridParameters(n=n_min - 2, layout="staggered4"),
                  EndPressures(10.0, 10.0))


def test_the_refused_grid_grows_and_the_first_taken_one_does_not(monkeypatch):
    """c = 1000: n = 20 (end cell 3.3 layer widths) grows about the static state (measured
    +8.0), n = 32 (1.97), the first the layout takes, does not."""
    with pytest.raises(ValueError, match="even n >= 32"):
        largest_growth(20, 1000.0, 0.0)
    assert largest_growth(32, 1000.0, 0.0) < 1e-6
    monkeypatch.setattr(Staggered4DAE, "max_end_cell", None)
    assert largest_growth(20, 1000.0, 0.0) > 1.0


def test_static_membrane_converges_at_order_four():
    """The discrete static membrane's R(1) against the continuous BVP (c = 5, whose clamped-end
    layers are resolved from n = 64): observed order above 3.5 between n = 64 and 128."""
    from artery_dae.problem import steady_state
    from artery_dae.reference import static_membrane

    ph = PhysicalParameters(c=5.0)
    exact = static_membrane(ph, tol=1e-10).sol(1.0)[0]
    err = []
    for n in (64, 128):
        model, y = steady_state(ph.replace(Re=1.0), GridParameters(n=n, layout="staggered4"),
                                EndPressures(ph.p_ref, ph.p_ref))
        err.append(abs(model.fields(0.0, y)["R"][n // 2] - exact))
    assert np.log2(err[0] / err[1]) > 3.5, err


def relaxation_orders(grids=(50, 100, 200), finest=800) -> np.ndarray:
    """Observed orders of R(1, t), max over the outputs (every 0.01) in t in [0, 2], of the
    relaxation (c = 50, gamma = 2) between neighbouring ``grids`` against n = ``finest``
    (IDA rtol 1e-10, atol 1e-12: the time error, about 1e-11, does not show)."""
    from artery_dae import RunSpec

    R = {n: np.asarray(build_run(RunSpec(n=n, layout="staggered4", c=50.0, gamma=2.0,
                                         t_end=2.0, dt_out=0.01, rtol=1e-10,
                                         atol=1e-12)).solve().R_mid)
         for n in (*grids, finest)}
    err = np.array([np.abs(R[n] - R[finest]).max() for n in grids])
    return np.log2(err[:-1] / err[1:])


@pytest.mark.slow
def test_relaxation_run_converges_at_order_four():
    """Issue 23: the observed order of R(1, t) between n = 50 and 100 and between 100 and
    200 (against n = 800) lies in 3.8..4.2 (measured 4.08, 3.99; on the uniform grid,
    stretch 0, 2.82, 3.74: the closures span the clamped-end layers; docs/layouts.md,
    "Convergence")."""
    orders = relaxation_orders()
    assert np.all((3.8 <= orders) & (orders <= 4.2)), orders


@pytest.mark.parametrize("name", ["c", "gamma", "eps"])
def test_parameter_derivative_batches_the_complex_residual(name):
    """dF/dtheta (the sensitivities' complex step on the layout's residual) against central
    differences of the residual in the parameter."""
    pressures = EndPressures(10.0, 10.0, eps=1.0, St=2.5, end="right")
    model = make_model(n=12, pressures=pressures, layout="staggered4", c=50.0, gamma=2.0)
    y, yp = random_state(model, np.random.default_rng(5))
    t = 0.13
    value = model.parameters[name]
    h = 1e-6 * max(1.0, abs(value))
    with model.with_parameters(**{name: value + h}):
        up = model.residual(t, y, yp)
    with model.with_parameters(**{name: value - h}):
        dn = model.residual(t, y, yp)
    fd = (up - dn) / (2 * h)
    got = model.parameter_derivative(t, y, yp, name)
    assert np.abs(got - fd).max() <= 1e-6 * max(1.0, np.abs(fd).max())
    assert np.abs(fd).max() > 0.0


def test_chain_sums_the_products_of_outer_and_inner_stencils():
    """Chain.values at its triples, summed into a matrix, is sum_k O[r, k] g[m(r, k), l]
    (dense loops), with sources that are not unknowns (-1) dropped."""
    from artery_dae.layouts.stencil_chain import Chain

    rng = np.random.default_rng(4)
    rows, points, sources, KO, KI = 5, 7, 9, 3, 4
    oc = rng.integers(0, points, (rows, KO))
    ic = np.stack([rng.choice(sources, KI, replace=False) for _ in range(points)])
    om, im = rng.random((rows, KO)) > 0.2, rng.random((points, KI)) > 0.2
    slots = np.arange(sources)
    slots[3] = -1
    ch = Chain(oc, om, ic, im, np.arange(rows), slots)
    h, g = rng.standard_normal((rows, KO)), rng.standard_normal((points, KI))
    got = np.zeros((rows, sources))
    np.add.at(got, (ch.rows, ch.cols), ch.values(h, g))
    want = np.zeros((rows, sources))
    for r in range(rows):
        for k in range(KO):
            for ll in range(KI):
                if om[r, k] and im[oc[r, k], ll] and slots[ic[oc[r, k], ll]] >= 0:
                    want[r, ic[oc[r, k], ll]] += h[r, k] * g[oc[r, k], ll]
    assert np.allclose(got, want) and np.abs(want).max() > 0
    # Without an inner stencil: J[r, m] = O[r, k] g[m].
    flat = Chain(oc, om, None, None, np.arange(rows), np.arange(points))
    got = np.zeros((rows, points))
    np.add.at(got, (flat.rows, flat.cols), flat.values(h, g[:, 0]))
    want = np.zeros((rows, points))
    for r in range(rows):
        for k in range(KO):
            want[r, oc[r, k]] += om[r, k] * h[r, k] * g[oc[r, k], 0]
    assert np.allclose(got, want)


def test_aligned_puts_the_weights_on_the_first_operators_points():
    from artery_dae.layouts.stencil_chain import aligned, structure

    ops = operators(12, 0.1)
    cols, (wd, wi) = aligned(ops["n2m_d"], ops["n2m_i"])
    nodes = np.arange(13.0)
    for r in (0, 1, 6, 11):
        assert np.allclose(wi[r] @ np.sin(nodes[cols[r]]), ops["n2m_i"](np.sin(nodes))[r])
    assert structure(wd, wi).sum() == ops["n2m_d"].used.sum()
    with pytest.raises(ValueError, match="not nested"):
        aligned(ops["n2m_i"], ops["n2m_d"])


def test_the_start_of_an_owned_end_extrapolates_the_pressure_to_order_four():
    """embed's end pressure: exact for a cubic p(x) in staggered4, for a linear one in
    staggered (the neighbouring node's pressure, the base class's, is off by O(dx) and
    made a Windkessel run first order)."""
    four = build(PhysicalParameters(c=50.0), GridParameters(n=12, layout="staggered4"),
                 END_CASES["flow-in, windkessel-out"]())
    two = build(PhysicalParameters(c=50.0), GridParameters(n=12), END_CASES[
        "flow-in, windkessel-out"]())
    x = np.arange(1, 12) / 12.0
    x4 = four.layout.x[1:-1] / four.layout.L  # the graded grid's inner nodes

    def p(x):
        return 10.0 + x - 2.0 * x**2 + 0.5 * x**3

    for side, x_end in ((0, 0.0), (1, 1.0)):
        assert np.isclose(four.end_pressure_guess(p(x4), side), p(x_end), rtol=1e-13)
        # staggered: 2 p_1 - p_2, exact for a linear p, O(dx^2) for the cubic.
        assert np.isclose(two.end_pressure_guess(10.0 + 3.0 * x, side),
                          10.0 + 3.0 * x_end, rtol=1e-13)
        # Its error falls 4 times when dx halves (the weights do not depend on dx).
        fine = np.arange(1, 24) / 24.0
        errs = [abs(two.end_pressure_guess(p(xs), side) - p(x_end)) for xs in (x, fine)]
        assert errs[0] / errs[1] == pytest.approx(4.0, rel=0.15)


def test_the_interior_study_variant_is_of_order_six_inside_and_four_at_the_ends():
    """validation/staggered4_interior.py's operators: what its table rests on."""
    from validation.staggered4_interior import sixth_order_interior

    layout_ops = operators(16, 1.0)
    for name, op in sixth_order_interior(16, 1.0).items():
        o = op.orders
        assert set(o[3:-3]) == {6}, name
        assert o.min() == 4 and set(layout_ops[name].orders) == {4}, name
        # one closure row more at each end than the layout's (two at the node means)
        ends = 3 if name.startswith("m2n_i") else 2
        assert list(o[:ends]) == [4] * ends and list(o[-ends:]) == [4] * ends, name
        assert o[ends] == 6 and o[-ends - 1] == 6, name


def test_the_hoop_row_studys_least_norm_mean_is_exact_for_cubics_and_shortest():
    """validation/hoop_row.py's row at node 1: exact for cubics on the graded grid, and of
    smaller norm than the layout's own order-4 mean there (4 points, padded)."""
    from validation.hoop_row import least_norm_row

    lay = Staggered4Layout(16, 2.0)
    x = lay.nodes_in_dx
    cols, w = least_norm_row(x)
    d = 0.5 * (x[1:] + x[:-1])[cols] - x[1]
    assert [w @ d**q for q in range(4)] == pytest.approx([1.0, 0.0, 0.0, 0.0], abs=1e-12)
    assert abs(w @ d**4) > 1e-3  # not exact for quartics: order 4
    own = operators(16, 1.0, None, x)["m2n_i"]
    assert list(own.cols[1][own.used[1]]) == [0, 1, 2, 3]
    node_mean_row = own.W[1][own.used[1]]
    assert np.linalg.norm(w) < np.linalg.norm(node_mean_row)



@pytest.mark.parametrize("c", [50.0, 1000.0])
def test_the_map_studys_end_cell_screen_takes_the_grids_the_layout_takes(c):
    """validation.grid_maps.within_limit on the layout's own map (a = stretch, b = 0)
    agrees with the layout's end-cell refusal on every even n from 8 to 40 (at c = 50 the
    limit refuses n = 8 only, at c = 1000 every n below 32)."""
    from validation.grid_maps import within_limit

    taken = []
    for n in range(8, 42, 2):
        try:
            build(PhysicalParameters(c=c), GridParameters(n=n, layout="staggered4"),
                  EndPressures(10.0, 10.0))
            taken.append(True)
        except ValueError as err:
            assert "clamped-end layer" in str(err), err
            taken.append(False)
    screened = [within_limit(Staggered4Layout.stretch, 0.0, c, n)
                for n in range(8, 42, 2)]
    assert screened == taken
    assert not all(taken) and any(taken)
