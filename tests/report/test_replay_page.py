"""The replay's part of the page (bipedlab.report.replay, page.py): checks, viewers, messages."""

from __future__ import annotations

import base64
import gzip
import json
import re
import shutil

import numpy as np
import pytest

from bipedlab.exceptions import ConfigError
from bipedlab.report import load_run_folder, write_report
from bipedlab.report import replay as replay_module
from bipedlab.report.replay import load_replay, replay_files
from .replay_fixture import FRAMES, make_replay_run


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    return make_replay_run(tmp_path_factory.mktemp("page") / "run")


def test_the_page_carries_the_replay_arrays_exactly(run, tmp_path):
    folder = tmp_path / "run"
    shutil.copytree(run, folder)
    html = write_report(folder).read_text()
    head = json.loads(re.search(r'id="replay-0-head">(.*?)</script>', html).group(1))
    blob = gzip.decompress(base64.b64decode(re.search(r'id="replay-0-data">(.*?)</script>', html).group(1)))
    z = np.load(folder / "replay.npz")
    for name in ("body_pos", "body_quat", "com", "support", "forces", "geom_type"):
        spec = head["arrays"][name]
        got = np.frombuffer(blob, dtype=spec["dtype"], count=spec["length"], offset=spec["offset"])
        np.testing.assert_array_equal(got, z[name].astype(spec["dtype"]).ravel())
    main = html[: html.index("</main>")]
    assert head["frames"] == FRAMES and main.count('<div class="replay" ') == 1 and "OrbitControls" in html[len(main):]


def test_the_replay_file_is_not_plotted_as_a_time_series(run):
    folder = load_run_folder(run)
    assert [p.name for p in folder.replays] == ["replay.npz"] and [p.name for p in folder.series] == ["log.npz"]


def test_several_replays_are_several_viewers_in_order(run, tmp_path):
    folder = tmp_path / "run"
    shutil.copytree(run, folder)
    shutil.copyfile(folder / "replay.npz", folder / "replay_with_online.npz")
    shutil.copyfile(folder / "replay.npz", folder / "replay_without.npz")
    assert [p.name for p in replay_files(folder)] == ["replay.npz", "replay_with_online.npz", "replay_without.npz"]
    html = write_report(folder).read_text()
    main = html[: html.index("</main>")]
    assert re.findall(r'<div class="replay" data-replay="(replay-\d)"', main) == ["replay-0", "replay-1", "replay-2"]
    assert html.count("three.js Authors") <= 1 and html[len(main):].count("class ReplayViewer") == 1  # the scripts once


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda z: z.pop("body_quat"), "missing arrays body_quat"),
        (lambda z: z.update(body_pos=z["body_pos"][:-1]), "body_pos has shape"),
        (lambda z: z["body_pos"].__setitem__((3, 1, 0), np.nan), "body_pos is not finite"),
        (lambda z: z.update(geom_body=z["geom_body"] + 1000), "geom_body must name one of the"),
        (lambda z: z.update(com=z["com"][:, :2]), "com has shape"),
    ],
)
def test_bad_replays_are_named(run, tmp_path, change, message):
    z = dict(np.load(run / "replay.npz"))
    change(z)
    np.savez(tmp_path / "replay.npz", **z)
    with pytest.raises(ConfigError) as err:
        load_replay(tmp_path / "replay.npz")
    assert str(err.value).startswith("replay.npz: ") and message in str(err.value)


def test_a_replay_listed_but_missing_is_said(tmp_path):
    (tmp_path / "metrics.json").write_text("{}")
    (tmp_path / "experiment.json").write_text(json.dumps({"experiment": "ch5-walk", "files": ["log.npz", "replay.npz"]}))
    html = write_report(tmp_path).read_text()
    assert "replay.npz: listed in experiment.json but not in the folder" in html


def test_without_the_bundle_the_viewer_says_how_to_build_it(run, tmp_path, monkeypatch):
    folder = tmp_path / "run"
    shutil.copytree(run, folder)
    monkeypatch.setattr(replay_module, "THREE_BUNDLE", tmp_path / "nope.js")
    html = write_report(folder).read_text()
    assert "bash scripts/build-viewer.sh" in html and "OrbitControls" not in html


def test_videos_are_linked_when_the_page_would_pass_its_budget(make_run, tmp_path):
    from bipedlab.report import ReportParams

    folder = make_run(tmp_path / "run", sweep=False)
    full = write_report(folder).read_text()
    assert "embedded</figcaption>" in full
    budget = len(full.encode()) - (folder / "walk.mp4").stat().st_size // 2  # the rest fits, the video's data URI no longer
    linked = write_report(folder, ReportParams(page_max_bytes=budget)).read_text()
    assert '<source src="walk.mp4"' in linked and f"embedded, the page would pass {budget / 2**20:.0f} MB" in linked
    assert len(linked.encode()) <= budget


def test_raw_qpos_is_left_to_the_replay(run, tmp_path):
    folder = tmp_path / "run"
    shutil.copytree(run, folder)
    z = np.load(folder / "replay.npz")
    np.savez(folder / "log.npz", t=z["t"], qpos=z["qpos"], base_x=z["qpos"][:, 0])
    assert "qpos[" not in write_report(folder).read_text()
    (folder / "replay.npz").unlink()
    assert "qpos[" in write_report(folder).read_text()
