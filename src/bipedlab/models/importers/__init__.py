"""Reading a user's robot (URDF or MJCF) into a :class:`~bipedlab.models.spec.RobotSpec`.

A model read from a file goes through the same spec as the built-in robots, so
it gets both views (URDF for Pinocchio, MJCF for MuJoCo) from one description
and passes the same checks. What a generic file cannot say (which links are
the feet, the sole rectangles, the F/T sensors, the leg joints in order, the
trunk, the nominal pose) comes from a mapping file beside the model,
``<model>.bipedlab.toml`` (see :mod:`bipedlab.models.importers.mapping`), or is
detected from names where they make it obvious.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

from bipedlab.exceptions import ModelError
from bipedlab.models.importers.inertia_bounds import InertiaBounds
from bipedlab.models.importers.mapping import apply_mapping, find_mapping_file, read_mapping
from bipedlab.models.importers.raw import RawRobot
from bipedlab.models.importers.size_bounds import check_file_size
from bipedlab.models.spec import RobotSpec

__all__ = ["import_robot_file", "RawRobot"]



def import_robot_file(path: str | Path, mapping_path: str | Path | None = None, *, package_path: Sequence[str | Path] = ()) -> RobotSpec:
    """Read a ``.urdf`` or MJCF ``.xml`` file (plus its mapping) into a spec.

    Args:
        path: the model file.
        mapping_path: a mapping file; default ``<stem>.bipedlab.toml`` beside the model, if any.
        package_path: folders searched first for ``package://`` meshes (then ``ROS_PACKAGE_PATH``,
            the model's own folders and installed packages' ``share`` folders).

    Raises:
        ModelError: unreadable or malformed file, naming the element.
    """
    p = Path(path)
    if not p.is_file():
        raise ModelError(f"robot file not found: {p}", element=str(p))
    check_file_size(p)
    mp = Path(mapping_path) if mapping_path is not None else find_mapping_file(p)
    mapping = read_mapping(mp) if mp is not None else {}
    if p.suffix.lower() == ".urdf":
        from bipedlab.models.importers.urdf_import import read_urdf

        raw = read_urdf(p, package_path, InertiaBounds.from_mapping(mapping))
    elif p.suffix.lower() in (".xml", ".mjcf"):
        from bipedlab.models.importers.mjcf_import import read_mjcf

        raw = read_mjcf(p)
    else:
        raise ModelError(f"{p.name}: unknown robot file type {p.suffix!r}; use .urdf or .xml (MJCF)", element=str(p))
    return apply_mapping(raw, mapping, source=p.name)
