"""The size bounds of a robot file (bipedlab.bounds): refused before the work grows with it."""

from __future__ import annotations

from pathlib import Path

from bipedlab.bounds import robot_file_bound
from bipedlab.exceptions import ModelError


def check_file_size(path: Path) -> None:
    """ModelError if the file is larger than the bound ``ROBOT_FILE_MAX_BYTES`` (naming it and how to lift it)."""
    limit, size = robot_file_bound("ROBOT_FILE_MAX_BYTES"), path.stat().st_size
    if size > limit:
        raise ModelError(
            f"{path.name}: {size} bytes, more than the bound ROBOT_FILE_MAX_BYTES = {limit} (set BIPEDLAB_ROBOT_FILE_MAX_BYTES to lift it)",
            element=str(path),
        )


def check_link_count(count: int, path: Path) -> None:
    """ModelError if a file has more links than the bound ``ROBOT_MAX_LINKS`` (naming it and how to lift it)."""
    limit = robot_file_bound("ROBOT_MAX_LINKS")
    if count > limit:
        raise ModelError(
            f"{path.name}: {count} links, more than the bound ROBOT_MAX_LINKS = {limit} (set BIPEDLAB_ROBOT_MAX_LINKS to lift it)",
            element=str(path),
        )
