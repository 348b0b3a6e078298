import math

import numpy as np
import pytest

from artery_dae import (
    GridParameters,
    IDAOptions,
    PhysicalParameters,
    Scenario,
    TrapezoidOptions,
    build_problem,
)
from artery_dae.ends import EndPressures
from artery_dae.modes import linear_modes
from artery_dae.params import N_MAX


def test_defaults_are_the_papers():
    ph = PhysicalParameters()
    assert (ph.p_ref, ph.c1, ph.c3, ph.L, ph.R_u) == (10.0, 11.82, 1.18, 2.0, 1.0)
    assert ph.L_u == ph.L and ph.Re is None and not ph.viscous
    assert (ph.c, ph.gamma) == (50.0, 2.0)
    assert GridParameters().n == 200


def test_parameters_are_immutable():
    ph = PhysicalParameters()
    with pytest.raises(AttributeError):
        ph.c = 10.0


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"c": 0.0}, "c"),
        ({"c": -3.0}, "c"),
        ({"c": 4.9}, "c"),
        ({"c": math.nan}, "c"),
        ({"c": math.inf}, "c"),
        ({"c": "fifty"}, "c"),
        ({"gamma": -0.1}, "gamma"),
        ({"gamma": math.nan}, "gamma"),
        ({"gamma": 1e-300}, "gamma"),
        ({"gamma": 5e-324}, "gamma"),
        ({"L": 0.0}, "L"),
        ({"L": -2.0}, "L"),
        ({"p_ref": 0.0}, "p_ref"),
        ({"R_u": 0.0}, "R_u"),
        ({"L_u": -1.0}, "L_u"),
        ({"Re": 0.0}, "Re"),
        ({"Re": math.inf}, "Re"),
        ({"c1": 0.0}, "c1"),
        ({"c3": -1.0}, "c3"),
    ],
)
def test_bad_physics_names_parameter_value_and_range(kwargs, name):
    with pytest.raises(ValueError) as info:
        PhysicalParameters(**kwargs)
    message = str(info.value)
    assert message.startswith(f"{name} = ")
    assert repr(kwargs[name]) in message
    assert "admissible" in message


def test_small_c_only_on_request():
    assert PhysicalParameters(c=2.0, allow_inadmissible_c=True).c == 2.0
    with pytest.raises(ValueError, match="allow_inadmissible_c"):
        PhysicalParameters(c=2.0)


@pytest.mark.parametrize("c", [1000.001, 5000.0, 1e6])
def test_large_c_only_on_request(c):
    """The upper end of the paper's range is enforced like the lower one, with the same opt-out."""
    assert PhysicalParameters(c=1000.0).c == 1000.0
    with pytest.raises(ValueError, match=r"^c = .* is above the paper's admissible range; "
                       r"admissible: \[5, 1000\] \(allow_inadmissible_c"):
        PhysicalParameters(c=c)
    assert PhysicalParameters(c=c, allow_inadmissible_c=True).c == c


@pytest.mark.parametrize(
    "build, name",
    [
        (lambda: PhysicalParameters(c="50"), "c"),
        (lambda: PhysicalParameters(gamma="2"), "gamma"),
        (lambda: PhysicalParameters(p_ref=b"10"), "p_ref"),
        (lambda: PhysicalParameters(Re="1"), "Re"),
        (lambda: GridParameters(n=200.0), "n"),
        (lambda: GridParameters(n=np.float64(200.0)), "n"),
        (lambda: IDAOptions(rtol="1e-6"), "rtol"),
        (lambda: IDAOptions(max_order=2.0), "max_order"),
        (lambda: IDAOptions(max_wall_s="30"), "max_wall_s"),
        (lambda: TrapezoidOptions(dt="1e-3"), "dt"),
        (lambda: TrapezoidOptions(max_steps=1e6), "max_steps"),
        (lambda: Scenario(dp="1"), "dp"),
        (lambda: EndPressures("10", 10.0), "p_left"),
    ],
)
def test_wrong_types_are_refused_not_converted(build, name):
    """As in a config file: "50" is not a number, 200.0 is not an integer."""
    with pytest.raises(ValueError, match=rf"^{name} = .* is not an? (number|integer); admissible"):
        build()


