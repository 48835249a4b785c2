import pytest

from bipedlab.cli.main import main


def test_report_command_writes_the_page(tmp_path, make_run, capsys):
    folder = make_run(tmp_path / "run", video=False)
    assert main(["report", str(folder), "--heatmap-aggregate", "max"]) == 0
    assert f"report: {folder / 'index.html'}" in capsys.readouterr().out.replace("\n", "")
    assert "max drive_mass_kg" in (folder / "index.html").read_text()


@pytest.mark.parametrize(
    "setup, args, message",
    [
        (None, [], "metrics.json: not found"),
        ("{bad", [], "corrupt metrics.json"),
        ('{"a": 1}', ["--heatmap-aggregate", "median"], "--heatmap-aggregate must be one of min, max, mean, got 'median'"),
        ('{"a": 1}', ["--video-embed-mb", "0"], "--video-embed-mb must be a finite number > 0, got 0"),
        ('{"a": 1}', ["--video-embed-mb", "nan"], "`video_embed_mb` must be a finite number, got nan"),
        ('{"a": 1}', ["--video-embed-mb", "inf"], "`video_embed_mb` must be a finite number, got inf"),
        ('{"a": 1}', ["--heatmap-x", "speed_m_s"], "heat-map x given, but"),
        ('[1, 2]', [], "metrics.json must hold a JSON object, found list"),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, setup, args, message):
    if setup is not None:
        (tmp_path / "metrics.json").write_text(setup)
    assert main(["report", str(tmp_path), *args]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and message in err and "\n" not in err
