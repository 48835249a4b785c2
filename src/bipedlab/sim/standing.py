"""Standing in MuJoCo under joint PD: the simplest closed loop on any robot.

Used by ``bipedlab balance`` (and by tests on user robots) to compare the
static criteria of the model with what the plant's contacts say.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from bipedlab.exceptions import ConfigError
from bipedlab.models.spec import RobotSpec
from bipedlab.balance.support import segment_margin, signed_distance, support_polygon
from bipedlab.models.transforms import rpy_to_matrix
from bipedlab.sim.contacts import contact_cop, total_contact_wrench
from bipedlab.sim.plant import build_plant


MAX_TILT_RAD = 0.35  # a root link tilted further than this has fallen (a standing robot stays near upright)
COM_OUTSIDE_M = 0.01  # a CoM projection this far outside the soles means the robot is tipping over


@dataclass(frozen=True, kw_only=True)
class StandResult:
    """Outcome of a standing run.

    Attributes:
        t: sample times [s], shape (n,).
        cop: CoP from MuJoCo's contact forces on the floor [m], shape (n, 3).
        com: true CoM [m], shape (n, 3).
        base_drop_m: how far the root link sank [m] (positive = down).
        tilt_max_rad: largest tilt of the root link from upright [rad].
        com_margin_min_m: smallest signed distance of the CoM projection to the
            soles' support polygon [m] (positive inside).
        fell: the root dropped by more than 20 % of its nominal height, tilted
            more than MAX_TILT_RAD, or the CoM left the soles by COM_OUTSIDE_M.
    """

    t: np.ndarray
    cop: np.ndarray
    com: np.ndarray
    base_drop_m: float
    tilt_max_rad: float
    com_margin_min_m: float
    fell: bool


def stand(spec: RobotSpec, *, duration_s: float = 1.0, kp: float | None = None, kd: float | None = None, sample_every: int = 10) -> StandResult:
    """Hold the nominal pose with joint PD for ``duration_s`` [s].

    Args:
        kp: proportional gain [N m/rad]; default 60 N m/rad per kg of robot (at least 300).
        kd: derivative gain [N m s/rad]; default kp / 30.
    """
    kp = max(300.0, 60.0 * spec.mass) if kp is None else kp
    kd = kp / 30.0 if kd is None else kd
    if not (duration_s > 0 and np.isfinite(duration_s)):
        raise ConfigError(f"`duration_s` must be > 0, got {duration_s}", field="duration_s")
    plant = build_plant(spec)
    data = plant.make_data()
    q0 = data.qpos.copy()
    z0 = float(data.xpos[plant.model.body(spec.root_link).id][2])
    # Per-joint gains, capped so that explicit PD stays stable at the time step for light links:
    # kd <= 0.5 M_jj / dt and kp <= 0.25 M_jj / dt^2 (M_jj: joint-space inertia at the nominal pose).
    dt = plant.model.opt.timestep
    gains = []
    for n, a in plant.actuator_index.items():
        i, d = plant.joint_qpos_index[n], plant.joint_dof_index[n]
        m_jj = float(plant.model.dof_M0[d])
        gains.append((a, i, d, min(kp, 0.25 * m_jj / dt**2), min(kd, 0.5 * m_jj / dt)))
    steps = int(round(duration_s / plant.model.opt.timestep))
    weight = spec.mass * 9.81
    ts, cops, coms = [], [], []
    root_id = plant.model.body(spec.root_link).id
    tilt, margin = 0.0, np.inf
    for k in range(steps):
        for a, i, d, kp_j, kd_j in gains:
            data.ctrl[a] = kp_j * (q0[i] - data.qpos[i]) - kd_j * data.qvel[d]
        mujoco.mj_step(plant.model, data)
        if k % sample_every == 0 and data.ncon and total_contact_wrench(plant, data)[0][2] > 0.01 * weight:
            ts.append(data.time)
            cops.append(contact_cop(plant, data))
            coms.append(data.subtree_com[0].copy())
        if k % sample_every == 0:
            tilt = max(tilt, float(np.arccos(np.clip(data.xmat[root_id][8], -1.0, 1.0))))
            margin = min(margin, _com_margin(plant, data))
    drop = z0 - float(data.xpos[root_id][2])
    fell = bool(drop > 0.2 * max(z0, 1e-6) or tilt > MAX_TILT_RAD or margin < -COM_OUTSIDE_M)
    return StandResult(
        t=np.array(ts), cop=np.array(cops).reshape(-1, 3), com=np.array(coms).reshape(-1, 3),
        base_drop_m=drop, tilt_max_rad=tilt, com_margin_min_m=float(margin), fell=fell,
    )


def _com_margin(plant, data: mujoco.MjData) -> float:
    """Signed distance [m] of the true CoM's ground projection to the soles' support polygon."""
    corners = []
    for foot in plant.spec.feet:
        site = data.site(foot.name)
        R = np.asarray(site.xmat).reshape(3, 3)
        local = foot.corners() - np.asarray(foot.pos)  # corners about the sole centre, link axes
        corners += [site.xpos + R @ (plant_rot(foot).T @ c) for c in local]
    poly = support_polygon(np.asarray(corners)[:, :2])
    point = data.subtree_com[0][None, :2]
    if len(poly.vertices) == 2:
        return float(segment_margin(poly, point)[0])
    return float(signed_distance(poly, point)[0])


def plant_rot(foot) -> np.ndarray:
    """Rotation of the foot's site in its link (the sole frame)."""
    return rpy_to_matrix(foot.rpy)
