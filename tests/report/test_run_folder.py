import json

import pytest

from bipedlab.exceptions import ConfigError
from bipedlab.report import load_run_folder


def test_reads_every_kind_of_file(full_run):
    run = load_run_folder(full_run)
    assert run.metrics["peak_torque_nm"] == pytest.approx(1.234567)
    assert run.experiment["comparison"][1]["agrees"] is False
    assert set(run.parameters) == {"params.json", "trajectory.json"}
    assert [p.name for p in run.images] == ["speed.png", "torque.png"]
    assert [p.name for p in run.tables] == ["requirements.csv"]
    assert [p.name for p in run.markdown] == ["selection.md"]
    assert [p.name for p in run.videos] == ["walk.mp4"]
    assert [p.name for p in run.series] == ["gait.npz"]
    assert [p.name for p in run.databases] == ["sweep.sqlite"]
    assert run.created is not None and run.problems == ()
    assert run.name == "ch3-drive-sizing"


def test_name_falls_back_to_the_folder(tmp_path):
    (tmp_path / "gait_run").mkdir()
    (tmp_path / "gait_run" / "metrics.json").write_text('{"cost": 1.0}')
    assert load_run_folder(tmp_path / "gait_run").name == "gait_run"


def test_missing_metrics_names_the_file(tmp_path):
    with pytest.raises(ConfigError, match=r"metrics\.json: not found") as info:
        load_run_folder(tmp_path)
    assert info.value.field == "metrics.json"


@pytest.mark.parametrize("text, reason", [("{oops", "corrupt metrics.json"), ("[1, 2]", "must hold a JSON object, found list"), (b"\xff\xfe", "corrupt")])
def test_corrupt_metrics_names_the_file(tmp_path, text, reason):
    path = tmp_path / "metrics.json"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    with pytest.raises(ConfigError, match=reason) as info:
        load_run_folder(tmp_path)
    assert str(path) in str(info.value)


def test_missing_folder(tmp_path):
    with pytest.raises(ConfigError, match="no such folder"):
        load_run_folder(tmp_path / "nope")


def test_unreadable_optional_json_is_listed_not_fatal(tmp_path):
    (tmp_path / "metrics.json").write_text(json.dumps({"a": 1}))
    (tmp_path / "experiment.json").write_text("[]")
    (tmp_path / "params.json").write_text("{broken")
    run = load_run_folder(tmp_path)
    assert run.experiment is None and run.parameters == {}
    assert {name for name, _ in run.problems} == {"experiment.json", "params.json"}
