"""The resolved-wavenumber measurement of ``validation/spectrum4.py`` and the layout map
of ``validation/stability.py`` (issue 23)."""

import math

import numpy as np

from artery_dae.layouts.grid_map import stretched_nodes
from validation.spectrum import dominant_wavenumber
from validation.spectrum4 import resolved_wavenumber, wave_frequencies
from validation.stability import C_FINE, build_cases, layouts_markdown


def _row(St: float, decay: float, m: int) -> dict:
    return {"St": St, "decay_rate": decay, "wavenumber": m}


def test_wave_frequencies_names_modes_by_wavenumber_and_drops_real_roots():
    rows = [_row(0.03, 244.0, 9),        # a real root with a round-off imaginary part
            _row(12.0, 4.0, 2), _row(6.0, 1.0, 1), _row(18.0, 9.0, 3),
            _row(25.0, 18.0, 4), _row(26.0, 20.0, 4),   # two modes claim m = 4
            _row(30.0, 500.0, 5)]        # overdamped: no frequency to compare
    St = wave_frequencies(rows)
    assert St.size == 4
    assert np.array_equal(St[:3], [6.0, 12.0, 18.0])
    assert math.isnan(St[3])


def test_dominant_wavenumber_is_that_of_a_sine_in_x_on_the_graded_grid():
    from scipy import fft

    x = stretched_nodes(100, 2.0, 0.8)
    for m in (1, 3, 4, 5, 10, 20, 30):
        v = np.sin(m * np.pi * x[1:-1] / 2.0) * (1.0 + 0.5j)
        assert dominant_wavenumber(v, x, 2.0) == m
    # The sine transform in the node index names m = 5 by a side band (m +- 2).
    v = np.sin(5 * np.pi * x[1:-1] / 2.0)
    assert int(np.argmax(np.abs(fft.dst(v, type=1)))) + 1 != 5
    # On the uniform grid it is the index transform (DST-I).
    u = np.linspace(0.0, 2.0, 51)
    w = np.random.default_rng(1).standard_normal(49)
    assert dominant_wavenumber(w, u, 2.0) == int(np.argmax(np.abs(fft.dst(w, type=1)))) + 1
    assert dominant_wavenumber(np.zeros(49), u, 2.0) == 0


def test_resolved_wavenumber_stops_at_the_first_mode_out_of_tolerance():
    ref = np.array([6.0, 12.0, 18.0, 24.0])
    unc = np.zeros(4)
    St = ref * (1 + np.array([0.001, -0.005, 0.02, 0.001]))
    assert resolved_wavenumber(St, ref, unc, 0.01) == (2, "")
    assert resolved_wavenumber(St, ref, unc, 0.03) == (4, "all")
    assert resolved_wavenumber(St, ref, unc, 0.001) == (1, "")


def test_resolved_wavenumber_is_a_lower_bound_where_the_reference_is_uncertain():
    ref = np.array([6.0, 12.0, 18.0])
    St = ref.copy()
    assert resolved_wavenumber(St, ref, np.array([0.0, 0.003, 0.0]), 0.01) == (1, ">=")
    assert resolved_wavenumber(St, ref, np.array([0.0, np.nan, 0.0]), 0.01) == (1, ">=")
    assert resolved_wavenumber(St, ref, np.zeros(3), 0.01) == (3, "all")
    # The grid has a mode the reference lacks: a lower bound.
    assert resolved_wavenumber(np.append(St, 24.0), ref, np.zeros(3), 0.01) == (3, ">=")
    # A mode the grid lacks (NaN) is not resolved.
    assert resolved_wavenumber(np.array([6.0, np.nan, 18.0]), ref, np.zeros(3), 0.01) == (1, "")


def test_layout_map_runs_every_c_on_every_grid():
    grids = (("staggered4", 32), ("staggered", 64))
    methods = (("IDA q<=5", "ida", 5, None),)
    c_values = (20.0, C_FINE)
    every = build_cases((0.5,), c_values, grids, methods, 1.0, max_steps=123, c_fine=None)
    assert {(k.layout, k.n, k.c) for k in every} == {(lay, n, c) for lay, n in grids
                                                    for c in c_values}
    assert all(k.max_steps == 123 for k in every)
    # The full map's default: the finer grid at C_FINE only.
    fine_only = build_cases((0.5,), c_values, grids, methods, 1.0)
    assert {k.c for k in fine_only if k.n == 64} == {C_FINE}


