"""`bipedlab replay DIR`: write DIR/index.html with its 3D replay viewer and serve it locally."""

from __future__ import annotations

import errno
import functools
import http.server
import threading
from pathlib import Path
from typing import Optional

import typer

from bipedlab.cli._common import check_option, console

HOSTS = ("127.0.0.1", "localhost", "::1")


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    """Serves the folder's files; no request log on the terminal."""

    def log_message(self, format: str, *args: object) -> None:  # noqa: A002 (the base class's name)
        pass


def serve_folder(folder: Path, *, host: str, port: int) -> http.server.ThreadingHTTPServer:
    """An HTTP server of ``folder`` on ``host:port`` (0: a free port), not yet serving.

    Raises:
        ConfigError: the port is taken or cannot be bound.
    """
    from bipedlab.exceptions import ConfigError

    handler = functools.partial(_QuietHandler, directory=str(folder))
    server_type = http.server.ThreadingHTTPServer
    if ":" in host:
        server_type = type("Server6", (http.server.ThreadingHTTPServer,), {"address_family": __import__("socket").AF_INET6})
    try:
        return server_type((host, port), handler)
    except OSError as exc:
        why = "is in use" if exc.errno == errno.EADDRINUSE else f"cannot be bound ({exc.strerror})"
        raise ConfigError(f"--port {port} on {host} {why}; pick another port or 0 for a free one", field="port") from None


def replay(
    folder: Path = typer.Argument(..., help="An output folder of a simulating run (holds metrics.json and replay.npz)."),
    port: int = typer.Option(0, "--port", help="TCP port to serve on; 0 picks a free one."),
    host: str = typer.Option("127.0.0.1", "--host", help=f"Address to serve on, one of {', '.join(HOSTS)} (this machine only)."),
    serve_s: Optional[float] = typer.Option(None, "--serve-s", help="Stop serving after this long [s] (default: until Ctrl-C)."),
) -> None:
    """Write FOLDER/index.html (the run's report with its 3D replay) and serve it on this machine; prints the address.

    A missing or unreadable replay still gives the page, with the reason in place of the viewer (exit 0).
    Ctrl-C stops the server (exit 0).
    """
    from bipedlab.exceptions import ConfigError
    from bipedlab.report import ReportParams, write_report

    check_option(port, "--port", ge=0, le=65535)
    if host not in HOSTS:
        raise ConfigError(f"--host must be one of {', '.join(HOSTS)} (the page is served to this machine only), got {host!r}", field="host")
    if serve_s is not None:
        check_option(serve_s, "--serve-s", gt=0.0, le=1e6, unit="s")
    page = write_report(folder, ReportParams(replay_expected=True))
    server = serve_folder(folder, host=host, port=port)
    shown = f"[{host}]" if ":" in host else host
    console.print(f"replay: http://{shown}:{server.server_address[1]}/{page.name}", highlight=False, soft_wrap=True)
    console.print(f"serving {folder} (page {page}); Ctrl-C stops", highlight=False, soft_wrap=True)
    console.file.flush()
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        thread.join(serve_s)
    except KeyboardInterrupt:
        console.print("stopped")
    finally:
        server.shutdown()
        server.server_close()


def register(app: typer.Typer) -> None:
    app.command("replay")(replay)
