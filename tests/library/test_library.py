"""Gait libraries: build (warm-started, resumable, failures kept), lookup, show, bad input."""

from __future__ import annotations

import json
import sqlite3

import numpy as np
import pytest

from bipedlab.cli.main import main
from bipedlab.exceptions import ConfigError, InfeasibleProblem
from bipedlab.library import STORE_FILE, GaitLibrary, GridClipWarning, LibrarySpec, LibraryStore, build_library, parse_axis

from .conftest import SMALL


def test_parse_axis():
    assert parse_axis("0.2:0.5:4", "speeds") == (0.2, 0.3, 0.4, 0.5)
    assert parse_axis("0.3", "speeds") == (0.3,)
    assert parse_axis("0.5,0.3", "speeds") == (0.3, 0.5)
    for bad in ("0.2:0.5", "0.5:0.2:3", "0.2:0.5:2.5", "0.2:0.5:0", "a,b", "0.2:0.3:1"):
        with pytest.raises(ConfigError, match="--speeds: expected A:B:N"):
            parse_axis(bad, "speeds")


def test_spec_takes_turning_and_refuses_bad_values():
    assert LibrarySpec(**{**SMALL, "turn_rates_rad_s": (0.0, 0.2)}).stride
    assert not LibrarySpec(**SMALL).stride
    with pytest.raises(ConfigError, match="turn_rate_rad_s=-2 turns 0.84 rad per stride"):
        LibrarySpec(**{**SMALL, "turn_rates_rad_s": (-2.0, 0.2)})
    with pytest.raises(ConfigError, match="--slopes"):
        LibrarySpec(**{**SMALL, "slopes_deg": (0.0, 80.0)})


def test_build_solves_every_point_warm_from_neighbours(small_library):
    out, spec, summary = small_library
    assert summary.solved_this_run == 4 and summary.resumed == 0
    with LibraryStore(out / STORE_FILE, readonly=True) as store:
        rows = store.rows()
    assert len(rows) == 4 and all(r["converged"] for r in rows)
    assert sum(r["warm_started"] for r in rows) >= 3  # only the first point starts cold


def test_lookup_at_grid_points_returns_the_stored_gait(small_library):
    out, spec, _ = small_library
    lib = GaitLibrary.open(out)
    from bipedlab.gait.whole_body import build_whole_body_gait, solve_whole_body_gait

    g = lib.lookup(speed=0.28, step_time=0.19)
    direct = solve_whole_body_gait(build_whole_body_gait(spec.options((0.28, 0.19, 0.0, 0.0))), warm_start=lib.nearest_solution(speed=0.28, step_time=0.19))
    np.testing.assert_allclose(g.q, direct.q, atol=1e-5)
    np.testing.assert_allclose(g.u, direct.u, atol=1e-4)
    assert g.solver_status == "interpolated" and g.step_time_s == pytest.approx(0.19)
    walk = g.walk(2)  # what the walking side replays
    assert walk["q_full"].shape == (2 * len(g.t) - 1, len(g.names)) and np.isfinite(walk["u"]).all()


def test_lookup_between_grid_points_is_close_to_a_direct_solve(small_library):
    from bipedlab.library.check import check_interpolation

    out, _, _ = small_library
    chk = check_interpolation(GaitLibrary.open(out), np.array([[0.30, 0.20, 0.0]]))
    assert chk.failed == 0 and chk.joint_rms_rad[0] < 0.02 and chk.torque_rms_nm[0] < 0.5
    assert chk.lookup_time_s < 0.01


def test_lookup_outside_the_grid_clips_with_a_warning_or_raises(small_library):
    out, _, _ = small_library
    lib = GaitLibrary.open(out)
    with pytest.warns(GridClipWarning, match="speed_m_s=0.5 is outside"):
        g = lib.lookup(speed=0.5, step_time=0.2)
    assert g.options.speed_m_s == pytest.approx(0.32)
    with pytest.raises(ConfigError, match="step_time_s=0.1 is outside"):
        lib.lookup(speed=0.3, step_time=0.1, strict=True)


def test_a_killed_build_resumes_and_failures_are_stored(tmp_path):
    spec = LibrarySpec(**{**SMALL, "speeds_m_s": (0.28, 0.3, 0.32), "step_times_s": (0.2,), "max_iterations": 2})

    def kill(row):
        raise KeyboardInterrupt

    with LibraryStore(tmp_path / STORE_FILE) as store, pytest.raises(KeyboardInterrupt):
        build_library(spec, store, on_row=kill)
    with LibraryStore(tmp_path / STORE_FILE) as store:
        assert len(store.done()) == 1
        summary = build_library(spec, store)
        rows = store.rows()
    assert summary.resumed == 1 and summary.solved_this_run == 2 and len(rows) == 3
    assert all(not r["converged"] and r["status"] == "Maximum_Iterations_Exceeded" for r in rows)  # 2 iterations cannot converge
    with pytest.raises(ConfigError, match="no converged gait"):
        GaitLibrary.open(tmp_path)


