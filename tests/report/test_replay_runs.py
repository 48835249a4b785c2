"""A simulating command writes its replay: the thesis walk, one step (fast), through the CLI."""

from __future__ import annotations

import json

import numpy as np

from bipedlab.cli.main import main


def test_walk_writes_a_replay_that_the_report_shows(tmp_path, capsys):
    out = tmp_path / "walk"
    assert main(["walk", "--controller", "thesis", "--steps", "1", "--no-video", "--out", str(out), "--report"]) == 0
    capsys.readouterr()
    z, log = np.load(out / "replay.npz"), np.load(out / "log.npz")
    metrics = json.loads((out / "metrics.json").read_text())
    assert z["t"][-1] == log["t"][-1] and abs(z["t"][-1] - metrics["duration_s"]) < 0.02
    assert np.all(np.diff(z["t"])[:-1] >= 0.02 - 1e-9)  # at most 50 frames per second (and the last sample)
    k = np.searchsorted(log["t"], z["t"][len(z["t"]) // 2])
    np.testing.assert_allclose(z["qpos"][len(z["t"]) // 2], log["qpos"][k])
    np.testing.assert_allclose(z["zmp"][len(z["t"]) // 2, :2], log["zmp"][k], atol=1e-6)
    loaded = np.isfinite(z["forces"][..., 2])
    assert loaded.any(axis=0).all() and (z["forces"][..., 2][loaded] > 1.0).all()  # both soles carried weight
    assert len(z["footsteps"]) >= 3 and len(z["footprints"]) >= 3  # start stance and the step
    assert np.isfinite(z["support"][0]).all(axis=1).sum() >= 4  # standing: the polygon spans the soles
    html = (out / "index.html").read_text()
    assert '<div class="replay" data-replay="replay-0">' in html and "1-step LIPM walk" in html
