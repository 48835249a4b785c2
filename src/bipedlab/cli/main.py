"""Entry point of the ``bipedlab`` command.

Sub-commands live in :mod:`bipedlab.cli.commands`, one module per topic; each
module defines ``register(app: typer.Typer) -> None``. They are discovered here,
so adding a command means adding a module, not editing this file.

User errors (:class:`~bipedlab.exceptions.BipedlabError`) are printed as one
``error: ...`` line on stderr with the error's exit code (2 bad input,
3 infeasible / not converged); no traceback.
"""

from __future__ import annotations

import importlib
import pkgutil
import sys

import typer

from bipedlab.exceptions import BipedlabError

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
    bipedlab errors with their code (2 bad input, 3 infeasible/not converged).
    """
    try:
        rv = app(args=argv, prog_name="bipedlab", standalone_mode=False)
    except SystemExit as exc:
        code = exc.code
        rv = code if isinstance(code, int) else (0 if code is None else 1)
    except BipedlabError as exc:
        text = str(exc).strip()
        msg = text.splitlines()[0] if text else type(exc).__name__
        typer.echo(f"error: {msg}", err=True)
        return exc.exit_code
    except (FileNotFoundError, FileExistsError, IsADirectoryError, NotADirectoryError, PermissionError) as exc:
        typer.echo(f"error: {exc.strerror}: {exc.filename}", err=True)
        return 2
    except KeyboardInterrupt:
        rv = 130
    except Exception as exc:
        code = _usage_error(exc)
        if code is None:
            raise
        return code
    rv = rv if isinstance(rv, int) else 0
    if rv == 130:  # typer turns Ctrl-C into exit 130
        typer.echo("error: interrupted; what was finished is kept in the output folder", err=True)
    return rv


def _entry() -> None:
    sys.exit(main())


if __name__ == "__main__":
    _entry()