def test_lookup_with_a_failed_corner_raises(tmp_path, small_library):
    out, spec, _ = small_library
    import shutil

    shutil.copy(out / STORE_FILE, tmp_path / STORE_FILE)
    db = sqlite3.connect(tmp_path / STORE_FILE)
    db.execute("UPDATE gaits SET converged=0, status='Infeasible_Problem_Detected', solution=NULL WHERE speed_m_s=0.32 AND step_time_s=0.21")
    db.commit()
    db.close()
    lib = GaitLibrary.open(tmp_path)
    lib.lookup(speed=0.28, step_time=0.19)
    with pytest.raises(InfeasibleProblem, match="no gait to interpolate from"):
        lib.lookup(speed=0.3, step_time=0.2)


def test_show_writes_coverage_and_heatmap(small_library, tmp_path, capsys):
    out, _, _ = small_library
    assert main(["library", "show", str(out), "--out", str(tmp_path)]) == 0
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["gaits"] == 4 and m["failed"] == 0 and m["coverage"] == 1.0
    assert (tmp_path / "heatmap.png").stat().st_size > 1000 and "speed_m_s" in (tmp_path / "coverage.md").read_text()


@pytest.mark.parametrize("make", ["missing", "garbage", "empty"])
def test_bad_library_is_one_error_line_exit_2(tmp_path, capsys, make):
    lib = tmp_path / "lib"
    lib.mkdir()
    if make == "garbage":
        (lib / STORE_FILE).write_bytes(b"not a database at all, just bytes" * 10)
    elif make == "empty":
        sqlite3.connect(lib / STORE_FILE).close()
    assert main(["library", "show", str(lib)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1
    with pytest.raises(ConfigError):
        GaitLibrary.open(lib)


def test_build_command_writes_the_metrics(tmp_path, capsys):
    args = ["library", "build", "--robot", "prototype17", "--speeds", "0.28:0.32:2", "--step-times", "0.2", "--nodes", "8", "--check-points", "1", "--out", str(tmp_path)]
    assert main(args) == 0
    m = json.loads((tmp_path / "metrics.json").read_text())
    for key in ("gaits", "failed", "build_time_s", "interp_error_joint_rms_rad", "interp_error_torque_rms_nm"):
        assert key in m, key
    assert m["gaits"] == 2 and m["failed"] == 0 and m["interp_check_points"] == 1
    assert main(args) == 0  # everything stored: resumes with nothing to do
    assert json.loads((tmp_path / "metrics.json").read_text())["points_this_run"] == 0


def test_build_command_bad_input_exits_2(tmp_path, capsys):
    assert main(["library", "build", "--robot", "planar5-12kg", "--speeds", "0.3", "--step-times", "0.2", "--out", str(tmp_path)]) == 2
    assert "needs a floating root" in capsys.readouterr().err
    assert main(["library", "build", "--speeds", "0.3", "--step-times", "0.2", "--turn-rates", "0:3:2", "--out", str(tmp_path)]) == 2
    assert "rad per stride" in capsys.readouterr().err


@pytest.mark.slow
def test_build_on_a_local_ray_instance_matches_the_pool(tmp_path):
    """--ray local gives the gaits of the local pool for the same spec and workers (both start both points cold)."""
    base = ["library", "build", "--robot", "prototype17", "--speeds", "0.28,0.32", "--step-times", "0.19", "--nodes", "8", "--check-points", "0", "--workers", "2"]
    assert main([*base, "--ray", "local", "--out", str(tmp_path / "ray")]) == 0
    assert main([*base, "--out", str(tmp_path / "pool")]) == 0
    ray_lib, pool_lib = GaitLibrary.open(tmp_path / "ray"), GaitLibrary.open(tmp_path / "pool")
    for speed in (0.28, 0.32):
        np.testing.assert_allclose(ray_lib.lookup(speed=speed, step_time=0.19).q, pool_lib.lookup(speed=speed, step_time=0.19).q, atol=1e-5)


@pytest.mark.slow
def test_a_turning_library_builds_strides_and_looks_them_up(tmp_path):
    from bipedlab.library.check import check_interpolation

    spec = LibrarySpec(robot="prototype17", speeds_m_s=(0.3,), step_times_s=(0.2,), turn_rates_rad_s=(0.0, 0.5), nodes=8)
    with LibraryStore(tmp_path / STORE_FILE) as store:
        build_library(spec, store)
        rows = store.rows()
    assert all(r["converged"] for r in rows), [r["status"] for r in rows]
    lib = GaitLibrary.open(tmp_path)
    assert lib.stride
    gait = lib.lookup(speed=0.3, step_time=0.2, turn_rate=0.25)
    assert gait.is_stride and gait.q_full.shape[0] == 2 * 8 - 1
    walk = gait.walk(4)
    assert walk["q_full"][-1, 3] - walk["q_full"][0, 3] == pytest.approx(2 * 2 * 0.25 * 0.2, abs=1e-6)  # two strides of 0.1 rad
    chk = check_interpolation(lib, np.array([[0.3, 0.2, 0.0, 0.25]]))
    assert chk.failed == 0 and chk.queries.shape == (1, 4)
