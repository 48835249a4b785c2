"""Finding robots by name (built-in) or by path (a user's URDF/MJCF file)."""

from __future__ import annotations

import functools
import importlib
import pkgutil
from pathlib import Path
from typing import Callable, Sequence

from bipedlab.exceptions import ConfigError, ModelError
from bipedlab.models.spec import RobotSpec


@functools.cache
def _factories() -> dict[str, Callable[[], RobotSpec]]:
    from bipedlab.models import robots

    found: dict[str, Callable[[], RobotSpec]] = {}
    for info in pkgutil.iter_modules(robots.__path__):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{robots.__name__}.{info.name}")
        found.update(getattr(module, "ROBOTS", {}))
    return found


def robot_names() -> list[str]:
    """Names of the built-in robots, sorted."""
    return sorted(_factories())


@functools.cache
def get_robot(name: str) -> RobotSpec:
    """The built-in robot ``name``.

    Raises:
        ConfigError: unknown name (lists the built-in ones).
    """
    try:
        factory = _factories()[name]
    except KeyError:
        raise ConfigError(f"unknown robot {name!r}; built-in robots: {', '.join(robot_names())}", field="robot") from None
    return factory()


def load_robot(name_or_path: str | Path, *, package_path: Sequence[str | Path] = ()) -> RobotSpec:
    """A built-in robot by name, or a robot read from a ``.urdf`` / ``.xml`` file.

    Args:
        name_or_path: a built-in robot's name or a file.
        package_path: folders searched first for ``package://`` meshes of a URDF.

    Raises:
        ConfigError: unknown robot name.
        ModelError: the file is missing or malformed (the message names the element).
    """
    text = str(name_or_path)
    looks_like_path = text.lower().endswith((".urdf", ".xml", ".mjcf")) or "/" in text or Path(text).exists()
    if not looks_like_path:
        return get_robot(text)
    path = Path(text)
    if not path.is_file():
        raise ModelError(f"robot file not found: {path}", element=str(path))
    from bipedlab.models.importers import import_robot_file  # file formats: issue "bring your own robot"

    return import_robot_file(path, package_path=package_path)
