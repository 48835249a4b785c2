"""Every example runs headless (so examples cannot drift from the API)."""

from __future__ import annotations

import runpy
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.py"))


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_example_runs_headless(path, tmp_path, monkeypatch):
    monkeypatch.setattr(sys, "argv", [str(path), "--headless", "--out", str(tmp_path)])
    runpy.run_path(str(path), run_name="__main__")
    assert (tmp_path / "metrics.json").is_file()
