import pytest

from bipedlab.exceptions import ConfigError
from bipedlab.report import write_report


def test_writes_index_html(tmp_path, make_run):
    folder = make_run(tmp_path / "run", video=False, sweep=False)
    path = write_report(folder)
    assert path == folder / "index.html" and path.read_text().startswith("<!DOCTYPE html>")
    assert not list(folder.glob(".index.html.tmp"))
    assert write_report(str(folder)) == path  # rewriting works, str accepted


def test_missing_metrics(tmp_path):
    with pytest.raises(ConfigError, match="metrics.json: not found"):
        write_report(tmp_path)
    assert not (tmp_path / "index.html").exists()