@pytest.mark.parametrize("n", [0, 2, 3, 7, -4, 2.5, "200", True])
def test_bad_grid(n):
    with pytest.raises(ValueError, match=r"^n = .*admissible"):
        GridParameters(n=n)


def test_replace_validates_again():
    ph = PhysicalParameters()
    assert ph.replace(c=100.0).c == 100.0
    with pytest.raises(ValueError, match="^gamma"):
        ph.replace(gamma=-1.0)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"rtol": 0.0}, "rtol"),
        ({"rtol": 0.5}, "rtol"),
        ({"rtol": math.nan}, "rtol"),
        ({"atol": 0.0}, "atol"),
        ({"max_order": 6}, "max_order"),
        ({"max_order": 0}, "max_order"),
        ({"max_steps": 0}, "max_steps"),
        ({"max_wall_s": -1.0}, "max_wall_s"),
        ({"linear_solver": "lu"}, "linear_solver"),
        ({"jacobian": "numeric"}, "jacobian"),
    ],
)
def test_bad_ida_options(kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name} = .*admissible"):
        IDAOptions(**kwargs)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"kind": "pulse"}, "scenario"),
        ({"eps": 0.0}, "eps"),
        ({"St": 0.0}, "St"),
        ({"St": -1.0}, "St"),
        ({"end": "middle"}, "end"),
        ({"dp": math.nan}, "dp"),
        ({"Re_initial": 0.0}, "Re_initial"),
    ],
)
def test_bad_scenario(kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name} = .*admissible"):
        Scenario(**kwargs)


def test_forcing_amplitude_below_p_ref():
    with pytest.raises(ValueError, match=r"^eps = .*\(0, 10\)"):
        Scenario(kind="forced", eps=10.0).pressures(PhysicalParameters())
    p = Scenario(kind="forced", eps=1.0, St=0.25).pressures(PhysicalParameters())
    assert p(1.0) == pytest.approx((10.0, 11.0))


def test_end_pressures():
    right = EndPressures(10.0, 10.0, eps=1.0, St=0.5, end="right")
    left = EndPressures(10.0, 10.0, eps=1.0, St=0.5, end="left")
    assert right(0.5) == pytest.approx((10.0, 10.0 + math.sin(0.5 * math.pi)))
    assert left(0.5) == pytest.approx((10.0 + math.sin(0.5 * math.pi), 10.0))
    assert EndPressures(11.0, 10.0)(123.0) == (11.0, 10.0)


@pytest.mark.parametrize("flag", [1, 0, "yes", None])
def test_the_inadmissible_c_flag_is_a_bool(flag):
    with pytest.raises(ValueError, match=r"^allow_inadmissible_c = .* is not a bool"):
        PhysicalParameters(c=2.0, allow_inadmissible_c=flag)


