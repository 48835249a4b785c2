"""Entry point of the ``bipedlab`` command.

Sub-commands live in :mod:`bipedlab.cli.commands`, one module per topic; each
module defines ``register(app: typer.Typer) -> None``. They are discovered here,
so adding a command means adding a module, not editing this file.

What every command gets from here (docs/cli.md):

- User errors (:class:`~bipedlab.exceptions.BipedlabError`) are printed as one
  ``error: ...`` line on stderr with the error's exit code (2 bad input,
  3 infeasible / not converged / NaN results); no traceback. A file with several
  problems gives one ``error:`` block: that line, then one indented line per problem.
- Option checks from the CLI's own definition (:func:`cli_command`): real
  options finite and in the default range of their name (``*_s`` a time in
  [0, 3600] s, ...), integers within 2^53, ``--seed`` in [0, 2^31 - 1], every path
  option a usable name, ``--out`` a folder that can be created.
- SIGINT, SIGTERM and SIGHUP interrupt alike (:mod:`bipedlab.interrupts`): exit
  128 + the signal number, and "kept" is said only if the run wrote its metrics.
- Library warnings (Python's and MuJoCo's) go to ``DIR/warnings.log`` of
  ``--out``, not before the ``error:`` line; a simulation MuJoCo calls unstable
  exits 3.
- A last-resort guard: any other exception prints ``error: internal error in
  <command>: <type>: <message>``, writes the traceback to ``DIR/crash.txt`` and
  exits 1.
"""

from __future__ import annotations

import importlib
import math
import os
import pkgutil
import signal
import sys
import tempfile
import time
import traceback
import warnings
from pathlib import Path
from typing import Any

import typer

from bipedlab import interrupts
from bipedlab.bounds import cli_bound, violation
from bipedlab.cli import _common
from bipedlab.exceptions import BipedlabError, ConfigError

app = typer.Typer(
    name="bipedlab",
    help="Design and control of small humanoid walking robots (Wollherr 2005) in MuJoCo.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,  # help texts carry units like [m] and [s]: not markup
)


def _register_commands() -> None:
    from bipedlab.cli import commands

    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda i: i.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        register = getattr(module, "register", None)
        if register is not None:
            register(app)


_register_commands()

_CLI: Any = None


def cli_command() -> Any:
    """The click command tree of ``bipedlab`` with the generic option checks applied (built once)."""
    global _CLI
    if _CLI is None:
        _CLI = typer.main.get_command(app)
        harden(_CLI)
    return _CLI


def harden(command: Any) -> None:
    """Add the generic checks to every option and argument of ``command`` and its sub-commands (in place)."""
    for param in command.params:
        _add_check(param)
    for sub in getattr(command, "commands", {}).values():
        harden(sub)


def _add_check(param: Any) -> None:
    """Wrap ``param.process_value`` (conversion) so that its result is checked (:func:`value_problem`)."""
    convert = param.process_value
    name = param.name or ""
    option = param.opts[0] if getattr(param, "opts", None) else name
    out_dir = name == "out" and (getattr(param, "help", "") or "").startswith(_common.OUT_HELP[:20])

    def process_value(ctx: Any, value: Any) -> Any:
        converted = convert(ctx, value)
        raws = value if isinstance(value, (list, tuple)) else [value]
        items = converted if isinstance(converted, (list, tuple)) else [converted]
        for raw, item in zip(raws, items):
            problem = value_problem(name, item, raw, out_dir=out_dir)
            if problem is not None:
                raise ConfigError(f"{option}: {problem}", field=name)
        return converted

    param.process_value = process_value


