"""units.py: quantities with units parsed by pint into SI floats, checked, and converted out."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest

from artery_dae import units
from artery_dae.units import DIMENSIONS, OutputUnits, from_si, parse, parse_quantity, to_si


@pytest.mark.parametrize(("text", "dimension", "si"), [
    ("3 mm", "length", 3e-3),
    ("3mm", "length", 3e-3),
    ("126 mm", "length", 0.126),
    ("80 mmHg", "pressure", 80 * 133.322387415),
    ("10.933 kPa", "pressure", 10933.0),
    ("2.84e5/3 dyn/cm^2", "pressure", 2.84e5 / 3 * 0.1),   # the UTA's P_d, as the paper
    ("4 mPa*s", "viscosity", 4e-3),
    ("4 mPa s", "viscosity", 4e-3),
    ("4 cP", "viscosity", 4e-3),
    ("6.5 ml/s", "flow", 6.5e-6),
    ("6.5 mL/s", "flow", 6.5e-6),
    ("6.5 cm^3/s", "flow", 6.5e-6),
    ("1 cm^3", "volume", 1e-6),
    ("1060 kg/m^3", "density", 1060.0),
    ("1.06 g/cm^3", "density", 1060.0),
    ("700 kPa", "modulus", 7e5),
    ("2.4875e8 Pa*s/m^3", "resistance", 2.4875e8),
    ("1.7529e-10 m^3/Pa", "compliance", 1.7529e-10),
    ("20 dyn/cm", "tension", 0.02),
    ("1.1 s", "time", 1.1),
    ("1100 ms", "time", 1.1),
    ("6.635 m/s", "velocity", 6.635),
    ("72 / min", "frequency", 1.2),
    ("-5 ml/s", "flow", -5e-6),      # a diastolic backflow
    ("-2 mmHg", "pressure", -2 * 133.322387415),
])
def test_parse_gives_si_floats(text, dimension, si):
    value = parse(text, dimension, "x")
    assert isinstance(value, float)
    assert value == pytest.approx(si, rel=1e-12)


def test_parse_quantity_is_a_pint_quantity_in_si_units():
    q = parse_quantity("80 mmHg", "pressure", "P")
    assert str(q.units) == "pascal"
    assert q.magnitude == pytest.approx(10665.7909932, rel=1e-12)
    # A Quantity of the package's registry is accepted as it is.
    assert parse(units.registry().Quantity(3, "mm"), "length", "r") == pytest.approx(3e-3)


def test_a_pure_number_needs_no_unit():
    assert parse(2, "dimensionless", "zeta") == 2.0
    assert parse("9", "dimensionless", "zeta") == 9.0


@pytest.mark.parametrize(("value", "dimension", "message"), [
    ("3 kg", "length",
     "radius = '3 kg' has the dimension of mass; admissible: a length >= 0, e.g. '3 mm'"),
    ("3", "length", "radius = '3' has no unit; admissible: a length >= 0, e.g. '3 mm'"),
    (3.0, "length", "radius = 3.0 has no unit; admissible: a length >= 0, e.g. '3 mm'"),
    ("mm", "length", "radius = 'mm' has no number"),
    ("-3 mm", "length", "radius = '-3 mm' is negative; admissible: a length >= 0"),
    ("3 mmm", "length", "radius = '3 mmm' names a unit pint does not know"),
    ("3 mm)", "length", "radius = '3 mm)' is not a quantity pint understands"),
    ("inf mm", "length", "radius = 'inf mm' is not a finite number"),
    ("nan mm", "length", "radius = 'nan mm' is not a finite number"),
    (None, "length", "radius = None is not a quantity"),
    (True, "dimensionless", "radius = True is not a quantity"),
    ("3 m/s", "dimensionless", "radius = '3 m/s' has the dimension of length / time; "
                               "admissible: a pure number"),
    ("80 mmHg", "flow", "radius = '80 mmHg' has the dimension of mass / length / time ** 2; "
                        "admissible: a flow rate, e.g. '6.5 ml/s'"),
    ("3 mm", "lenght", "dimension = 'lenght' is not known; admissible: one of"),
])
def test_bad_quantities_are_refused_naming_name_value_admissible(value, dimension, message):
    with pytest.raises(ValueError, match="^" + re.escape(message)):
        parse(value, dimension, "radius")


def test_sign_rules():
    with pytest.raises(ValueError, match=r"'0 mm' is not positive; admissible: a length > 0"):
        parse("0 mm", "length", "r_d", sign="positive")
    assert parse("0 mm", "length", "r_d") == 0.0                 # the default: >= 0
    assert parse("-1 mm", "length", "x", sign="any") == -1e-3
    with pytest.raises(ValueError, match="sign = 'positiv' is not known"):
        parse("1 mm", "length", "x", sign="positiv")
    with pytest.raises(ValueError, match=r"^mu = '-4 mPa\*s' is negative"):
        parse("-4 mPa*s", "viscosity", "mu")


def test_every_dimension_parses_its_own_example():
    for dim in DIMENSIONS.values():
        assert np.isfinite(parse(dim.example, dim.name, "x"))


@pytest.mark.parametrize(("si", "dimension", "unit", "expected"), [
    (133.322387415, "pressure", "mmHg", 1.0),
    (10933.0, "pressure", "kPa", 10.933),
    (0.1, "pressure", "dyn/cm^2", 1.0),
    (6.5e-6, "flow", "ml/s", 6.5),
    (3e-3, "length", "mm", 3.0),
    (1.1, "time", "ms", 1100.0),
])
def test_from_si_and_to_si(si, dimension, unit, expected):
    assert from_si(si, dimension, unit) == pytest.approx(expected, rel=1e-12)
    assert to_si(expected, dimension, unit) == pytest.approx(si, rel=1e-12)


def test_conversions_are_vectorised_and_round_trip():
    p = np.array([[10908.0, 16610.0], [9516.0, 16406.0]])
    mmhg = from_si(p, "pressure", "mmHg")
    assert mmhg.shape == p.shape
    # The benchmark's 3D pressures in mmHg, as Boileau et al. 2015 give them (one decimal).
    np.testing.assert_allclose(mmhg, [[81.8, 124.6], [71.4, 123.1]], atol=0.05)
    np.testing.assert_allclose(to_si(mmhg, "pressure", "mmHg"), p, rtol=1e-12)


def test_a_unit_of_the_wrong_dimension_is_refused():
    with pytest.raises(ValueError, match="unit = 'mm' is not a unit of a pressure"):
        from_si(1.0, "pressure", "mm")
    with pytest.raises(ValueError, match="unit = 'mmHgg' is not a unit pint understands"):
        from_si(1.0, "pressure", "mmHgg")


def test_output_units():
    out = OutputUnits(pressure="kPa")
    assert out.convert("pressure", 10933.0) == pytest.approx(10.933)
    assert OutputUnits().convert("pressure", 133.322387415) == pytest.approx(1.0)
    assert OutputUnits().convert("flow", 1e-6) == pytest.approx(1.0)
    assert OutputUnits().convert("length", 1e-3) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="unit = 'ml' is not a unit of a pressure"):
        OutputUnits(pressure="ml")
    with pytest.raises(ValueError, match="flow = 5 is not a unit name"):
        OutputUnits(flow=5)
    with pytest.raises(ValueError, match="dimension = 'tension' has no output unit"):
        out.convert("tension", 1.0)


def test_pint_is_loaded_only_when_a_unit_is_used():
    """pint costs 1-2 s to import and build its registry: the package without units, and
    importing units.py, load none of it."""
    script = ("import sys, json, artery_dae, artery_dae.units, artery_dae.scaling, "
              "artery_dae.scenes.inflow\n"
              "before = 'pint' in sys.modules\n"
              "artery_dae.units.parse('3 mm', 'length', 'r')\n"
              "print(json.dumps([before, 'pint' in sys.modules]))")
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         check=True)
    assert json.loads(out.stdout.strip().splitlines()[-1]) == [False, True]
