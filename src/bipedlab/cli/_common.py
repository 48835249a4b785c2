"""Pieces shared by the CLI commands: console, output folders, option checks, the report hook.

Checks every command gets without calling them (``bipedlab.cli.main`` applies them to the
options of every command, see ``docs/cli.md``): real-valued options must be finite, integer
options must fit in 64 bits, ``--seed`` must be in [0, 2^31 - 1], and an ``--out`` folder must
be a usable directory path (:func:`check_out_path`). :func:`check_option` checks one option
against a range, for ranges a command states itself.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from rich.console import Console

from bipedlab.bounds import Bound, check_number, interval
from bipedlab.exceptions import ConfigError, NumericalError

console = Console(stderr=False)
err_console = Console(stderr=True)

OUT_HELP = "Output folder (created); metrics.json and the run's files are written there."
ROBOT_HELP = "A built-in robot name (see `bipedlab robots`) or a path to a .urdf / .xml (MJCF) file."

NAME_MAX = 255
"""Longest file or folder name [bytes] (Linux, macOS, Windows)."""
PATH_MAX = 4096
"""Longest path [bytes] (Linux)."""


def check_option(value: Any, option: str, bound: Bound | None = None, **kwargs: Any) -> Any:
    """Return ``value`` if it lies in its range; ConfigError (exit 2) naming ``option``, value and range otherwise.

    Args:
        value: the option's value.
        option: its name as typed, e.g. ``"--stand-s"``.
        bound: the range; or give it as keywords of :func:`bipedlab.bounds.interval`
            (``gt=0, le=600, unit="s"``); neither: the default range of the name (docs/cli.md).

    Example:
        ``check_option(stand_s, "--stand-s", gt=0, le=600, unit="s")``
    """
    if bound is None and kwargs:
        bound = interval(**kwargs)
    return check_number(value, option, bound, what="option")


def check_out_path(path: str | os.PathLike, *, option: str = "--out", directory: bool = True) -> Path:
    """Return ``path`` if it can be the output folder (or file, ``directory=False``); ConfigError otherwise.

    Refused: an empty path, a NUL byte, a name over NAME_MAX bytes, a path over PATH_MAX bytes,
    an existing path of the wrong kind (a file for a folder, a folder for a file), and a path
    whose nearest existing ancestor is not a writable folder. Nothing is created.
    """
    p = check_path_name(path, option=option)
    if os.fspath(path).strip() == "":
        raise ConfigError(f"{option}: empty path (give a folder, e.g. {option or '--out'} out/run1)", field=option)
    _check_kind(p, option, directory)
    _check_ancestor(p, option)
    return p


def check_path_name(path: str | os.PathLike, *, option: str = "--out") -> Path:
    """Return ``path`` if it is a name the file system takes (no NUL, names <= NAME_MAX, path <= PATH_MAX bytes)."""
    text = os.fspath(path)
    if "\x00" in text:
        raise ConfigError(f"{option}: the path contains a NUL byte", field=option)
    raw = os.fsencode(text)
    if len(raw) > PATH_MAX:
        raise ConfigError(f"{option}: path of {len(raw)} bytes, longer than {PATH_MAX}", field=option)
    for part in Path(text).parts:
        if len(os.fsencode(part)) > NAME_MAX:
            raise ConfigError(f"{option}: the name {part[:40]!r}... has {len(os.fsencode(part))} bytes, more than {NAME_MAX}", field=option)
    return Path(text)


def _check_kind(p: Path, option: str, directory: bool) -> None:
    try:
        is_dir, exists = p.is_dir(), p.exists()
    except OSError as exc:
        raise ConfigError(f"{option}: {p}: {exc.strerror or exc}", field=option) from None
    if exists and directory and not is_dir:
        raise ConfigError(f"{option}: {p} exists and is not a folder", field=option)
    if exists and not directory and is_dir:
        raise ConfigError(f"{option}: {p} is a folder, expected a file name", field=option)
    if exists and is_dir and not os.access(p, os.W_OK | os.X_OK):
        raise ConfigError(f"{option}: the folder {p} is not writable", field=option)


def _check_ancestor(p: Path, option: str) -> None:
    anc = p.absolute() if p.is_dir() else p.absolute().parent  # an existing file: its folder must be writable
    while not anc.exists() and anc != anc.parent:
        if anc.is_symlink():  # a dangling link
            raise ConfigError(f"{option}: {anc} is a broken symbolic link", field=option)
        anc = anc.parent
    if not anc.is_dir():
        raise ConfigError(f"{option}: {anc} is not a folder, so {p} cannot be created", field=option)
    if not os.access(anc, os.W_OK | os.X_OK):
        raise ConfigError(f"{option}: cannot create {p}: the folder {anc} is not writable", field=option)


SIM_WARNINGS: list[str] = []
"""MuJoCo's warnings during this command (``bipedlab.cli.main`` routes them here)."""


def record_sim_warning(message: str) -> None:
    """Note a MuJoCo warning; one that calls the simulation unstable makes :func:`finish_run` exit 3."""
    if len(SIM_WARNINGS) < 100:
        SIM_WARNINGS.append(message)


def finish_run(out_dir: str | Path, *, report: bool = False) -> None:
    """End of a computing command: say where the results are; write the HTML report if asked.

    Raises:
        NumericalError: (exit 3) MuJoCo called the simulation unstable, or ``metrics.json`` lists metrics that came out NaN or inf
            (``nonfinite_metrics``): such a run never ends with exit 0.
    """
    out = Path(out_dir)
    unstable = [w for w in SIM_WARNINGS if "unstable" in w.lower() or "nan" in w.lower()]
    if unstable:
        raise NumericalError(f"MuJoCo reported an unstable simulation: {' '.join(unstable[0].split())} (see {out / 'warnings.log'})")
    bad = _nonfinite_in(out / "metrics.json")
    if bad:
        shown = ", ".join(bad[:6]) + (f" and {len(bad) - 6} more" if len(bad) > 6 else "")
        raise NumericalError(f"the run produced NaN or inf in {shown} (see {out / 'metrics.json'})", keys=bad)
    console.print(f"results: {out / 'metrics.json'}")
    if report:
        from bipedlab.report import write_report  # the report layer (HTML page per run)

        console.print(f"report: {write_report(out)}")


def _nonfinite_in(path: Path) -> list[str]:
    from bipedlab.outputs import NONFINITE_KEY

    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError, RecursionError):
        return []
    return list(data.get(NONFINITE_KEY) or []) if isinstance(data, dict) else []