def value_problem(name: str, value: Any, raw: Any = None, *, out_dir: bool = False) -> str | None:
    """Why ``value`` (converted from ``raw``) cannot be the value of the option ``name``; None if it can.

    The generic rules only refuse what no command takes (the command's own checks give the
    precise range): a real must be finite and within :func:`bipedlab.bounds.cli_bound` of its name,
    an integer within 2^53, ``--seed`` in [0, 2^31 - 1]. Paths: a name the file system takes;
    ``--out``: also a folder (``out_dir``) or file that can be created.
    """
    if isinstance(value, bool) or value is None:
        return None
    if isinstance(value, float) and not math.isfinite(value):
        return f"`{name}` must be a finite number, got {value}"
    if isinstance(value, (int, float)):
        why = violation(value, cli_bound(name, value))
        return None if why is None else f"`{name}` = {why}"
    if isinstance(value, os.PathLike):
        text = os.fsdecode(raw) if isinstance(raw, (str, bytes, os.PathLike)) else os.fspath(value)
        try:
            if name == "out":
                _common.check_out_path(text, option="", directory=out_dir)
            else:
                _common.check_path_name(text, option="")
        except ConfigError as exc:
            return str(exc).removeprefix(": ")
    return None


def _usage_error(exc: Exception) -> int | None:
    """One ``error:`` line for a typer/click usage error; None if ``exc`` is not one."""
    if not (hasattr(exc, "format_message") and hasattr(exc, "exit_code")):
        return None
    if type(exc).__name__ == "NoArgsIsHelpError":  # `bipedlab` / a group without arguments: show help
        exc.show()  # type: ignore[attr-defined]
        return 0
    text = " ".join(str(exc.format_message()).split())  # type: ignore[attr-defined]
    typer.echo(f"error: {text} (see --help)", err=True)
    return int(exc.exit_code)  # type: ignore[attr-defined]


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the exit code (also used by tests).

    Every user error is one ``error: ...`` line on stderr: usage errors exit 2,
    bipedlab errors with their code (2 bad input, 3 infeasible/not converged),
    an interrupt 128 + the signal number, an unexpected exception 1 (see the module doc).
    """
    args = list(sys.argv[1:] if argv is None else argv)
    out = _out_arg(args)
    started = time.time()
    previous = interrupts.install()
    mujoco_previous = _route_mujoco_warnings()
    _common.SIM_WARNINGS.clear()
    try:
        with warnings.catch_warnings(record=True) as caught:
            rv = _run(args, out, started)
    finally:
        interrupts.restore(previous)
        _restore_mujoco_warnings(mujoco_previous)
    _log_warnings(caught, out)
    return rv


def _run(args: list[str], out: str | None, started: float) -> int:
    try:
        rv = cli_command().main(args=args, prog_name="bipedlab", standalone_mode=False)
    except SystemExit as exc:
        code = exc.code
        rv = code if isinstance(code, int) else (0 if code is None else 1)
    except BipedlabError as exc:
        typer.echo(_error_text(exc), err=True)
        return exc.exit_code
    except KeyboardInterrupt:
        rv = 130
    except OSError as exc:
        if exc.filename is None:
            return _internal_error(args, out, exc)
        typer.echo(f"error: {exc.strerror or exc}: {exc.filename}", err=True)
        return 2
    except Exception as exc:  # the last-resort guard
        code = _usage_error(exc)
        return _internal_error(args, out, exc) if code is None else code
    rv = rv if isinstance(rv, int) else 0
    if rv == 130:  # typer turns Ctrl-C (and our SIGTERM/SIGHUP) into exit 130
        rv = interrupts.exit_code(130)
        sig = interrupts.last_signal()
        what = f"interrupted ({signal.Signals(sig).name})" if sig is not None else "interrupted"
        if out is not None and _written_since(Path(out) / "metrics.json", started):
            typer.echo(f"error: {what}; what was finished is kept in {out} (metrics.json says interrupted)", err=True)
        else:
            typer.echo(f"error: {what}; nothing was written", err=True)
    return rv


BLOCK_LINES = 40
"""Most problem lines of an ``error:`` block (a file's every problem); the rest are counted."""


def _error_text(exc: BipedlabError) -> str:
    """``error: <first line>``; an error that reports several problems (ModelError.problems) adds them as an indented block."""
    lines = [ln.strip() for ln in str(exc).strip().splitlines() if ln.strip()] or [type(exc).__name__]
    head = f"error: {lines[0]}"
    if not getattr(exc, "problems", ()):
        return head
    rest = lines[1:]
    shown = [f"  {ln}" for ln in rest[:BLOCK_LINES]]
    if len(rest) > BLOCK_LINES:
        shown.append(f"  ... and {len(rest) - BLOCK_LINES} more")
    return "\n".join([head, *shown])


def _out_arg(args: list[str]) -> str | None:
    """The value of ``--out`` in ``args`` (None if absent)."""
    for i, a in enumerate(args):
        if a == "--out" and i + 1 < len(args):
            return args[i + 1]
        if a.startswith("--out="):
            return a[len("--out="):]
    return None


def _written_since(path: Path, t0: float) -> bool:
    try:
        return path.stat().st_mtime >= t0 - 1.0
    except OSError:
        return False


def _command_name(args: list[str]) -> str:
    cmd, names = cli_command(), []
    for a in args:
        sub = getattr(cmd, "commands", {}).get(a)
        if sub is None:
            break
        names.append(a)
        cmd = sub
    return " ".join(names) or "bipedlab"


def _internal_error(args: list[str], out: str | None, exc: BaseException) -> int:
    """The last-resort guard: one line, the traceback in DIR/crash.txt, exit 1."""
    text = " ".join(str(exc).split())[:300]
    crash = _write_crash(out, "".join(traceback.format_exception(type(exc), exc, exc.__traceback__)), args)
    where = f" (traceback in {crash})" if crash is not None else ""
    typer.echo(f"error: internal error in {_command_name(args)}: {type(exc).__name__}: {text}{where}", err=True)
    return 1


def _write_crash(out: str | None, tb: str, args: list[str]) -> Path | None:
    body = f"bipedlab {' '.join(args)}\n\n{tb}"
    candidates = []
    if out and Path(out).is_dir():  # never create --out here: it may be a file name, or the bad input itself
        candidates.append(lambda: Path(out))
    candidates.append(lambda: Path(tempfile.mkdtemp(prefix="bipedlab-crash-")))
    for make in candidates:
        try:
            folder = make()
            folder.mkdir(parents=True, exist_ok=True)
            path = folder / "crash.txt"
            path.write_text(body)
            return path
        except (OSError, ValueError):
            continue
    return None


def _route_mujoco_warnings() -> list:
    """MuJoCo's warnings as Python warnings (so into warnings.log, and no MUJOCO_LOG.TXT in the current folder)."""
    try:
        import mujoco
    except ImportError:  # pragma: no cover (mujoco is a dependency)
        return []
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(_mujoco_warning)
    return [previous]


def _restore_mujoco_warnings(previous: list) -> None:
    if previous:
        import mujoco

        mujoco.set_mju_user_warning(previous[0])


def _mujoco_warning(message: str) -> None:
    _common.record_sim_warning(str(message))
    warnings.warn(f"MuJoCo: {message}", RuntimeWarning, stacklevel=1)


def _log_warnings(caught: list[warnings.WarningMessage], out: str | None) -> None:
    """Write the warnings of the run to DIR/warnings.log; without a DIR, print them after everything else."""
    if not caught:
        return
    lines = [f"{w.category.__name__}: {w.message} ({w.filename}:{w.lineno})" for w in caught]
    folder = Path(out) if out else None
    if folder is not None and folder.is_dir():
        try:
            with open(folder / "warnings.log", "a") as fh:
                fh.write("\n".join(lines) + "\n")
            return
        except OSError:
            pass
    for line in lines[:20]:
        typer.echo(f"warning: {line}", err=True)


def _entry() -> None:
    code = main()
    for sig in interrupts.SIGNALS:  # the results are written: a late second Ctrl-C/SIGTERM must not turn the exit code into a kill
        signal.signal(sig, signal.SIG_IGN)
    sys.exit(code)


if __name__ == "__main__":
    _entry()
