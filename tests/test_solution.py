import dataclasses
import json
import re
import zipfile

import numpy as np
import pytest

from artery_dae import GridParameters, PhysicalParameters, Scenario, Solution, simulate
from artery_dae.analysis import end_flow_rates, stretches, summary
from artery_dae.run import build_run


@pytest.fixture(scope="module")
def sol():
    return simulate(PhysicalParameters(c=20.0, gamma=3.0), GridParameters(n=16),
                    Scenario(dp=2.0), t_end=0.3, dt_out=0.05)


def test_save_and_load_round_trip(sol, tmp_path):
    path = tmp_path / "run.npz"
    sol.save(path)
    with np.load(path, allow_pickle=False) as data:
        rates = ["rate_u", "rate_R", "rate_S", "rate_p", "rate_u_midpoints"]
        assert sorted(data.files) == sorted(["t", "x", "u", "R", "S", "p", "u_midpoints", "meta",
                                             *rates])
        meta = json.loads(str(data["meta"]))
    assert meta["physics"]["c"] == 20.0 and meta["scenario"]["dp"] == 2.0
    assert meta["method"] == "ida" and meta["stats"]["steps"] == sol.stats["steps"]
    assert "version" in meta and meta["options"]["rtol"] == 1e-6
    back = Solution.load(path)
    for name in ("t", "x", "u", "R", "S", "p", "u_midpoints"):
        np.testing.assert_array_equal(getattr(back, name), getattr(sol, name))
        if name in back.rates:
            np.testing.assert_array_equal(back.rates[name], sol.rates[name])
    assert back.u_midpoints.shape == (sol.t.size, 16) and back.grid.layout == "staggered"
    assert back.physics == sol.physics and back.grid == sol.grid
    assert back.scenario == sol.scenario and back.stats == sol.stats
    assert back.success and back.message == sol.message


def test_interpolation_and_export_need_only_the_outputs_protocol(sol):
    """They read a Solution as artery_dae.outputs.Outputs, so they need not import it."""
    from types import SimpleNamespace

    from artery_dae.interpolation import fields_at
    from artery_dae.outputs import Outputs

    assert isinstance(sol, Outputs) and not isinstance(object(), Outputs)
    names = ("t", "x", "u", "R", "S", "p", "u_midpoints", "rates", "sensitivities")
    stand_in = SimpleNamespace(**{k: getattr(sol, k) for k in names}, meta=sol.meta)
    assert isinstance(stand_in, Outputs)
    t = np.linspace(0.0, 0.3, 7)
    for name, values in fields_at(stand_in, t).items():
        np.testing.assert_array_equal(values, sol.at(t)[name])


def test_a_targeted_runs_estimate_and_choice_are_saved_and_loaded(sol, tmp_path):
    # as artery_dae.targeted sets them: nested lists and dicts of plain numbers
    targeted = dataclasses.replace(
        sol, error_estimate={"R_max": 2.5e-7, "space": 2e-7, "time": 5e-8,
                             "R_mid": [1e-7] * sol.t.size, "observed_orders": [1.9, 2.0]},
        chosen={"n": sol.grid.n, "rtol": 1e-6, "max_order": 5, "why": "a test",
                "trials": [{"n": 32, "rtol": 1e-5, "role": "pilot", "cpu_s": 0.1}]})
    again = Solution.load(targeted.save(tmp_path / "targeted"))
    assert again == targeted
    assert again.error_estimate == targeted.error_estimate
    assert again.chosen == targeted.chosen
    assert Solution.load(sol.save(tmp_path / "plain")).chosen is None


def test_save_and_load_follow_one_rule_for_the_suffix(sol, tmp_path):
    """save("x") writes x.npz, and load("x") reads it (numpy's rule, applied by both)."""
    written = sol.save(tmp_path / "x")
    assert written == tmp_path / "x.npz" and written.exists()
    assert not (tmp_path / "x").exists()
    assert Solution.load(tmp_path / "x") == sol
    assert Solution.load(str(tmp_path / "x.npz")) == sol
    assert sol.save(tmp_path / "y.npz") == tmp_path / "y.npz"
    with pytest.raises(FileNotFoundError):
        Solution.load(tmp_path / "missing")


def test_equality_answers_true_or_false(sol, tmp_path):
    import dataclasses

    back = Solution.load(sol.save(tmp_path / "run"))
    assert (back == sol) is True and (sol == back) is True and not (back != sol)
    changed = dataclasses.replace(back, R=back.R.copy())
    changed.R[-1, 3] += 1e-15
    assert (changed == sol) is False
    assert (dataclasses.replace(back, message="other") == sol) is False
    assert (dataclasses.replace(back, u_midpoints=None) == sol) is False
    assert (dataclasses.replace(back, stats={**back.stats, "steps": -1}) == sol) is False
    assert (sol == "a solution") is False
    with pytest.raises(TypeError):
        hash(sol)


