"""The library build's parametric re-solve against IPOPT's warm start (real IPOPT, real KKT step)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bipedlab.cli.main import main
from bipedlab.library import STORE_FILE, GaitLibrary, LibrarySpec, LibraryStore, build_library
from bipedlab.library.build import solve_point
from bipedlab.library.store import unpack_arrays

from .conftest import SMALL

STEP = "Parametric_Step"


def _rows(folder):
    with LibraryStore(folder / STORE_FILE, readonly=True) as store:
        return {(r["speed_m_s"], r["step_time_s"]): r for r in store.rows()}


def test_resolved_library_matches_ipopt_warm(tmp_path, small_library):
    """The default build (re-solve) stores the gaits that --no-resolve (IPOPT warm alone) stores, and says which path solved."""
    out, spec, _ = small_library
    with LibraryStore(tmp_path / STORE_FILE) as store:
        build_library(spec, store, resolve=False)
    resolved, ipopt = _rows(out), _rows(tmp_path)
    assert all(r["converged"] for r in (*resolved.values(), *ipopt.values()))
    assert not any(r["status"] == STEP for r in ipopt.values())
    warm = [r for r in resolved.values() if r["warm_started"]]
    assert len(warm) == 3 and sum(r["status"] == STEP for r in warm) >= 2  # 8 nodes, +-0.02 m/s, +-0.01 s: measured 3 of 3
    for r in warm:  # a step not accepted says why, and IPOPT's status is stored
        assert (r["status"] == STEP) != r["message"].startswith("parametric step:"), (r["status"], r["message"])
    a, b = GaitLibrary.open(tmp_path), GaitLibrary.open(out)
    for key, r in resolved.items():
        assert r["cost"] == pytest.approx(ipopt[key]["cost"], rel=1e-5)
        assert r["max_violation"] < 1e-5
        np.testing.assert_allclose(b.lookup(speed=key[0], step_time=key[1]).q, a.lookup(speed=key[0], step_time=key[1]).q, atol=1e-4)


def test_solve_point_falls_back_to_ipopt_when_the_step_is_not_accepted(small_library):
    """A neighbour far off (0.28 -> 0.45 m/s, 0.19 -> 0.25 s): the step is not accepted (measured: the active set changes and
    GMRES does not converge), the row has IPOPT's status and the step's reason, and the gait is IPOPT's warm start's."""
    out, spec, _ = small_library
    far = (0.45, 0.25, 0.0, 0.0)
    wide = LibrarySpec(**{**SMALL, "speeds_m_s": (0.28, 0.45), "step_times_s": (0.19, 0.25)})
    near = (0.28, 0.19, 0.0, 0.0)
    with LibraryStore(out / STORE_FILE, readonly=True) as store:
        warm = store.solution(near)
    row = solve_point(wide.to_json(), far, warm, near)
    plain = solve_point(wide.to_json(), far, warm, None)
    assert row["converged"] and plain["converged"] and row["warm_started"]
    assert row["status"] == plain["status"] == "Solve_Succeeded" and row["message"].startswith("parametric step:"), row["message"]
    assert row["cost"] == pytest.approx(plain["cost"], rel=1e-5)
    np.testing.assert_allclose(unpack_arrays(row["solution"])["x"], unpack_arrays(plain["solution"])["x"], atol=1e-3)


def test_killed_resolved_build_resumes_without_resolve(tmp_path, capsys):
    """The solver choice is the build's, not the library's: a build killed with the re-solve resumes with --no-resolve."""
    args = ["library", "build", "--robot", "prototype17", "--speeds", "0.28,0.3,0.32", "--step-times", "0.2", "--nodes", "8", "--check-points", "0", "--out", str(tmp_path)]
    spec = LibrarySpec(**{**SMALL, "speeds_m_s": (0.28, 0.3, 0.32), "step_times_s": (0.2,)})
    seen = []

    def kill(row):
        seen.append(row)
        if len(seen) == 2:
            raise KeyboardInterrupt

    with LibraryStore(tmp_path / STORE_FILE) as store, pytest.raises(KeyboardInterrupt):
        build_library(spec, store, on_row=kill)
    assert len(_rows(tmp_path)) == 2
    assert main([*args, "--no-resolve"]) == 0
    rows = _rows(tmp_path)
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["points_resumed"] == 2 and m["points_this_run"] == 1 and m["gaits"] == 3
    last = next(r for k, r in rows.items() if k not in {(s["speed_m_s"], s["step_time_s"]) for s in seen})
    assert last["status"] != STEP and last["warm_started"]
    assert m["parametric_steps"] == sum(r["status"] == STEP for r in rows.values())
