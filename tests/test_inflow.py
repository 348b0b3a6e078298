"""scenes/inflow.py: the benchmark's Fourier inflows (Boileau et al. 2015), package data."""

from __future__ import annotations

import fnmatch
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from artery_dae.scaling import Scaling
from artery_dae.scenes import inflow
from artery_dae.scenes.inflow import FourierInflow, load_inflow, load_table, read_fourier

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "artery_dae" / "scenes" / "data"
ML = 1e-6  # m^3 per ml


@pytest.mark.parametrize(("name", "harmonics", "period", "mean", "peak"), [
    ("cca", 26, 1.1, 6.50, 13.30),
    ("uta", 40, 0.955, 102.8, 507.9),
])
def test_the_published_means_and_peaks(name, harmonics, period, mean, peak):
    f = load_inflow(name)
    assert len(f.k) == harmonics and f.T == period
    # The mean by the formula S a0, and by quadrature of the series (exact for the
    # trapezoid rule on a period with more points than twice the harmonics).
    t = np.linspace(0.0, f.T, 1000, endpoint=False)
    assert f.mean == pytest.approx(np.mean(f(t)), rel=1e-12)
    assert f.mean / ML == pytest.approx(mean, abs=0.05)
    t_min, q_min, t_max, q_max = f.extremes()
    assert q_max / ML == pytest.approx(peak, abs=0.05)
    assert q_max >= f(t).max() and q_min <= f(t).min()
    assert abs(f.rate(t_max)) < 1e-9 * q_max / f.T


def test_the_uta_inflow_is_negative_in_diastole():
    f = load_inflow("uta")
    t_min, q_min, t_max, _ = f.extremes()
    assert q_min < 0 and t_min > t_max                       # backflow after the peak
    t = np.linspace(0.0, f.T, 2000, endpoint=False)
    assert np.all(load_inflow("cca")(t) > 0)                  # the carotid never reverses


def test_the_cca_formula_is_openbf_s_table():
    """openBF's table is the formula sampled: equal at its rows, and a periodic cubic
    spline of it is within 7.7e-5 of the peak between them (1.5e-5 RMS)."""
    f = load_inflow("cca")
    t, q = load_table("cca")
    assert t[0] == 0.0 and t[-1] == pytest.approx(f.T, rel=1e-15)
    assert q[-1] == pytest.approx(q[0], rel=1e-14)           # one period, to round-off
    peak = f.extremes()[3]
    assert np.max(np.abs(f(t) - q)) < 1e-14 * peak
    spline = CubicSpline(t, q, bc_type="periodic")
    fine = np.linspace(0.0, f.T, 20_001)
    error = spline(fine) - f(fine)
    assert np.max(np.abs(error)) < 8e-5 * peak
    assert np.sqrt(np.mean(error**2)) < 1.6e-5 * peak


def test_openbf_s_uta_table_is_scaled_by_5e_4():
    """openBF scales the UTA series by 5e-4 instead of S = pi 0.0126^2: 0.25 % more flow."""
    f = load_inflow("uta")
    t, q = load_table("uta")
    ratio = q / f(t)
    assert np.allclose(ratio, 5e-4 / (np.pi * 0.0126**2), rtol=1e-12)
    assert np.trapezoid(q, t) / f.T / ML == pytest.approx(103.08, abs=0.01)


def test_the_rate_is_the_derivative():
    f = load_inflow("uta")
    t = np.linspace(0.0, f.T, 37)
    h = 1e-6
    np.testing.assert_allclose(f.rate(t), (f(t + h) - f(t - h)) / (2 * h),
                               rtol=1e-6, atol=1e-8 * np.max(np.abs(f.rate(t))))


def test_evaluation_is_vectorised_and_periodic():
    f = load_inflow("cca")
    t = np.linspace(0.0, 2.0, 12).reshape(3, 4)
    q = f(t)
    assert q.shape == (3, 4) and f.rate(t).shape == (3, 4)
    assert isinstance(f(0.3), float) and isinstance(f.rate(0.3), float)
    assert q[1, 2] == pytest.approx(f(float(t[1, 2])), rel=1e-15)
    np.testing.assert_allclose(f(t + f.T), q, rtol=1e-12)
    # The series term by term, for one time.
    t0 = 0.37
    direct = f.S * (f.a0 + sum(a * np.sin(2 * np.pi * k * t0 / f.T + p)
                               for k, a, p in zip(f.k, f.a, f.phi, strict=True)))
    assert f(t0) == pytest.approx(direct, rel=1e-14)


