"""Standing in MuJoCo under joint PD: the simplest closed loop on any robot.

Used by ``bipedlab balance`` (and by tests on user robots) to compare the
static criteria of the model with what the plant's contacts say.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from bipedlab.exceptions import ConfigError
from bipedlab.models.spec import RobotSpec, RootType
from bipedlab.balance.support import segment_margin, signed_distance, support_polygon
from bipedlab.models.transforms import rpy_to_matrix
from bipedlab.sim.contacts import contact_cop, total_contact_wrench
from bipedlab.sim.plant import build_plant


MAX_TILT_RAD = 0.35  # a trunk tilted further than this from its starting attitude, at any time, has fallen
SETTLED_TILT_RAD = 0.1  # ... and one that ends tilted more than this is falling (it did not stand)
DROP_FRACTION = 0.2  # a trunk that sank by more than this fraction of its starting height has fallen
COM_OUTSIDE_M = 0.01  # a CoM projection this far outside the soles means the robot is tipping over
KP_CAP = 0.1  # stiffness per joint at most KP_CAP M_jj / dt^2 (explicit stiffness stays stable)


def has_fallen(*, drop_m: float, start_height_m: float, tilt_max_rad: float, tilt_end_rad: float, com_margin_min_m: float) -> bool:
    """The one stood/fell rule of a standing run: fallen if the trunk sank by more than DROP_FRACTION of
    its starting height [m], tilted beyond MAX_TILT_RAD at any time or ended beyond SETTLED_TILT_RAD
    [rad] from its starting attitude, or the CoM left the soles by more than COM_OUTSIDE_M [m]
    (a point- or line-foot robot's CoM is never inside: its margin is the standard one, <= 0)."""
    return bool(
        not np.isfinite(drop_m) or drop_m > DROP_FRACTION * max(start_height_m, 1e-6)
        or not tilt_max_rad <= MAX_TILT_RAD or not tilt_end_rad <= SETTLED_TILT_RAD or com_margin_min_m < -COM_OUTSIDE_M
    )


@dataclass(frozen=True, kw_only=True)
class StandResult:
    """Outcome of a standing run.

    Attributes:
        t: sample times [s], shape (n,).
        cop: CoP from MuJoCo's contact forces on the floor [m], shape (n, 3).
        com: true CoM [m], shape (n, 3).
        base_drop_m: how far the trunk link sank [m] (positive = down).
        tilt_max_rad: largest tilt of the trunk link from its starting attitude [rad].
        tilt_end_rad: its tilt at the end [rad].
        com_margin_min_m: smallest signed distance of the CoM projection to the
            soles' support polygon [m] (positive inside).
        fell: :func:`has_fallen`.
    """

    t: np.ndarray
    cop: np.ndarray
    com: np.ndarray
    base_drop_m: float
    tilt_max_rad: float
    com_margin_min_m: float
    fell: bool
    tilt_end_rad: float = 0.0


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
    root_id = plant.model.body(spec.trunk or spec.root_link).id
    mujoco.mj_kinematics(plant.model, data)
    z0, R0 = float(data.xpos[root_id][2]), data.xmat[root_id].reshape(3, 3).copy()
    # Per-joint gains: kp through the motor, capped so that it stays stable at the time step for
    # light links (kp <= KP_CAP M_jj / dt^2, M_jj: joint-space inertia at the nominal pose); kd as
    # joint damping, which MuJoCo's implicit integrator takes without a stability limit (this
    # plant is the run's own copy).
    dt = plant.model.opt.timestep
    gains = []
    for n, a in plant.actuator_index.items():
        i, d = plant.joint_qpos_index[n], plant.joint_dof_index[n]
        m_jj = float(plant.model.dof_M0[d])
        plant.model.dof_damping[d] += kd
        gains.append((a, i, d, min(kp, KP_CAP * m_jj / dt**2), 0.0))
    steps = int(round(duration_s / plant.model.opt.timestep))
    weight = spec.mass * 9.81
    ts, cops, coms = [], [], []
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
            tilt = max(tilt, _tilt(R0, data.xmat[root_id]))
            margin = min(margin, _com_margin(plant, data))
    drop = z0 - float(data.xpos[root_id][2])
    tilt_end = _tilt(R0, data.xmat[root_id])
    tilt = max(tilt, tilt_end)
    fell = has_fallen(drop_m=drop, start_height_m=z0, tilt_max_rad=tilt, tilt_end_rad=tilt_end, com_margin_min_m=float(margin))
    return StandResult(
        t=np.array(ts), cop=np.array(cops).reshape(-1, 3), com=np.array(coms).reshape(-1, 3),
        base_drop_m=drop, tilt_max_rad=tilt, com_margin_min_m=float(margin), fell=fell, tilt_end_rad=tilt_end,
    )


def _tilt(R0: np.ndarray, xmat: np.ndarray) -> float:
    """Angle [rad] between the z axes of the starting attitude R0 and ``xmat`` (NaN-safe: NaN -> pi)."""
    c = float(np.asarray(xmat).reshape(3, 3)[:, 2] @ R0[:, 2])
    return float(np.arccos(np.clip(c, -1.0, 1.0))) if np.isfinite(c) else float(np.pi)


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
    if len(poly.vertices) == 2 and plant.spec.root is RootType.PLANAR:  # sagittal: the margin along the segment
        return float(segment_margin(poly, point)[0])
    return float(signed_distance(poly, point)[0])


def plant_rot(foot) -> np.ndarray:
    """Rotation of the foot's site in its link (the sole frame)."""
    return rpy_to_matrix(foot.rpy)
