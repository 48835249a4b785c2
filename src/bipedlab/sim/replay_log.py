"""The replay file of a simulated run: the model and its trajectory, for the report's 3D viewer.

Every command that simulates writes ``DIR/replay.npz`` next to ``metrics.json``;
``bipedlab report DIR`` embeds it in the page as an interactive 3D viewer
(:mod:`bipedlab.report.replay`), ``bipedlab replay DIR`` serves that page.

Stable API (other packages call this; keep it compatible)::

    from bipedlab.sim.replay_log import REPLAY_FILE, write_replay

    write_replay(out_dir / REPLAY_FILE, plant.model, t, qpos, feet=plant.spec.feet,
                 zmp=zmp, force_points=cops, forces=forces)

Only ``path``, ``model``, ``t`` and ``qpos`` are required; everything drawn
from the pose alone (the bodies, the CoM, the support polygon and the actual
footprints of the ``feet``) is computed here, the rest (ZMP, contact forces,
planned footsteps) comes from the run's log when it has them.

The file is an ``.npz`` (numpy, no pickles) holding:

- ``format``: ``"bipedlab-replay/1"``; ``title``;
- the model: ``model_mjb`` (MuJoCo's binary model, exact, for the same MuJoCo
  version; empty when larger than :data:`MAX_MJB_BYTES`) and, version-independent, its visible geoms (``geom_*``: type,
  size, body, pose in the body, colour, mesh) and meshes (``mesh_vert``,
  ``mesh_face`` and the per-mesh ``mesh_vertadr``/``mesh_vertnum``/
  ``mesh_faceadr``/``mesh_facenum``), ``body_names``;
- the trajectory: ``t`` [s] (n,), ``qpos`` (n, nq) and the bodies' world
  poses ``body_pos`` (n, nbody, 3) [m], ``body_quat`` (n, nbody, 4) (w, x, y, z);
- overlays: ``com`` (n, 3) [m]; ``support`` (n, k, 2) [m], the support polygon
  per frame padded with NaN; ``footprints`` (m, 4, 3) [m] sole rectangles
  where a foot stood; and when given ``zmp`` (n, 3) [m], ``force_points``
  (n, c, 3) [m] with ``forces`` (n, c, 3) [N] (NaN: no force), ``footsteps``
  (s, 4, 3) [m] planned footsteps.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import mujoco
import numpy as np

from bipedlab.exceptions import ConfigError
from bipedlab.outputs import atomic_path

REPLAY_FILE = "replay.npz"
"""The replay's file name in an output folder."""
FORMAT = "bipedlab-replay/1"
"""Format tag stored in the file (``format``)."""
CONTACT_HEIGHT_M = 5e-3
"""A sole corner this close to the floor [m] counts as touching it (support polygon, footprints)."""
MAX_MJB_BYTES = 16 * 2**20
"""Largest binary model stored in the file [bytes]; a larger one (mesh-heavy robots: MuJoCo's mesh
acceleration data make OP3's 169 MB) is left out, ``model_mjb`` is then empty and the geoms and meshes remain."""
_VISIBLE_GROUPS = 3  # MuJoCo shows geom groups 0, 1 and 2 by default
_DRAWN_TYPES = {int(t) for t in (mujoco.mjtGeom.mjGEOM_PLANE, mujoco.mjtGeom.mjGEOM_SPHERE, mujoco.mjtGeom.mjGEOM_CAPSULE,
                                 mujoco.mjtGeom.mjGEOM_ELLIPSOID, mujoco.mjtGeom.mjGEOM_CYLINDER, mujoco.mjtGeom.mjGEOM_BOX,
                                 mujoco.mjtGeom.mjGEOM_MESH)}


