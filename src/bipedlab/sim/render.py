"""Offscreen rendering of a plant with MuJoCo (EGL on headless machines)."""

from __future__ import annotations

import os

import mujoco
import numpy as np

from bipedlab.exceptions import BipedlabError

os.environ.setdefault("MUJOCO_GL", "egl")


def default_camera(model: mujoco.MjModel, data: mujoco.MjData, *, distance_scale: float = 2.8) -> mujoco.MjvCamera:
    """A free camera looking at the robot's CoM from the front-left."""
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    com = np.array(data.subtree_com[0])
    extent = float(np.ptp(data.xpos[1:, 2])) if model.nbody > 1 else 1.0
    cam.lookat[:] = com
    cam.distance = max(distance_scale * max(extent, 0.3), 1.0)
    cam.azimuth = 140.0
    cam.elevation = -12.0
    return cam


def render_frame(model: mujoco.MjModel, data: mujoco.MjData, *, width: int = 640, height: int = 480, camera: mujoco.MjvCamera | None = None) -> np.ndarray:
    """One RGB frame (height, width, 3) uint8."""
    try:
        renderer = mujoco.Renderer(model, height=height, width=width)
    except Exception as exc:  # no GL context
        raise BipedlabError(f"offscreen rendering failed ({exc}); set MUJOCO_GL=egl and install libegl1 / libgl1-mesa-dri") from None
    with renderer:
        renderer.update_scene(data, camera=camera or default_camera(model, data))
        return renderer.render().copy()
