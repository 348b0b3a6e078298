"""The end-condition joint: conditions that give the end flux (the layout then owns the end
pressure), the declared fields reaching the run specification, the steady-flow start."""

from __future__ import annotations

import dataclasses
import math
from typing import ClassVar

import numpy as np
import pytest
from helpers import assert_jacobians_match, random_state

from artery_dae.declare import Param, insert_fields, merge
from artery_dae.ends import (
    INFLOWS,
    OUTFLOWS,
    EndCondition,
    Ends,
    PrescribedPressure,
    ResistanceOutflow,
)
from artery_dae.layouts import make_model
from artery_dae.model import check_layout_takes
from artery_dae.params import GridParameters, PhysicalParameters
from artery_dae.problem import consistent_start, steady_flow
from artery_dae.scenarios import Scenario, end_parameters, users
from artery_dae.spec import RunSpec, field_info


@dataclasses.dataclass(frozen=True)
class OscillatingFlux(EndCondition):
    """A test-only flux Q (1 + a sin(omega t)), to exercise the layout's flux end."""

    Q: float = 0.3
    a: float = 0.2
    omega: float = 3.0
    kind: ClassVar[str] = "test-flux"
    gives: ClassVar[str] = "flux"

    def value(self, t, z=None):
        return self.Q * (1.0 + self.a * math.sin(self.omega * t))

    def value_rate(self, t, z=None, zp=None):
        return self.Q * self.a * self.omega * math.cos(self.omega * t)


OTHER_ENDS = {"pressure": PrescribedPressure(10.0), "resistance": ResistanceOutflow(10.0, 3.0)}


@pytest.mark.parametrize("side", [0, 1])
@pytest.mark.parametrize("other", sorted(OTHER_ENDS))
@pytest.mark.parametrize("gamma", [0.0, 2.0])
@pytest.mark.parametrize("Re", [None, 1.0])
def test_jacobian_with_a_flux_end_matches_finite_differences(side, other, gamma, Re):
    sides = [OTHER_ENDS[other], OTHER_ENDS[other]]
    sides[side] = OscillatingFlux()
    if side == 1:
        sides[0] = PrescribedPressure(10.0)
    model = make_model(PhysicalParameters(gamma=gamma, Re=Re), GridParameters(n=12),
                       Ends(*sides))
    rng = np.random.default_rng(3 + side)
    for t in (0.0, 0.13):
        y, yp = random_state(model, rng)
        assert_jacobians_match(model, t, y, yp)
    # The end velocity and the end pressure are algebraic.
    v_end = model.layout.index("u", [0 if side == 0 else model.n - 1])[0]
    assert not model.differential[v_end]
    assert not model.differential[model.end_pressure_slot(side)]


def test_a_flux_end_sets_the_flux_of_the_first_cell_and_the_end_pressure():
    """At a consistent start the end midpoint carries the given flux exactly and the end
    pressure solves the moved momentum balance."""
    physics = PhysicalParameters()
    grid = GridParameters(n=40)
    model = make_model(physics, grid, Ends(OscillatingFlux(0.3), ResistanceOutflow(10.0, 3.0)))
    _, y_steady, dp = steady_flow(physics.replace(Re=1.0), grid, 0.3, 10.9)
    y0, yp0 = consistent_start(model, 0.0, model.embed(y_steady))
    f = model.fields(0.0, y0)
    Rbar0 = 0.5 * (f["R"][0] + f["R"][1])
    assert Rbar0**2 * f["u_midpoints"][0] == pytest.approx(0.3, rel=1e-13)
    assert np.abs(model.residual(0.0, y0, yp0)).max() < 1e-9
    # The end pressure is near the steady flow's (the start changes only Re).
    assert f["p"][0] == pytest.approx(10.9 + dp, rel=1e-2)


def test_steady_flow_carries_the_flow_rate():
    physics = PhysicalParameters(Re=1.0)
    grid = GridParameters(n=40)
    for Q in (0.2, -0.1):
        model, y, dp = steady_flow(physics, grid, Q, 11.0)
        assert model.end_flow(y, 0) == pytest.approx(Q, rel=1e-10)
        assert np.sign(dp) == np.sign(Q)
        # Poiseuille's drop in the undeformed tube, 8 L Q / Re, to the tube's deformation.
        assert dp == pytest.approx(8.0 * 2.0 * Q, rel=0.3)
    with pytest.raises(ValueError, match="^Re = None"):
        steady_flow(physics.replace(Re=None), grid, 0.2, 11.0)


@pytest.mark.parametrize("wall", [{}, {"wall": "tube", "beta": 20.0}])
def test_a_steady_flow_at_the_round_off_is_met_without_a_zero_division(wall):
    """An inflow table that starts at 1e-14 (a Gaussian pulse's tail) met a 0/0 secant step:
    the flow did not change between two drops of that size."""
    physics = PhysicalParameters(Re=1.0, **wall)
    model, y, dp = steady_flow(physics, GridParameters(n=40), 1e-14, 10.0)
    assert abs(model.end_flow(y, 0) - 1e-14) <= 1e-14
    assert abs(dp) < 1e-10


def test_the_paper_layout_refuses_a_flux_end():
    ends = Ends(OscillatingFlux(), PrescribedPressure(10.0))
    with pytest.raises(ValueError, match="^layout = 'paper' does not take an end condition "
                       "that prescribes the flux"):
        make_model(PhysicalParameters(), GridParameters(n=10, layout="paper"), ends)
    from artery_dae.layouts import LAYOUTS
    check_layout_takes(LAYOUTS["staggered"][1], ends)  # no error


def test_the_registered_conditions_and_their_declared_fields():
    assert INFLOWS["pressure"] is PrescribedPressure
    assert OUTFLOWS["resistance"] is ResistanceOutflow
    declared = end_parameters()
    info = field_info()
    for name, p in declared.items():
        # Each declared field is a RunSpec field (a flag, a TOML key), default None.
        assert info[name].default is None and info[name].group == "scenario"
        assert info[name].dimension == p.dimension and info[name].kind is p.kind
        assert hasattr(Scenario(), name)
    assert declared["r_out"].dimension == "pressure / flow rate"
    assert users("r_out") == [("outflow", "resistance")]
    spec = RunSpec(outflow="resistance", r_out=2.0, p_out=9.0)
    ends = spec.scenario_parameters().ends(spec.physics())
    assert ends.right == ResistanceOutflow(9.0, 2.0)


def test_param_checks_and_merges():
    p = Param("r1", "a resistance", low=0.0, dimension="pressure / flow rate")
    assert p.check(2) == 2.0
    with pytest.raises(ValueError, match=r"^r1 = -1 is out of range"):
        p.check(-1)
    assert p.admissible() == "[0, inf)"
    assert Param("x", "", kind=str).check("a") == "a"
    with pytest.raises(ValueError, match="^x = 3 is not a string"):
        Param("x", "", kind=str).check(3)
    same = Param("r1", "other help", low=0.0, dimension="pressure / flow rate")
    assert merge({"a": (p,), "b": (same,)}) == {"r1": p}
    with pytest.raises(TypeError, match="declares r1 unlike"):
        merge({"a": (p,), "b": (Param("r1", "", low=1.0),)})


def test_insert_fields_places_the_declared_fields():
    @dataclasses.dataclass
    @insert_fields("a", {"x": ("float | None", None), "b": ("int", 5)})
    class C:
        a: int = 1
        b: int = 2

    assert [f.name for f in dataclasses.fields(C)] == ["a", "x", "b"]
    assert C().b == 2 and C().x is None
