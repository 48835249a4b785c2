"""What both exports (URDF and MJCF) write alike: portable mesh paths and where the limits come from."""

from __future__ import annotations

import dataclasses
import os
import shutil
from pathlib import Path

from bipedlab.models.spec import RobotSpec


def mesh_path(file: str, mesh_dir: str | None) -> str:
    """``file`` relative to ``mesh_dir`` (the export's folder), or as it is without one."""
    if mesh_dir is None or not os.path.isabs(file):
        return file
    return os.path.relpath(file, os.path.abspath(mesh_dir))


def limit_comments(spec: RobotSpec) -> list[str]:
    """XML comments that say where the effort and velocity limits come from (the spec's notes), and which are unknown."""
    out = []
    for key in ("effort", "velocity"):
        note = spec.notes.get(f"{key}_limits")
        if note:
            out.append(f" {key} limits: {note} ".replace("--", "- -"))
    return out


def bundle_meshes(spec: RobotSpec, out_file: Path) -> RobotSpec:
    """Copy ``spec``'s mesh files into ``<stem>_meshes/`` beside ``out_file`` and return the spec pointing at the copies.

    The copies keep their paths below the mesh files' common folder (``assets/body.stl`` and
    ``assets/simplified_convex/body.stl`` stay apart). Written with ``mesh_dir = out_file``'s
    folder, the export and its meshes form one folder that can be moved or shared.
    """
    files = sorted({g.mesh for link in spec.links for g in link.geoms if g.mesh})
    if not files:
        return spec
    root = Path(os.path.commonpath([os.path.dirname(os.path.abspath(f)) for f in files]))
    target = out_file.parent / f"{out_file.stem}_meshes"
    moved = {}
    for f in files:
        dest = target / os.path.relpath(os.path.abspath(f), root)
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(f, dest)
        moved[f] = str(dest.resolve())
    links = tuple(
        dataclasses.replace(link, geoms=tuple(dataclasses.replace(g, mesh=moved[g.mesh]) if g.mesh else g for g in link.geoms))
        for link in spec.links
    )
    return dataclasses.replace(spec, links=links)