def write_replay(
    path: str | Path,
    model: mujoco.MjModel,
    t: Any,
    qpos: Any,
    *,
    feet: Sequence[Any] = (),
    zmp: Any = None,
    force_points: Any = None,
    forces: Any = None,
    footsteps: Any = None,
    max_fps: float = 50.0,
    title: str = "",
) -> Path:
    """Write the replay file of a run (atomically, see :func:`bipedlab.outputs.atomic_path`).

    Frames closer than ``1 / max_fps`` to the previous kept one are dropped; rows
    whose ``qpos`` is not finite (a diverged simulation's last rows) end the replay there.

    Args:
        path: the file to write, normally ``out_dir / REPLAY_FILE``.
        model: the plant's compiled MuJoCo model.
        t: sample times [s], shape (n,), increasing.
        qpos: MuJoCo positions per sample, shape (n, model.nq).
        feet: the robot's feet (``RobotSpec.feet``: each with ``name`` = a site of
            ``model`` at the sole centre and ``half_size`` [m]); their soles give the
            support polygon and the footprints. Point feet are skipped.
        zmp: ZMP (or CoP) per sample [m], shape (n, 2) or (n, 3) (z = 0 when 2).
        force_points: points of application of contact forces [m], shape (n, c, 2|3).
        forces: the contact forces [N], shape (n, c, 3); NaN rows are not drawn.
        footsteps: planned footsteps as sole rectangles [m], shape (s, 4, 2|3).
        max_fps: most frames per second kept [1/s], > 0.
        title: shown above the viewer.

    Returns:
        ``path``.

    Raises:
        ConfigError: arrays of the wrong shape, times not increasing, or no finite frame.
    """
    t = np.asarray(t, dtype=float).reshape(-1)
    qpos = np.asarray(qpos, dtype=float)
    if qpos.ndim != 2 or qpos.shape != (len(t), model.nq):
        raise ConfigError(f"replay qpos must have shape ({len(t)}, {model.nq}) (samples, model.nq), got {qpos.shape}", field="qpos")
    if not max_fps > 0:
        raise ConfigError(f"replay max_fps must be > 0, got {max_fps}", field="max_fps")
    keep = _frames(t, qpos, max_fps)
    arrays: dict[str, np.ndarray] = {"format": np.array(FORMAT), "title": np.array(str(title)), "t": t[keep], "qpos": qpos[keep]}
    arrays |= _optional(len(t), keep, zmp=zmp, force_points=force_points, forces=forces)
    if footsteps is not None:
        arrays["footsteps"] = _points(np.asarray(footsteps, dtype=float), "footsteps", 3)
    arrays |= model_arrays(model)
    arrays |= _trajectory(model, arrays["qpos"], [f for f in feet if not getattr(f, "is_point", False)])
    path = Path(path)
    with atomic_path(path) as tmp:
        np.savez_compressed(tmp, **arrays)
    return path


def _frames(t: np.ndarray, qpos: np.ndarray, max_fps: float) -> np.ndarray:
    finite = np.isfinite(qpos).all(axis=1) & np.isfinite(t)
    n = int(np.argmin(finite)) if not finite.all() else len(t)
    if n == 0:
        raise ConfigError("replay has no finite frame (qpos or t is NaN/inf from the first sample)", field="qpos")
    if np.any(np.diff(t[:n]) <= 0):
        raise ConfigError("replay times t must be strictly increasing", field="t")
    keep, last = [], -np.inf
    for i in range(n):
        if t[i] - last >= 1.0 / max_fps - 1e-9 or i == n - 1:
            keep.append(i)
            last = t[i]
    return np.array(keep)


def _points(a: np.ndarray, name: str, ndim: int) -> np.ndarray:
    if a.ndim != ndim or a.shape[-1] not in (2, 3):
        raise ConfigError(f"replay {name} must have {ndim} axes, the last of size 2 or 3 [m], got shape {a.shape}", field=name)
    if a.shape[-1] == 2:
        a = np.concatenate([a, np.zeros(a.shape[:-1] + (1,))], axis=-1)
    return a.astype(np.float32)


def _optional(n: int, keep: np.ndarray, **given: Any) -> dict[str, np.ndarray]:
    out = {}
    for name, value in given.items():
        if value is None:
            continue
        a = np.asarray(value, dtype=float)
        if a.shape[:1] != (n,):
            raise ConfigError(f"replay {name} must have one row per sample ({n}), got shape {a.shape}", field=name)
        out[name] = a[keep] if name == "forces" else _points(a[keep], name, 2 if name == "zmp" else 3)
    if ("forces" in out) != ("force_points" in out) or ("forces" in out and out["forces"].shape != out["force_points"].shape):
        raise ConfigError("replay forces and force_points go together, both of shape (n, c, 3)", field="forces")
    if "forces" in out:
        out["forces"] = out["forces"].astype(np.float32)
    return out