def test_layouts_markdown_shows_class_steps_early_stop_and_growth():
    rows = [{"name": "IDA q<=5", "layout": "staggered4", "n": 50, "c": 100.0, "gamma": g,
             "cls": cls, "steps": steps, "t_reached": t}
            for g, cls, steps, t in ((0.5, "ok", 3000, 1.0),
                                     (0.0, "failed: budget", 40000, 0.45))]
    growth = {("staggered4", 50, 100.0, 0.5): (1e-9, False),
              ("staggered4", 50, 100.0, 0.0): (80.3, True)}
    table = layouts_markdown(rows, growth, (0.5, 0.0))
    line = table.splitlines()[2]
    assert line.startswith("| staggered4 | 50 | 100 | ok 3.0k |")
    assert "fail:budget 40.0k (t = 0.45) **Re s 80.3 grid**" in line
    assert "Re s 1e-09" not in line


def test_growth_about_the_static_state_is_round_off_on_the_graded_grid(monkeypatch):
    import artery_dae.layouts.staggered4 as s4
    from validation.spectrum4 import SHIFTS, growth

    graded = growth("staggered4", 32, 100.0, 0.0)
    for sigma in SHIFTS:
        g = graded[f"sigma {sigma:g}"]
        assert g["max_re"] < 1e-12 * g["max_abs"]  # measured 7e-11 / 1.2e4 and 1.2e-11
    # The uniform grid grows there (measured +83, grid scale).
    monkeypatch.setattr(s4.Staggered4Layout, "stretch", 0.0)
    monkeypatch.setattr(s4.Staggered4DAE, "max_end_cell", None)  # it refuses this grid
    uniform = growth("staggered4", 32, 100.0, 0.0)["sigma 0.5"]
    assert uniform["max_re"] > 10.0 and uniform["grid_scale_of_max"] > 0.5


def test_growth_about_a_steady_flow_is_the_frozen_spectrum_of_the_run_start():
    from validation.spectrum4 import steady_flow_growth

    # No mode of the staggered layout grows about the flow (measured on n = 16: -0.058 at
    # gamma = 0, -0.53 at gamma = 0.1, the same to 1e-12 with both shifts).
    elastic = steady_flow_growth("staggered", 16, 50.0, 0.0)
    viscous = steady_flow_growth("staggered", 16, 50.0, 0.1)
    rates = [elastic[f"sigma {sigma:g}"]["max_re"] for sigma in (0.5, 5)]
    assert max(rates) < 0.0 and abs(rates[0] - rates[1]) < 1e-9
    assert viscous["sigma 0.5"]["max_re"] < -0.1


def test_second_order_row_is_the_two_point_stencil_of_its_positions_on_the_graded_grid():
    import artery_dae.layouts.staggered4 as s4
    from validation.staggered4_closures import SECOND_ORDER, second_order_row

    x = stretched_nodes(16, 2.0, 0.8) / (2.0 / 16)
    ops = s4.operators(16, 1.0, nodes=x)
    mids = 0.5 * (x[1:] + x[:-1])
    for name, row, f_src, exact in (("n2m_d", 0, x, 1.0), ("n2m_i", 0, x, mids[0]),
                                    ("m2n_i", 0, mids, x[0]), ("m2n_d", 1, mids, 1.0)):
        cols, w = second_order_row(ops[name], row)
        assert np.count_nonzero(w) == 2
        assert abs(w @ f_src[cols] - exact) < 1e-12   # exact for f = x
    uniform = s4.operators(16, 1.0)
    for name, (row, points, w_ref) in SECOND_ORDER.items():
        cols, w = second_order_row(uniform[name], row, 3 if name in ("d1", "d2") else 2)
        assert np.allclose(w[:len(points)], w_ref) and not w[len(points):].any()


def test_the_steady_flow_growth_is_the_advective_terms_of_the_jacobian(monkeypatch):
    from artery_dae.layouts.staggered4 import Staggered4DAE
    from validation.staggered4_flow import ADVECTIVE, frozen_growth

    # the diagnosis is of the layout without its flow dissipation (which removes the growth)
    monkeypatch.setattr(Staggered4DAE, "flow_dissipation", 0.0)
    assert frozen_growth("flow+wk", 24, 50.0)[0] > 1.0
    assert frozen_growth("flow+wk", 24, 50.0, drop=tuple(ADVECTIVE))[0] < 1e-4
