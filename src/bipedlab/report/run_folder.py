"""What a run folder holds, read once: :class:`RunFolder` and :func:`load_run_folder`."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from bipedlab.exceptions import ConfigError
from bipedlab.report.replay import replay_files

#: JSON files with a fixed role; every other ``*.json`` is shown as parameters.
RESERVED_JSON = ("metrics.json", "experiment.json")


@dataclass(frozen=True)
class RunFolder:
    """The contents of one output folder, sorted by kind.

    Attributes:
        path: the folder.
        metrics: the flat dict of ``metrics.json``.
        experiment: ``experiment.json`` (thesis experiments), or ``None``.
        parameters: every other top-level JSON file, by file name (e.g.
            ``trajectory.json``); unreadable ones are listed in ``problems``.
        images, tables, markdown, videos, series, databases: files by kind,
            sorted by name (``*.png``; ``*.csv``; ``*.md``; ``*.mp4``;
            ``*.npz``; ``*.sqlite`` / ``*.db``).
        replays: the 3D replay files (``replay.npz``, ``replay_*.npz``; not in ``series``).
        created: when ``metrics.json`` was written (UTC).
        problems: optional files that could not be read (file name, reason).
    """

    path: Path
    metrics: dict[str, Any]
    experiment: dict[str, Any] | None = None
    parameters: dict[str, Any] = field(default_factory=dict)
    images: tuple[Path, ...] = ()
    tables: tuple[Path, ...] = ()
    markdown: tuple[Path, ...] = ()
    videos: tuple[Path, ...] = ()
    series: tuple[Path, ...] = ()
    databases: tuple[Path, ...] = ()
    replays: tuple[Path, ...] = ()
    created: datetime | None = None
    problems: tuple[tuple[str, str], ...] = ()

    @property
    def name(self) -> str:
        """The run's name: the experiment's, else the ``metrics.json`` ``name``/``command``, else the folder's."""
        for source in (self.experiment or {}, self.metrics):
            for key in ("experiment", "name", "command"):
                if isinstance(source.get(key), str) and source[key]:
                    return source[key]
        return self.path.resolve().name


def _files(folder: Path, *suffixes: str) -> tuple[Path, ...]:
    return tuple(sorted(p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in suffixes))


def read_metrics_file(path: Path) -> dict[str, Any]:
    """Read and check ``metrics.json``.

    Raises:
        ConfigError: the file is missing, not JSON, or not a JSON object.
    """
    if not path.is_file():
        raise ConfigError(f"{path}: not found (is {path.parent} a bipedlab output folder?)", field="metrics.json")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: corrupt metrics.json ({exc})", field="metrics.json") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: metrics.json must hold a JSON object, found {type(data).__name__}", field="metrics.json")
    return data


def _read_optional_json(path: Path, problems: list[tuple[str, str]]) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError, OSError) as exc:
        problems.append((path.name, f"not readable as JSON ({exc})"))
        return None


def load_run_folder(out_dir: str | Path) -> RunFolder:
    """Read an output folder: ``metrics.json`` (required) and whatever else it holds.

    Args:
        out_dir: the folder a command wrote with ``--out``.

    Returns:
        The folder's contents. Optional files that cannot be read are skipped
        and listed in :attr:`RunFolder.problems`.

    Raises:
        ConfigError: the folder does not exist, or ``metrics.json`` is missing or corrupt.
    """
    folder = Path(out_dir)
    if not folder.is_dir():
        raise ConfigError(f"{folder}: no such folder", field="out_dir")
    metrics_path = folder / "metrics.json"
    metrics = read_metrics_file(metrics_path)
    problems: list[tuple[str, str]] = []
    experiment = None
    if (folder / "experiment.json").is_file():
        experiment = _read_optional_json(folder / "experiment.json", problems)
        if experiment is not None and not isinstance(experiment, dict):
            problems.append(("experiment.json", "not a JSON object"))
            experiment = None
    parameters = {}
    for path in _files(folder, ".json"):
        if path.name not in RESERVED_JSON:
            value = _read_optional_json(path, problems)
            if value is not None:
                parameters[path.name] = value
    replays = replay_files(folder)
    return RunFolder(
        path=folder,
        metrics=metrics,
        experiment=experiment,
        parameters=parameters,
        images=_files(folder, ".png", ".jpg", ".jpeg", ".svg"),
        tables=_files(folder, ".csv"),
        markdown=_files(folder, ".md"),
        videos=_files(folder, ".mp4", ".webm"),
        series=tuple(p for p in _files(folder, ".npz") if p not in replays),
        replays=replays,
        databases=_files(folder, ".sqlite", ".sqlite3", ".db"),
        created=datetime.fromtimestamp(metrics_path.stat().st_mtime, tz=timezone.utc),
        problems=tuple(problems),
    )