def test_to_model_rescales_time_and_flow():
    s = Scaling.for_vessel(3e-3, 1060.0, 10.933e3)
    f = load_inflow("cca")
    m = f.to_model(s)
    t = np.linspace(0.0, f.T, 50)
    np.testing.assert_allclose(s.from_model(m(s.to_model(t, "time")), "flow"), f(t),
                               rtol=1e-13)
    assert m.T == pytest.approx(f.T / s.time, rel=1e-15)
    assert m.mean == pytest.approx(6.5e-6 / (np.pi * 3e-3**2 * s.U0), rel=1e-13)


def test_bad_files_are_refused(tmp_path):
    good = (DATA / "cca_inflow_fourier.csv").read_text().splitlines()
    cases = {
        "no_T": [good[0].replace("T = 1.1 s; ", "")] + good[1:],
        "units": [good[0].replace("Q in m^3/s", "Q in ml/s")] + good[1:],
        "S": [good[0].replace("S = 1e-6", "S = __import__('os')")] + good[1:],
        "T0": [good[0].replace("T = 1.1 s", "T = 0 s")] + good[1:],
        "k": good[:2] + ["1.5,3.294,-0.023974"] + good[3:],
        "cols": good[:2] + ["1,3.294"] + good[3:],
    }
    messages = {"no_T": "the first line gives no T", "units": "does not say 't in s'",
                "S": "S = \"__import__('os')\" is not a number", "T0": "T = 0.0 is out",
                "k": "are not all integers >= 1", "cols": "rows"}
    for key, lines in cases.items():
        path = tmp_path / f"{key}.csv"
        path.write_text("\n".join(lines) + "\n")
        with pytest.raises(ValueError, match=re.escape(messages[key])):
            read_fourier(path)
    with pytest.raises(ValueError, match="inflow = 'aorta' is not known"):
        load_inflow("aorta")
    with pytest.raises(ValueError, match="table = 'x' is not known"):
        load_table("x")
    with pytest.raises(ValueError, match="'nothing.csv' is not a data file"):
        inflow.data_file("nothing.csv")


def test_the_header_expression_of_s():
    assert load_inflow("uta").S == pytest.approx(np.pi * 0.0126**2, rel=1e-15)
    assert isinstance(load_inflow("cca"), FourierInflow)


def test_pyproject_installs_every_data_file():
    """setuptools installs only the package data pyproject.toml lists: every file of
    scenes/data (the inflows and their provenance) must match one of its patterns."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    patterns = config["tool"]["setuptools"]["package-data"]["artery_dae.scenes"]
    files = sorted(p.name for p in DATA.iterdir() if p.is_file())
    assert {"README.md", *inflow.INFLOWS.values(), *inflow.TABLES.values()} <= set(files)
    for name in files:
        assert any(fnmatch.fnmatch(f"data/{name}", pattern) for pattern in patterns), name


@pytest.mark.slow
def test_an_installed_wheel_finds_its_inflows(tmp_path):
    """Build the wheel, install it into a folder, and load the inflows from there."""
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w",
                    str(tmp_path / "wheel"), str(ROOT)], check=True, timeout=600)
    wheel = next((tmp_path / "wheel").glob("*.whl"))
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target",
                    str(tmp_path / "site"), str(wheel)], check=True, timeout=600)
    script = ("import artery_dae.scenes.inflow as m; "
              "print(m.__file__); print(m.load_inflow('cca').mean, len(m.load_table('uta')[0]))")
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         check=True, cwd=tmp_path, env={"PYTHONPATH": str(tmp_path / "site")})
    where, numbers = out.stdout.strip().splitlines()
    assert where.startswith(str(tmp_path / "site"))
    assert numbers == f"{6.5e-6!r} 100"
