"""Mesh vertices for a robot's size and its soles (loaded with coal, Pinocchio's geometry library)."""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from bipedlab.exceptions import ModelError


def hull_points(points: np.ndarray) -> np.ndarray:
    """The convex hull's vertices of ``points`` (n, 3) (all of them if the hull is degenerate), read-only."""
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(pts) > 4:
        try:
            from scipy.spatial import ConvexHull

            pts = pts[ConvexHull(pts).vertices]
        except Exception:  # flat or degenerate mesh: keep every vertex  # noqa: BLE001
            pass
    pts = np.ascontiguousarray(pts)
    pts.setflags(write=False)
    return pts


@functools.lru_cache(maxsize=512)
def _load(path: str, scale: tuple[float, float, float]) -> np.ndarray:
    import coal

    try:
        bvh = coal.MeshLoader().load(path, np.asarray(scale, dtype=float))
        verts = np.asarray(bvh.vertices(), dtype=float)
    except Exception as exc:  # noqa: BLE001  (assimp's messages: unreadable or unknown format)
        raise ModelError(f"mesh {Path(path).name}: cannot read it ({' '.join(str(exc).split())[:200]})", element=path) from None
    if verts.size == 0 or not np.all(np.isfinite(verts)):
        raise ModelError(f"mesh {Path(path).name}: has no finite vertices", element=path)
    return hull_points(verts)


def mesh_points(path: Path, scale=(1.0, 1.0, 1.0)) -> np.ndarray:
    """Convex-hull vertices of the mesh file [m], scale applied, shape (n, 3), read-only.

    Raises:
        ModelError: the file cannot be read as a mesh.
    """
    return _load(str(Path(path).resolve()), tuple(float(s) for s in scale))  # type: ignore[arg-type]
