"""Resolving ``package://NAME/path`` mesh references the way ROS tools do.

A package ``NAME`` is looked up, in order, in:

1. the directories given by the caller (``--package-path``), then ``ROS_PACKAGE_PATH``
   (``os.pathsep``-separated); each entry may be the package itself (its folder is
   called ``NAME``) or a folder that holds ``NAME``;
2. the folders above the model file (a file inside ``.../NAME/...`` finds ``NAME``);
3. the ``share`` folders of installed prefixes: ``AMENT_PREFIX_PATH``,
   ``CMAKE_PREFIX_PATH``, this Python's prefix, and the prefixes Python packages
   install share data under (``cmeel.prefix``, as example-robot-data does).
"""

from __future__ import annotations

import os
import site
import sys
from pathlib import Path
from typing import Iterable, Sequence


def _prefix_shares() -> list[Path]:
    prefixes: list[Path] = []
    for var in ("AMENT_PREFIX_PATH", "CMAKE_PREFIX_PATH"):
        prefixes += [Path(p) for p in os.environ.get(var, "").split(os.pathsep) if p]
    prefixes += [Path(sys.prefix)]
    for sp in [*site.getsitepackages(), site.getusersitepackages()]:
        prefixes.append(Path(sp) / "cmeel.prefix")
    return [p / "share" for p in prefixes]


def search_dirs(extra: Sequence[str | Path] = ()) -> list[Path]:
    """The folders searched for packages, in order (the caller's, then ``ROS_PACKAGE_PATH``)."""
    ros = [p for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    return [Path(p) for p in [*extra, *ros]]


def _candidates(name: str, model_path: Path, extra: Sequence[str | Path]) -> Iterable[Path]:
    for d in search_dirs(extra):
        yield d if d.name == name else d / name
    for parent in model_path.resolve().parents:
        if parent.name == name:
            yield parent
    for share in _prefix_shares():
        yield share / name


def resolve_uri(uri: str, model_path: Path, extra: Sequence[str | Path] = ()) -> Path | None:
    """The file a mesh reference names, or ``None`` if it is not found.

    Args:
        uri: ``package://NAME/rel``, ``file:///abs`` or a path relative to the model's folder.
        model_path: the model file (relative paths and the folder search start there).
        extra: package folders given by the user, searched first.
    """
    if uri.startswith("package://"):
        name, _, rel = uri[len("package://"):].partition("/")
        for root in _candidates(name, model_path, extra):
            if (root / rel).is_file():
                return root / rel
        return None
    local = uri[len("file://"):] if uri.startswith("file://") else uri
    p = Path(local) if Path(local).is_absolute() else model_path.parent / local
    return p if p.is_file() else None
