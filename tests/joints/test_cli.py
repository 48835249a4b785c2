"""`bipedlab joints ...` commands."""

from __future__ import annotations

from typer.testing import CliRunner

from bipedlab.cli.main import app, main

runner = CliRunner()


def test_layout_lists_the_five_boards():
    res = runner.invoke(app, ["joints", "layout", "prototype17"])
    assert res.exit_code == 0 and "5 boards" in res.stdout and "l_knee" in res.stdout


def test_firmware_test_runs_the_c_tests():
    res = runner.invoke(app, ["joints", "firmware-test"])
    assert res.exit_code == 0 and " passed, 0 failed" in res.stdout


def test_link_rejects_a_bad_board_count(capsys):
    assert main(["joints", "link", "--boards", "9", "--duration", "0.5"]) == 2
    assert "error: board_counts must be in 1..5" in capsys.readouterr().err


def test_link_writes_the_issue_metrics(tmp_path):
    import json

    assert main(["joints", "link", "--boards", "1", "--duration", "0.6", "--out", str(tmp_path)]) == 0
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["boards"] == 1 and m["board0_cycles"] > 0
    assert m["cycle_mean_ms"] == m["board0_cycle_mean_ms"] and m["cycle_mean_ms"] > 3.9  # the board's 4 ms clock
    assert m["cycle_var_ms2"] >= 0 and m["missed_cycles"] == m["board0_missed_cycles"] >= 0