def test_the_repr_is_one_short_line(sol):
    text = repr(sol)
    assert len(text) < 300 and "\n" not in text
    assert text.startswith("Solution(method='ida', layout='staggered', n=16, relaxation, ")
    assert f"t=0..0.3, outputs={sol.t.size}, success=True, steps={sol.stats['steps']})" in text
    empty = dataclasses.replace(sol, t=sol.t[:0], success=False, stats={},
                                sensitivities={"c": {}, "gamma": {}})
    assert repr(empty).endswith("t=none, outputs=0, success=False, steps=?, "
                                "sensitivities=['c', 'gamma'])")


def test_field_access(sol):
    assert sol["R"] is sol.R
    with pytest.raises(KeyError):
        sol["T1"]
    np.testing.assert_array_equal(sol.R_mid, sol.R[:, 8])
    assert sol.x[sol.mid] == 1.0


def test_stretches_and_flow_rates(sol):
    l1, l2 = stretches(sol)
    assert l1.shape == l2.shape == (sol.t.size, 16)
    dx = sol.x[1] - sol.x[0]
    k, j = 3, 5
    Rx = (sol.R[k, j + 1] - sol.R[k, j]) / dx
    Sx = (sol.S[k, j + 1] - sol.S[k, j]) / dx
    assert l1[k, j] == pytest.approx(np.sqrt(1 + Rx**2) / Sx)
    assert l2[k, j] == pytest.approx(0.5 * (sol.R[k, j] + sol.R[k, j + 1]))
    assert np.all(l2 >= 1.0)
    Q0, QL = end_flow_rates(sol)
    # The fluxes through the end midpoints, which the inner nodes' continuity uses.
    v = sol.u_midpoints
    np.testing.assert_array_equal(Q0, (0.5 * (sol.R[:, 0] + sol.R[:, 1]))**2 * v[:, 0])
    np.testing.assert_array_equal(QL, (0.5 * (sol.R[:, -1] + sol.R[:, -2]))**2 * v[:, -1])


def test_summary(sol):
    s = summary(sol)
    for key in ("success", "method", "t_end", "R_mid_final", "Q_left_final", "Q_right_final",
                "max_lambda1", "max_lambda2", "steps", "cpu_s"):
        assert key in s
    assert s["t_end"] == 0.3 and s["R_mid_final"] == sol.R_mid[-1]
    assert s["max_lambda2"] == pytest.approx(stretches(sol)[1].max())
    json.dumps(s)


def test_a_resistance_outflow_brakes_the_through_flow_as_the_summary_says():
    # the inviscid through-flow (0.065 with prescribed pressures) settles at
    # (p_ref - p_out) / r_out = 0.1 at the rate r_out R^2 / L the note states
    from artery_dae import RunSpec

    sol = build_run(RunSpec(n=16, outflow="resistance", r_out=2.0, p_out=9.8, t_end=3.0,
                            dt_out=0.05)).solve()
    s = summary(sol)
    rate = float(re.search(r"at the rate r_out R\^2 / L = ([0-9.]+)",
                           s["outflow_note"]).group(1))
    assert "settles towards Q = (p_ref - p_out) / r_out = 0.1 " in s["outflow_note"]
    late = sol.t >= 1.0  # after the ringing; the gap to 0.1 decays as e^(-rate t)
    gap = 0.1 - end_flow_rates(sol)[0][late]  # the flux through the end cell
    measured = -np.polyfit(sol.t[late], np.log(gap), 1)[0]
    assert measured == pytest.approx(rate, rel=0.03)
    assert s["Q_left_final"] == pytest.approx(0.1, abs=0.04 * np.exp(-rate * 3.0))
    assert "outflow_note" not in summary(simulate(PhysicalParameters(), GridParameters(n=8),
                                                  t_end=0.05, dt_out=0.01))


def _broken_files(sol, tmp_path):
    """(file, words of the message) for files that Solution.load must refuse."""
    text = tmp_path / "notes.npz"
    text.write_text("not a solution\n")
    npy = tmp_path / "array.npz"  # an .npy array under the solution suffix
    with npy.open("wb") as fh:
        np.save(fh, np.arange(3.0))
    truncated = tmp_path / "truncated.npz"
    sol.save(truncated)
    truncated.write_bytes(truncated.read_bytes()[:200])
    no_meta = tmp_path / "no_meta.npz"
    np.savez(no_meta, t=sol.t, x=sol.x, u=sol.u, R=sol.R, S=sol.S, p=sol.p)
    bad_json = tmp_path / "bad_json.npz"
    np.savez(bad_json, t=sol.t, x=sol.x, u=sol.u, R=sol.R, S=sol.S, p=sol.p,
             meta=np.array("{not json"))
    meta = sol.meta()
    bad_params = tmp_path / "bad_params.npz"
    np.savez(bad_params, t=sol.t, x=sol.x, u=sol.u, R=sol.R, S=sol.S, p=sol.p,
             meta=np.array(json.dumps({**meta, "grid": {"n": 7}})))
    bad_shape = tmp_path / "bad_shape.npz"
    np.savez(bad_shape, t=sol.t, x=sol.x, u=sol.u, R=sol.R[:, :-1], S=sol.S, p=sol.p,
             meta=np.array(json.dumps(meta)))
    return [(text, "not a solution"), (npy, "not a solution"), (truncated, "not a solution"),
            (no_meta, "meta"), (bad_json, "JSONDecodeError"), (bad_params, "n = 7 is odd"),
            (bad_shape, "inconsistent shapes")]