def model_arrays(model: mujoco.MjModel) -> dict[str, np.ndarray]:
    """The model as arrays: ``model_mjb`` (exact) and the visible geoms and meshes (for any viewer)."""
    size = mujoco.mj_sizeModel(model)
    buffer = np.zeros(size if size <= MAX_MJB_BYTES else 0, dtype=np.uint8)
    if size <= MAX_MJB_BYTES:
        mujoco.mj_saveModel(model, None, buffer)
    g = [i for i in range(model.ngeom) if model.geom_group[i] < _VISIBLE_GROUPS and int(model.geom_type[i]) in _DRAWN_TYPES]
    g = [i for i in g if _rgba(model, i)[3] > 0]
    meshes = sorted({int(model.geom_dataid[i]) for i in g if model.geom_type[i] == mujoco.mjtGeom.mjGEOM_MESH})
    index = {m: k for k, m in enumerate(meshes)}
    verts, faces, vadr, vnum, fadr, fnum = [], [], [], [], [], []
    for m in meshes:
        va, vn, fa, fn = (int(x[m]) for x in (model.mesh_vertadr, model.mesh_vertnum, model.mesh_faceadr, model.mesh_facenum))
        vadr.append(sum(len(v) for v in verts))
        fadr.append(sum(len(f) for f in faces))
        verts.append(model.mesh_vert[va : va + vn])
        faces.append(model.mesh_face[fa : fa + fn])
        vnum.append(vn)
        fnum.append(fn)
    return {
        "model_mjb": buffer,
        "body_names": np.array([model.body(i).name for i in range(model.nbody)]),
        "geom_type": model.geom_type[g].astype(np.int32),
        "geom_size": model.geom_size[g].astype(np.float32),
        "geom_body": model.geom_bodyid[g].astype(np.int32),
        "geom_pos": model.geom_pos[g].astype(np.float32),
        "geom_quat": model.geom_quat[g].astype(np.float32),
        "geom_rgba": np.array([_rgba(model, i) for i in g], dtype=np.float32).reshape(-1, 4),
        "geom_mesh": np.array([index[int(model.geom_dataid[i])] if model.geom_type[i] == mujoco.mjtGeom.mjGEOM_MESH else -1 for i in g], dtype=np.int32),
        "mesh_vert": (np.concatenate(verts) if verts else np.zeros((0, 3))).astype(np.float32),
        "mesh_face": (np.concatenate(faces) if faces else np.zeros((0, 3))).astype(np.int32),
        "mesh_vertadr": np.array(vadr, dtype=np.int32), "mesh_vertnum": np.array(vnum, dtype=np.int32),
        "mesh_faceadr": np.array(fadr, dtype=np.int32), "mesh_facenum": np.array(fnum, dtype=np.int32),
    }


def _rgba(model: mujoco.MjModel, i: int) -> np.ndarray:
    mat = int(model.geom_matid[i])
    return np.array(model.mat_rgba[mat] if mat >= 0 else model.geom_rgba[i], dtype=float)


def _trajectory(model: mujoco.MjModel, qpos: np.ndarray, feet: list[Any]) -> dict[str, np.ndarray]:
    """Body poses, CoM, support polygons and footprints of each frame, from the pose alone."""
    from bipedlab.balance.support import support_polygon

    data = mujoco.MjData(model)
    n = len(qpos)
    pos, quat, com = np.zeros((n, model.nbody, 3)), np.zeros((n, model.nbody, 4)), np.zeros((n, 3))
    soles = np.zeros((n, len(feet), 4, 3))
    sites = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f.name) for f in feet]
    missing = [f.name for f, s in zip(feet, sites) if s < 0]
    if missing:
        raise ConfigError(f"replay feet {', '.join(missing)} are not sites of the model", field="feet")
    corners = [np.array([[sx * f.half_size[0], sy * f.half_size[1], 0.0] for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))]) for f in feet]
    for k in range(n):
        data.qpos[:] = qpos[k]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        pos[k], quat[k], com[k] = data.xpos, data.xquat, data.subtree_com[0]
        for j, s in enumerate(sites):
            soles[k, j] = data.site_xpos[s] + corners[j] @ data.site_xmat[s].reshape(3, 3).T
    down = (soles[..., 2].min(axis=2) < CONTACT_HEIGHT_M) if feet else np.zeros((n, 0), bool)
    polygons = [support_polygon(soles[k][down[k]].reshape(-1, 3)).vertices if down[k].any() else np.zeros((0, 2)) for k in range(n)]
    width = max([len(p) for p in polygons] + [1])
    support = np.full((n, width, 2), np.nan)
    for k, p in enumerate(polygons):
        support[k, : len(p)] = p
    return {"body_pos": pos.astype(np.float32), "body_quat": quat.astype(np.float32), "com": com.astype(np.float32),
            "support": support.astype(np.float32), "footprints": _footprints(soles, down)}


def _footprints(soles: np.ndarray, down: np.ndarray) -> np.ndarray:
    """The sole rectangle at the middle of each stretch of frames a foot stood on the floor: (m, 4, 3)."""
    prints = []
    for j in range(down.shape[1]):
        d = np.concatenate([[False], down[:, j], [False]]).astype(int)
        starts, ends = np.nonzero(np.diff(d) == 1)[0], np.nonzero(np.diff(d) == -1)[0]
        prints += [soles[(a + b - 1) // 2, j] for a, b in zip(starts, ends)]
    return np.array(prints, dtype=np.float32).reshape(-1, 4, 3)
