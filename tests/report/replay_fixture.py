"""A run folder with a replay, made by the real writer from a real plant (theta) moving in a scripted way.

The trunk moves forward and turns, every hinge swings, so the rendered pixels differ
frame to frame; ``log.npz`` gives plotly time series to hover.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from bipedlab.models import load_robot
from bipedlab.sim.plant import build_plant
from bipedlab.sim.replay_log import write_replay

DURATION_S = 2.0
FRAMES = 51


def make_replay_run(path: Path, *, robot: str = "theta", series: bool = True) -> Path:
    """A folder with ``metrics.json``, ``replay.npz`` and (``series``) ``log.npz``; returns it."""
    path.mkdir(parents=True, exist_ok=True)
    spec = load_robot(robot)
    plant = build_plant(spec)
    data = plant.make_data()
    m = plant.model
    t = np.linspace(0.0, DURATION_S, FRAMES)
    q = np.tile(data.qpos, (FRAMES, 1))
    lowest = min(float(data.site_xpos[m.site(f.name).id][2]) for f in spec.feet)
    q[:, 2] -= lowest
    q[:, 0] += 0.3 * t / DURATION_S
    yaw = 0.8 * t / DURATION_S
    q[:, 3], q[:, 6] = np.cos(yaw / 2), np.sin(yaw / 2)
    hinges = [int(m.jnt_qposadr[j]) for j in range(m.njnt) if m.jnt_type[j] == 3]
    q[:, hinges] += 0.35 * np.sin(2 * np.pi * t / DURATION_S)[:, None]
    feet = np.array([[data.site_xpos[m.site(f.name).id][:2] for f in spec.feet]] * FRAMES)
    forces = np.zeros((FRAMES, len(spec.feet), 3))
    forces[..., 2] = 120.0
    write_replay(path / "replay.npz", m, t, q, feet=spec.feet, zmp=q[:, :2], force_points=feet, forces=forces, max_fps=100, title=f"{robot} fixture")
    if series:
        np.savez(path / "log.npz", t=t, base_x=q[:, 0], yaw=yaw)
    (path / "metrics.json").write_text(json.dumps({"name": "replay-fixture", "robot": robot, "duration_s": DURATION_S}))
    return path
