"""The board emulator process: argument checks, start/stop/restart, no process left behind."""

from __future__ import annotations

import os
import subprocess

import pytest

from bipedlab.exceptions import ConfigError
from bipedlab.joints.emulator import BoardEmulator, emulator_binary


@pytest.mark.parametrize(
    "args, message",
    [
        (["--id", "abc"], "bad --id"),
        (["--id", "256"], "bad --id"),
        (["--cpr", "0"], "--cpr (> 0)"),
        (["--period-us", "4000x"], "--period-us"),
        (["--mode", "fast"], "--mode must be lockstep or realtime, got fast"),
        (["--id"], "option --id needs a value"),
        (["--speed", "1"], "unknown option --speed"),
    ],
)
def test_the_emulator_rejects_bad_arguments(args, message):
    proc = subprocess.run([str(emulator_binary()), *args], stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=5)
    assert proc.returncode == 2 and message in proc.stderr


def test_bad_board_id_is_a_config_error():
    with pytest.raises(ConfigError, match="board id 300 outside 0..255"):
        BoardEmulator(300)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def test_restart_is_a_new_process_and_close_leaves_none():
    emu = BoardEmulator(1).start()
    first = emu.pid
    emu.restart()
    second = emu.pid
    assert emu.running and second != first and not _alive(first) and emu.resets == 1
    emu.close()
    assert not emu.running and not _alive(second)
