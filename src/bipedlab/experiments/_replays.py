"""The replay files of the simulating experiments (``replay.npz``), made from the logs their loops keep.

One function per log layout: the thesis walk (:mod:`bipedlab.sim.walk_loop`), the DCM walk
(:mod:`bipedlab.sim.dcm_walk`), both of which log the plant's ``qpos`` at 100 Hz, and the knee
rig (:mod:`bipedlab.sim.knee_rig`), whose log has the drive angle and the gap.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bipedlab.sim.knee_rig import KneeRig, RigLog
from bipedlab.sim.plant import Plant
from bipedlab.sim.replay_log import REPLAY_FILE, write_replay

LOADED_N = 1.0
"""A sole's force sensor must read more than this [N] for its contact force to be drawn."""


def thesis_walk_replay(log: dict[str, np.ndarray], plant: Plant, out_dir: Path, *, title: str = "") -> Path | None:
    """``out_dir/replay.npz`` of a thesis walk (``WalkOutcome.log``); ``None`` when the log is empty.

    Contact forces are the soles' F/T sensors' normal forces at their CoPs (``fz``,
    ``cop_left``/``cop_right`` relative to the footprints ``feet``); the planned
    footsteps are the footprints, with the robot's sole size.
    """
    if len(log.get("t", ())) == 0:
        return None
    feet = sorted(plant.spec.feet, key=lambda f: f.side != "left")
    prints = log["feet"]  # (n, 2, 2): left, right footprint centres [m]
    points = np.concatenate([prints + np.stack([log["cop_left"], log["cop_right"]], axis=1), np.zeros(prints.shape[:2] + (1,))], axis=2)
    forces = np.zeros(points.shape)
    forces[..., 2] = log["fz"]
    forces[log["fz"] <= LOADED_N] = np.nan
    centres = np.unique(np.round(prints.reshape(-1, 2), 4), axis=0)
    hx, hy = feet[0].half_size
    footsteps = centres[:, None, :] + np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])[None]
    return write_replay(out_dir / REPLAY_FILE, plant.model, log["t"], log["qpos"], feet=feet, zmp=log["zmp"], force_points=points,
                        forces=forces, footsteps=footsteps, title=title)


def dcm_walk_replay(log: dict[str, np.ndarray], plant: Plant, out_dir: Path, *, title: str = "") -> Path | None:
    """``out_dir/replay.npz`` of a DCM walk (``DcmWalkOutcome.log``); ``None`` when the log is empty.

    The ZMP drawn is the true CoP of the contact forces (``cop_true``); the contact forces are each
    sole's total ground force at its contacts' CoP (``sole_force``, ``sole_cop``), drawn where loaded.
    """
    if len(log.get("t", ())) == 0:
        return None
    points = forces = None
    if "sole_force" in log and "sole_cop" in log:
        points = np.nan_to_num(log["sole_cop"], nan=0.0)
        forces = np.array(log["sole_force"], float)
        forces[~(log["sole_force"][..., 2] > LOADED_N)] = np.nan
    return write_replay(out_dir / REPLAY_FILE, plant.model, log["t"], log["qpos"], feet=plant.spec.feet, zmp=log["cop_true"], force_points=points,
                        forces=forces, title=title)


def knee_rig_replay(rig: KneeRig, log: RigLog, path: Path, *, title: str = "") -> Path:
    """The replay of a knee-rig run (the rig's pose from the logged drive angle and gap) at ``path``."""
    qpos = np.tile(rig.make_data().qpos, (len(log.t), 1))
    qpos[:, rig.plant.joint_qpos_index["l_knee"]] = log.theta_drive
    qpos[:, rig.plant.joint_qpos_index["l_knee_gap"]] = log.gap
    return write_replay(path, rig.model, log.t, qpos, title=title)
