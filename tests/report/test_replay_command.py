"""`bipedlab replay DIR`: writes the page, serves it on this machine, prints the address; bad input."""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import urllib.request

import pytest

from bipedlab.cli.main import main
from .replay_fixture import make_replay_run


@pytest.fixture(scope="module")
def bare_run(tmp_path_factory):
    return make_replay_run(tmp_path_factory.mktemp("cmd") / "run", series=False)


def test_serves_the_page_and_stops_on_ctrl_c(bare_run, tmp_path):
    folder = tmp_path / "run"
    shutil.copytree(bare_run, folder)
    env = dict(os.environ, COLUMNS="300")
    proc = subprocess.Popen([sys.executable, "-m", "bipedlab.cli.main", "replay", str(folder)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        line = proc.stdout.readline().strip()
        assert line.startswith("replay: http://127.0.0.1:") and line.endswith("/index.html"), line
        with urllib.request.urlopen(line.split(" ", 1)[1], timeout=30) as reply:
            body = reply.read().decode()
            assert reply.status == 200
        assert 'class="replay" data-replay="replay-0"' in body and body == (folder / "index.html").read_text()
    finally:
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    assert "stopped" in out


def _run(args, capsys):
    code = main(["replay", *args, "--serve-s", "0.05"])
    return code, capsys.readouterr()


def test_missing_replay_gives_the_page_with_the_reason(tmp_path, capsys):
    (tmp_path / "metrics.json").write_text('{"fell": false}')
    code, out = _run([str(tmp_path)], capsys)
    assert code == 0 and "replay: http://127.0.0.1:" in out.out
    html = (tmp_path / "index.html").read_text()
    assert "The 3D replay cannot be shown: no replay file (replay.npz) in" in html and "OrbitControls" not in html


def test_corrupt_replay_gives_the_page_with_the_reason(bare_run, tmp_path, capsys):
    folder = tmp_path / "run"
    shutil.copytree(bare_run, folder)
    (folder / "replay.npz").write_bytes(b"\x00" * 100)
    code, out = _run([str(folder)], capsys)
    assert code == 0
    assert "The 3D replay cannot be shown: replay.npz: not readable as a replay file" in (folder / "index.html").read_text()


def test_a_replay_of_another_format_is_named(bare_run, tmp_path, capsys):
    import numpy as np

    folder = tmp_path / "run"
    shutil.copytree(bare_run, folder)
    np.savez(folder / "replay.npz", format=np.array("someone-else/2"), t=np.zeros(3))
    assert _run([str(folder)], capsys)[0] == 0
    assert "not a bipedlab replay (format &#x27;someone-else/2&#x27;" in (folder / "index.html").read_text()


def test_port_in_use_is_bad_input(bare_run, capsys):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(1)
        code, out = _run([str(bare_run), "--port", str(s.getsockname()[1])], capsys)
    assert code == 2 and out.err.startswith("error: --port ") and "is in use" in out.err and out.err.count("\n") == 1


@pytest.mark.parametrize(
    "args, message",
    [
        (["--port", "70000"], "--port"),
        (["--host", "0.0.0.0"], "--host must be one of 127.0.0.1, localhost, ::1"),
        (["--serve-s", "-1"], "--serve-s"),
    ],
)
def test_bad_options_exit_2_with_one_line(bare_run, capsys, args, message):
    code = main(["replay", str(bare_run), *args])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("error: ") and message in err and err.count("\n") == 1


def test_no_such_folder(tmp_path, capsys):
    code = main(["replay", str(tmp_path / "nope")])
    err = capsys.readouterr().err
    assert code == 2 and "no such folder" in err
