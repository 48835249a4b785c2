"""SIGTERM and SIGHUP interrupt like Ctrl-C: exit 128 + N, metrics.json says interrupted, files whole (issue 20)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bipedlab import interrupts
from bipedlab.exceptions import Interrupted
from bipedlab.outputs import write_json


def _start(out: Path) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "bipedlab.cli.main", "experiment", "run", "ch5-knee-contact", "--out", str(out), "--set", "duration_s=60"]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for(out: Path, proc: subprocess.Popen, timeout_s: float = 120.0) -> None:
    t0 = time.monotonic()
    while not out.is_dir():  # the experiment creates it when it starts to run
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() - t0 < timeout_s
        time.sleep(0.05)
    time.sleep(1.0)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP])
def test_a_signal_keeps_what_was_finished(tmp_path, sig):
    out = tmp_path / "run"
    proc = _start(out)
    _wait_for(out, proc)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + sig, err
    assert "Traceback" not in err
    assert err.strip().splitlines()[-1].startswith(f"error: interrupted ({signal.Signals(sig).name}); what was finished is kept"), err
    assert json.loads((out / "metrics.json").read_text())["interrupted"] is True


def test_two_signals_leave_whole_files(tmp_path):
    out = tmp_path / "run"
    proc = _start(out)
    _wait_for(out, proc)
    proc.send_signal(signal.SIGTERM)
    time.sleep(0.3)
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 143 and "Traceback" not in err, err
    for f in out.glob("*.json"):
        json.loads(f.read_text())  # every JSON written is complete
    assert not list(out.glob(".*.tmp*")), "a temporary file was left behind"


# The long commands: each keeps what it finished on SIGTERM (what Ray and job schedulers send) and SIGINT.
LONG = {
    "walk": ["walk", "--steps", "40", "--no-video"],
    "walk-library": ["walk", "--gait-library", "{library}", "--robot", "prototype17", "--steps", "400", "--no-video"],
    "sweep-design": ["sweep", "design", "--masses", "10:20:4", "--speeds", "0.5", "--voltages", "42", "--workers", "1"],
    "library-build": ["library", "build", "--speeds", "0.2:0.4:3", "--step-times", "0.2", "--check-points", "0", "--workers", "1"],
}


@pytest.fixture(scope="module")
def gait_library():
    from tests.cli import fuzz

    return fuzz.fixtures({"library"})["library"]


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
@pytest.mark.parametrize("name", list(LONG))
def test_long_commands_keep_what_was_finished(tmp_path, name, sig, request):
    library = request.getfixturevalue("gait_library") if name == "walk-library" else None
    out = tmp_path / "run"
    argv = [str(library) if a == "{library}" else a for a in LONG[name]]
    proc = subprocess.Popen([sys.executable, "-m", "bipedlab.cli.main", *argv, "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for(out, proc)
    time.sleep(2.0)  # well into the loop
    assert proc.poll() is None, f"{name} ended before the signal"
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=300)
    assert "Traceback" not in err, err
    assert proc.returncode == 128 + sig, err
    assert err.strip().splitlines()[-1].startswith(f"error: interrupted ({signal.Signals(sig).name}); what was finished is kept"), err
    assert json.loads((out / "metrics.json").read_text())["interrupted"] is True


def test_a_signal_during_an_atomic_write_is_held_until_the_file_is_whole(tmp_path):
    previous = interrupts.install()
    try:
        target = tmp_path / "m.json"
        with pytest.raises(Interrupted) as info:
            with interrupts.deferred():
                signal.raise_signal(signal.SIGTERM)  # arrives "during" the write-out
                write_json(target, {"a": 1})
        assert info.value.signum == signal.SIGTERM and interrupts.exit_code() == 143
        assert json.loads(target.read_text()) == {"a": 1}
    finally:
        interrupts.restore(previous)


def test_terminate_as_interrupt_keeps_the_signal_outside_the_cli():
    """A sweep or library build called from Python: SIGTERM in the block is Interrupted(15) (exit 143), the previous
    handler comes back after it (it used to raise a bare KeyboardInterrupt: exit 130)."""
    before = signal.getsignal(signal.SIGTERM)
    with pytest.raises(Interrupted) as info:
        with interrupts.terminate_as_interrupt():
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(1.0)
    assert info.value.signum == signal.SIGTERM and interrupts.exit_code() == 143
    assert signal.getsignal(signal.SIGTERM) is before
