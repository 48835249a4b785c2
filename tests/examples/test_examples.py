"""Every example runs headless (so examples cannot drift from the API) and does what it says."""

from __future__ import annotations

import json
import runpy
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.py"))

#: What each example's metrics.json must say; an example missing here fails the test.
EXPECTED = {
    "own_robot.py": lambda m: m["stood"] is True and m["dof"] == 13 and abs(m["mass_kg"] - 27.0) < 1e-9
    and abs(m["stand_drop_m"]) < 0.02 and [f["name"] for f in m["feet"]] == ["l_sole", "r_sole"] and {f["kind"] for f in m["feet"]} == {"sole"},
    "walking_theta.py": lambda m: m["steps_completed"] == 2 and m["fell"] is False and m["min_zmp_margin_m"] >= 0.0,
}


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_example_runs_headless(path, tmp_path, monkeypatch):
    monkeypatch.setattr(sys, "argv", [str(path), "--headless", "--out", str(tmp_path)])
    runpy.run_path(str(path), run_name="__main__")
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert path.name in EXPECTED, f"add the expected outcome of {path.name} to EXPECTED"
    assert EXPECTED[path.name](metrics), metrics


def test_examples_gallery_lists_every_example():
    gallery = (EXAMPLES[0].parent / "README.md").read_text()
    for path in EXAMPLES:
        assert f"`{path.name}`" in gallery, path.name