def test_load_refuses_what_save_did_not_write(sol, tmp_path):
    for path, words in _broken_files(sol, tmp_path):
        with pytest.raises(ValueError) as info:
            Solution.load(path)
        message = str(info.value)
        assert message.startswith(f"path = {str(path)!r}") and "admissible" in message, message
        assert words in message, message
    with pytest.raises(FileNotFoundError):
        Solution.load(tmp_path / "missing.npz")


def test_files_from_before_the_layouts_load_as_the_papers_layout(tmp_path):
    sol = simulate(PhysicalParameters(), GridParameters(n=8, layout="paper"), t_end=0.05)
    path = tmp_path / "old.npz"
    sol.save(path)
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    meta = json.loads(str(arrays["meta"]))
    del meta["grid"]["layout"]
    arrays["meta"] = np.array(json.dumps(meta))
    np.savez(path, **arrays)
    back = Solution.load(path)
    assert back.grid.layout == "paper" and back.u_midpoints is None
    np.testing.assert_array_equal(back.u, sol.u)


def test_two_cell_content_measures_an_alternating_pattern():
    from artery_dae.analysis import two_cell_content

    x = np.linspace(0.0, 2.0, 41)
    dx = x[1] - x[0]
    smooth = 10.0 + x**2
    assert two_cell_content(smooth) == pytest.approx(dx**2 * 2.0 / 4.0)
    wiggle = smooth + 1e-3 * (-1.0) ** np.arange(x.size)
    assert two_cell_content(wiggle) == pytest.approx(1e-3 + dx**2 * 2.0 / 4.0)
    # Only the k nodes next to each end count.
    middle = smooth.copy()
    middle[20] += 1.0
    assert two_cell_content(middle, k=5) == pytest.approx(dx**2 * 2.0 / 4.0)


def test_files_with_the_old_name_of_the_midpoint_velocity_load(sol, tmp_path):
    """Before u_midpoints (R_mid alone means x = L/2) the array was saved as u_mid."""
    path = tmp_path / "old.npz"
    np.savez(path, t=sol.t, x=sol.x, u=sol.u, R=sol.R, S=sol.S, p=sol.p,
             u_mid=sol.u_midpoints, meta=np.array(json.dumps(sol.meta())))
    back = Solution.load(path)
    np.testing.assert_array_equal(back.u_midpoints, sol.u_midpoints)
    assert back.rates is None  # written before the rates were stored


def test_the_rates_are_saved_compared_and_checked(sol, tmp_path):
    import dataclasses

    back = Solution.load(sol.save(tmp_path / "run"))
    assert back == sol and sorted(back.rates) == ["R", "S", "p", "u", "u_midpoints"]
    changed = {k: v.copy() for k, v in back.rates.items()}
    changed["p"][2, 3] += 1e-12
    assert (dataclasses.replace(back, rates=changed) == sol) is False
    assert (dataclasses.replace(back, rates=None) == sol) is False
    without = dataclasses.replace(sol, rates=None)
    assert Solution.load(without.save(tmp_path / "none")) == without
    short = {**back.rates, "R": back.rates["R"][:-1]}
    with np.load(tmp_path / "run.npz", allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    np.savez(tmp_path / "bad.npz", **{**arrays, "rate_R": short["R"]})
    with pytest.raises(ValueError, match="inconsistent shapes"):
        Solution.load(tmp_path / "bad.npz")


def test_save_writes_an_uncompressed_archive_and_load_reads_compressed_ones(sol, tmp_path):
    """Deflating float fields costs as much as the solve and saves a quarter of the size
    (Solution.save); files written compressed, as before that choice, still load."""
    path = sol.save(tmp_path / "plain")
    with zipfile.ZipFile(path) as archive:
        assert {i.compress_type for i in archive.infolist()} == {zipfile.ZIP_STORED}
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    old = tmp_path / "compressed.npz"
    np.savez_compressed(old, **arrays)
    with zipfile.ZipFile(old) as archive:
        assert {i.compress_type for i in archive.infolist()} == {zipfile.ZIP_DEFLATED}
    assert Solution.load(old) == sol


def test_solution_metadata_reads_what_meta_wrote(sol):
    from artery_dae.metadata import solution_metadata

    back = solution_metadata(json.loads(json.dumps(sol.meta())))
    assert back["physics"] == sol.physics and back["grid"] == sol.grid
    assert back["scenario"] == sol.scenario and back["stats"] == sol.stats
    old = {**sol.meta(), "grid": {"n": 16}}  # before the layouts: the paper's
    assert solution_metadata(old)["grid"].layout == "paper"
    with pytest.raises(ValueError, match="^n = 7 is odd"):
        solution_metadata({**sol.meta(), "grid": {"n": 7}})