def test_grid_bounds_and_numpy_integers():
    assert GridParameters(n=np.int64(16)).n == 16 and type(GridParameters(n=np.int64(16)).n) is int
    with pytest.raises(ValueError, match=r"^n = 1000002 is out of range; admissible: .*1000000"):
        GridParameters(n=N_MAX + 2)
    with pytest.raises(ValueError, match=r"^n = 7 is odd"):  # shown as 7, not np.int64(7)
        GridParameters(n=np.int64(7))
    with pytest.raises(ValueError, match=r"^c = 4.0 is below"):
        PhysicalParameters(c=np.float64(4.0))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"physics": {"c": 50}}, r"^physics = \{'c': 50\} is not a PhysicalParameters"),
        ({"grid": 200}, "^grid = 200 is not a GridParameters"),
        ({"scenario": "forced"}, "^scenario = 'forced' is not a Scenario"),
        ({"scenario": Scenario(kind="forced", eps=12.0)}, r"^eps = 12.0 .*\(0, p_ref\)"),
    ],
)
def test_build_problem_checks_its_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        build_problem(**kwargs)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"method": ["ida"]}, r"^method = \['ida'\] is not known"),
        ({"method": "rk4"}, "^method = 'rk4' is not known"),
        ({"method": "trapezoid", "options": IDAOptions()}, "^options = .* do not belong"),
        ({"t_end": -1.0}, "^t_end = -1.0 is out of range"),
        ({"t_end": 1.0, "dt_out": 2.0}, "^dt_out = 2.0 is out of range"),
        ({"t_end": 1.0, "t_eval": [0.5, 0.2]}, r"^t_eval\[1\] = 0.2 does not increase"),
        ({"t_end": 1e300, "dt_out": 0.01}, "^dt_out = 0.01 gives 1e.302 output times"),
        ({"t_end": 0.5, "method": "trapezoid", "options": TrapezoidOptions(dt=1.0)},
         r"^dt = 1.0 is out of range; admissible: \(0, t_end - t0\]"),
        ({"t_end": 10.0, "method": "trapezoid",
          "options": TrapezoidOptions(dt=1e-6, max_steps=1000)}, "^dt = 1e-06 needs"),
    ],
)
def test_simulate_refuses_bad_runs_before_building_the_problem(kwargs, match, monkeypatch):
    import artery_dae

    def not_built(*args, **kw):
        raise AssertionError("the problem was built before the arguments were checked")

    monkeypatch.setattr(artery_dae, "build_problem", not_built)
    with pytest.raises(ValueError, match=match):
        artery_dae.simulate(**kwargs)


def test_linear_modes_checks_its_arguments():
    with pytest.raises(ValueError, match="^physics = 50 is not a PhysicalParameters"):
        linear_modes(50)
    with pytest.raises(ValueError, match="^grid = 'fine' is not a GridParameters"):
        linear_modes(grid="fine")


def test_grid_layout_is_checked():
    assert GridParameters().layout == "staggered"
    assert GridParameters(layout="paper").to_dict() == {"n": 200, "layout": "paper"}
    with pytest.raises(ValueError, match="^layout = 'mid' is not known; admissible: staggered"):
        GridParameters(layout="mid")


def test_a_registered_layout_is_a_name_the_grid_accepts():
    """The parameters check a layout's name against LAYOUT_NAMES, which artery_dae.layouts
    fills (its layouts, then each register_layout): params imports no layout."""
    from artery_dae.layouts import LAYOUTS, StaggeredDAE, register_layout
    from artery_dae.params import LAYOUT_NAMES

    assert LAYOUT_NAMES == list(LAYOUTS) == ["staggered", "paper", "staggered4"]
    with pytest.raises(ValueError, match="^layout = 'variant' is not known"):
        GridParameters(layout="variant")

    class Variant(StaggeredDAE):
        pass

    register_layout("variant", Variant)
    try:
        assert GridParameters(layout="variant").layout == "variant"
        assert LAYOUT_NAMES == list(LAYOUTS) == ["staggered", "paper", "staggered4", "variant"]
        with pytest.raises(ValueError, match="^name = 'variant' is taken"):
            register_layout("variant", Variant)
        assert LAYOUT_NAMES.count("variant") == 1
    finally:
        del LAYOUTS["variant"]
        LAYOUT_NAMES.remove("variant")


def test_validation_helpers_are_reexported_from_params():
    """artery_dae.checks is the bottom module; params keeps the old import path working."""
    from artery_dae import checks, params

    for name in ("check_bool", "check_finite", "check_instance", "check_int", "check_range",
                 "shown"):
        assert getattr(params, name) is getattr(checks, name)
    with pytest.raises(ValueError, match=r"^x = 3.0 is out of range; admissible: finite numbers "
                       r"in \[0, 1\]"):
        checks.check_range("x", 3.0, 0.0, 1.0)
