r"""The fast walking controller: DCM pattern on a receding footstep plan, stabilizer, step adjustment, QP IK.

Beyond the thesis (``bipedlab walk --controller mpc``). Every control tick:

1. **Estimate** the base pose and velocity from the stance leg's encoders and its footprint
   (flat-foot assumption, as sec. 5.4.3; no IMU), then the CoM :math:`c`, its velocity and the
   DCM :math:`\xi = c + \dot c / \omega`.
2. **Adjust the step** (single support): the DCM predicted at touch-down,
   :math:`\xi_T = p_s + (\xi - p_s) e^{\omega (t_T - t)}`, is compared with the plan's; the
   remaining footsteps move by the difference, within the legs' reach and never across the
   stance sole; what the reach clips off is taken up by landing earlier (shorter single support).
3. **Replan** the bounded DCM of the footstep plan (:class:`~bipedlab.walking.dcm.DcmPlan`).
4. **Stabilize**: desired ZMP :math:`p_d = p_{ref} + (1 + k/\omega)(\xi - \xi_{ref})` clamped to
   the support, fed forward as the contact wrench of the joint torques (ankle CoP), and the
   DCM error fed back on the CoM target.
5. **Recover** (``recovery``): once the planned steps have landed, a DCM outside the support polygon (the
   soles shrunk by ``recovery_margin``) and moving out appends a step to the plan, swung by the foot whose
   landing catches the predicted DCM best, and placed at the capture point by the law of 2. (no plan offset);
   up to ``max_recovery_steps``, then the robot stands.
6. **Whole-body IK** (:class:`~bipedlab.walking.qp_ik.QpIk`): soles, CoM, trunk; swing foot on
   the minimum-jerk path of :func:`~bipedlab.walking.swing.swing_foot` to the adjusted footstep.

The output is a joint position/velocity target and a feed-forward torque per actuator; the
joint servo (PD, drive limits) is the plant's business (:mod:`bipedlab.sim.dcm_walk`).
"""

from __future__ import annotations

import math
from enum import Enum
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from bipedlab.balance.support import signed_distance, support_polygon
from bipedlab.dynamics.pinocchio_model import RobotModel
from bipedlab.exceptions import ConfigError
from bipedlab.units import GRAVITY_M_S2
from bipedlab.walking.contact_torques import contact_torques, foot_weights
from bipedlab.walking.dcm import DcmPlan
from bipedlab.walking.dcm_params import DcmWalkParams
from bipedlab.walking.dynamics_filter import cancelling_com_offset, multibody_zmp
from bipedlab.walking.equilibrium import foot_cop
from bipedlab.walking.footsteps import LEFT, RIGHT, Footstep, StepPlan, VelocityCommand, plan_footsteps
from bipedlab.walking.ik import LegModel, as_slice
from bipedlab.walking.qp_ik import IkTasks, PoseTarget, QpIk
from bipedlab.walking.realization import RealizationStats
from bipedlab.walking.stance_estimate import StanceEstimator, StanceInput
from bipedlab.walking.step_adjustment import beyond_band, landing_share, reachable, recovery_landing
from bipedlab.walking.swing import swing_foot, swing_height, swing_travel
from bipedlab.walking.wbc import InverseDynamicsQp, SwingTarget, WbcGains, WbcTargets

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
FZ_CONTACT_FRACTION = 0.15  # swing-foot normal force / weight that counts as touch-down
KNEE_SWITCH_S = 0.05  # time to move a clutch knee's drive across its gap (thesis sec. 5.4.3) [s]
COM_VELOCITY_FILTER_S = 0.02  # low-pass of the differenced CoM estimate [s]
DCM_FILTER_S = 0.01  # time constant of the DCM estimate's low-pass filter [s]
ID_CONTACT_FRACTION = 0.05  # inverse dynamics: a planned sole counts as loaded above this share of the weight
ID_CONTACT_HEIGHT_M = 0.003  # ... or, without a force sensor, below this estimated height [m]
LANDING_SPEED_M_S = 0.1  # a planned sole not yet down descends at this speed [m/s]
LANDING_DEADBAND = 0.3  # measured landing: errors within this share of the sole's half size (each axis) leave the plan as it is
LANDING_DEADBAND_RAD = 0.05  # ... and within this yaw [rad]
DCM_RATE_FILTER_S = 0.02  # low-pass of the differenced DCM estimate (the recovery test) [s]
RECOVERY_OUTWARD_M = 1e-3  # the DCM counts as moving out of the support when it would be this much farther out after a double support [m]


class WalkPhase(Enum):
    STAND = 0
    DOUBLE = 1
    SINGLE = 2
    DONE = 3


class DcmCommand(NamedTuple):
    """One control tick's output (joint targets in actuator order) and what the log needs."""

    q_des: np.ndarray
    v_des: np.ndarray
    tau_ff: np.ndarray
    phase: WalkPhase
    step: int
    support: int
    com: np.ndarray
    com_ref: np.ndarray
    dcm: np.ndarray
    dcm_ref: np.ndarray
    zmp_ref: np.ndarray
    zmp_des: np.ndarray
    base_pos: np.ndarray
    stiffness: np.ndarray  # per actuator, the share of the servo's PD gains to use (stance ankles compliant: their torque sets the CoP)
    swing: np.ndarray  # per actuator, True for the swing leg's joints (the servo keeps their gains within what their own inertia tolerates)
    torque_limit: np.ndarray  # per actuator [N m], inf but at loaded ankles: what keeps their sole's CoP inside it


def _rz(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _joint_axis(m: pin.Model, jid: int) -> np.ndarray:
    """The rotation axis of a revolute joint in its own frame (zero for other joints)."""
    name = m.joints[jid].shortname()
    for suffix, axis in (("RX", (1.0, 0.0, 0.0)), ("RY", (0.0, 1.0, 0.0)), ("RZ", (0.0, 0.0, 1.0))):
        if name.endswith(suffix):
            return np.array(axis)
    return np.asarray(getattr(m.joints[jid].extract(), "axis", np.zeros(3)), float)


def _wrap(angle: float) -> float:
    """``angle`` in (-pi, pi] [rad]."""
    return math.atan2(math.sin(angle), math.cos(angle))


def _yaw(R: np.ndarray) -> float:
    return math.atan2(R[1, 0], R[0, 0])


def _outside(corners: np.ndarray, point: np.ndarray) -> tuple[float, np.ndarray]:
    """How far ``point`` [m] lies outside the convex hull of ``corners`` (n, 2) [m] (<= 0: inside), and the hull's point
    nearest to it (``point`` itself inside)."""
    poly = support_polygon(corners)
    return -float(signed_distance(poly, point)), poly.nearest(point)


class DcmWalkingController:
    """DCM walking with step adjustment on any biped with two legs of 5 or 6 actuated joints.

    Args:
        robot: the controller's Pinocchio model.
        params: walk parameters (:meth:`DcmWalkParams.for_robot`).
        joint_names: order of the encoder readings. actuator_names: order of the commands.
        command: the velocity command. steps: touch-downs to make.
        footsteps: a given footstep list instead of the command's plan.
        dt: control period [s].
        motor_line: per joint name, a DC drive's (stall torque at its bus voltage [N m], no-load speed [rad/s]):
            the inverse dynamics keeps each joint's torque under its drive's line (thesis (B.9)).
    """

    def __init__(self, robot: RobotModel, params: DcmWalkParams, *, joint_names, actuator_names, command: VelocityCommand, steps: int,
                 footsteps: list[Footstep] | None = None, dt: float = 0.004, motor_line: dict[str, tuple[float, float]] | None = None) -> None:
        spec = robot.spec
        self.robot, self.params, self.command, self.n_steps, self.dt = robot, params, command, steps, dt
        an_set = set(actuator_names)
        legs_all = set(spec.legs.get("left", ())) | set(spec.legs.get("right", ()))
        free = tuple(j.name for j in spec.moving_joints() if j.actuated and j.name in an_set and j.name not in legs_all) if params.upper_body_momentum > 0 else ()
        self.legs = legs = LegModel.build(robot, free=free)
        self.joint_names = tuple(legs.leg_joints) + tuple(legs.free_joints)  # the IK's joints: legs, then the upper body it may move
        n_leg = len(legs.leg_joints)
        if n_leg not in (10, 12) or len(spec.legs["left"]) != len(spec.legs["right"]):
            raise ConfigError(f"robot {spec.name!r} has legs of {len(spec.legs['left'])} and {len(spec.legs['right'])} joints; the walk needs 5 or 6 per leg", field="robot")
        jn, an = list(joint_names), list(actuator_names)
        for n in legs.leg_joints:
            if n not in jn or n not in an:
                raise ConfigError(f"robot {spec.name!r}: leg joint {n!r} has no {'encoder' if n not in jn else 'actuator'}", field="robot")
        for n in legs.free_joints:
            if n not in jn:
                raise ConfigError(f"robot {spec.name!r}: joint {n!r} has no encoder", field="robot")
        self._enc = np.array([jn.index(n) for n in self.joint_names])
        # a clutch knee (thesis sec. 5.2): a passive ``<joint>_gap`` joint in series; the IK's angle is the shank's,
        # the encoder adds the gap, and the drive is held with the gap closed on its extension stop (+gap)
        gap_of = {j.name[: -len("_gap")]: j for j in spec.joints if j.name.endswith("_gap") and not j.actuated}
        self._gap_idx = np.array([i for i, n in enumerate(self.joint_names) if n in gap_of], dtype=int)
        self._gap_enc = np.array([jn.index(self.joint_names[i] + "_gap") for i in self._gap_idx], dtype=int)
        self._gap = np.array([gap_of[self.joint_names[i]].upper for i in self._gap_idx])
        self._act_leg = np.array([an.index(n) for n in legs.leg_joints])
        self._act_j = np.array([an.index(n) for n in self.joint_names])
        nominal = spec.nominal_q()
        self._other_act = np.array([i for i, n in enumerate(an) if n not in self.joint_names], dtype=int)
        self._other_ref = np.array([nominal.get(an[i], 0.0) for i in self._other_act])
        self.n_act = len(an)
        feet = {f.side: f for f in spec.feet}
        self.half = [np.array(feet["left"].half_size), np.array(feet["right"].half_size)]
        vlim = np.array([spec.joint(n).velocity_limit or np.inf for n in self.joint_names], float)
        # with the upper body free the trunk task holds the base (pelvis), and the upper body may turn against the swing leg
        self._trunk_frame = None if free else spec.trunk
        self.ik = QpIk(legs, trunk_frame=self._trunk_frame, nominal=np.array([nominal[n] for n in self.joint_names]), velocity_limit=vlim, dt=dt,
                       momentum_weight=params.upper_body_momentum)
        self.model, self.data = legs.model, legs.model.createData()
        self.mass = float(pin.computeTotalMass(self.model))
        self._vi = as_slice(legs.joint_v_index)
        self._q = pin.neutral(self.model)
        self._v = np.zeros(self.model.nv)
        self._a = np.zeros(self.model.nv)
        self.footsteps_given = footsteps
        n_side = n_leg // 2
        # the two distal joints of each leg (ankle pitch and roll), left then right, in actuator order
        self._ankles = np.array([self._act_leg[i] for side in (0, 1) for i in (side * n_side + n_side - 2, side * n_side + n_side - 1)])
        self._stiffness_all = np.ones(len(an))
        self._act_side = (self._act_leg[:n_side], self._act_leg[n_side:])
        self._ankle_axes = self._ankle_joint_axes(n_side)
        self._torque_limit = np.full(len(an), np.inf)
        self._left_share = 0.5
        self.stance = StanceEstimator(legs, imu_frame=spec.imu)
        self._sole_z = np.zeros(2)  # both soles' estimated heights [m], by the last estimate
        self._delta: tuple[int, float, np.ndarray] | None = None  # (step, start time, (n, 2) CoM offsets)
        self._preview_data = self.model.createData()
        self.wbc = None
        if params.inverse_dynamics:  # the legs, and the upper body free to take up the swing legs' moment about the vertical
            upper = tuple(j.name for j in spec.moving_joints() if j.actuated and j.name in an_set and j.name in jn and j.name not in legs_all)
            self.id_legs = LegModel.build(robot, free=upper)
            names = tuple(self.id_legs.leg_joints) + tuple(self.id_legs.free_joints)
            effort = np.array([spec.joint(n).effort_limit or np.inf for n in names], float)
            vmax = np.array([spec.joint(n).velocity_limit or np.inf for n in names], float)
            line = None
            if motor_line:
                line = (np.array([motor_line.get(n, (np.inf, np.inf))[0] for n in names], float), np.array([motor_line.get(n, (np.inf, np.inf))[1] for n in names], float))
            self.wbc = InverseDynamicsQp(self.id_legs, sole_half_sizes=self.half, effort_limit=effort, velocity_limit=vmax, dt=dt,
                                         trunk_frame=None if upper else spec.trunk, motor_line=line, gains=WbcGains(com_xy_hard=params.id_com_hard, wrench_cone=params.id_wrench_cone))
            self._id_enc_free = np.array([jn.index(n) for n in self.id_legs.free_joints], dtype=int)
            self._id_act = np.array([an.index(n) for n in names], dtype=int)
            self._id_free_ref = np.array([nominal.get(n, 0.0) for n in self.id_legs.free_joints])
            self._id_loaded = [True, True]  # per sole: loaded, as the inverse dynamics counts it
            self._id_q = pin.neutral(self.id_legs.model)
            self._id_v = np.zeros(self.id_legs.model.nv)

    # --- setup ------------------------------------------------------------
    def initial_feet(self) -> tuple[Footstep, Footstep]:
        w = 0.5 * self.params.foot_spacing_m
        return Footstep(LEFT, 0.0, w, 0.0), Footstep(1, 0.0, -w, 0.0)

    def standing_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Base position [m] and leg angles [rad] of the start pose (CoM at its walking height over the feet).

        Raises:
            ConfigError: the legs cannot reach the CoM height with the soles flat.
        """
        p = self.params
        lf, rf = self.initial_feet()
        ik = QpIk(self.legs, trunk_frame=self._trunk_frame, nominal=self.ik.nominal, dt=1.0, posture_weight=1e-7)
        q0 = self.legs.q_of([0.0, 0.0, p.com_height_m], np.eye(3), self._bent_knees(self.ik.nominal))
        ik.reset(q0)
        tasks = IkTasks(feet=(PoseTarget(np.array([lf.x, lf.y, 0.0]), np.eye(3)), PoseTarget(np.array([rf.x, rf.y, 0.0]), np.eye(3))),
                        com=np.array([0.0, 0.0, p.com_height_m]), trunk_rot=np.eye(3))
        legs = ik.solve(tasks, iterations=200)
        err = self._stance_error(ik.q, tasks)  # the soles and the CoM must be met; the trunk may lean a little (a 5-joint leg's
        if not err < 1e-4:                    # soles and a level trunk are one constraint too many)
            raise ConfigError(f"robot {self.robot.spec.name!r} cannot stand with the soles {p.foot_spacing_m:.3f} m apart and the CoM at com_height_m = {p.com_height_m:.3f} m "
                              f"(standing IK: soles and CoM off by {err:.2g}); lower com_height_m (--set com_height_m=...)", field="com_height_m")
        return ik.q[:3].copy(), legs

    def _stance_error(self, q: np.ndarray, tasks: IkTasks) -> float:
        """Largest error of the soles' poses [m, rad] and the CoM [m] at ``q`` against ``tasks``."""
        m, d = self.model, self.model.createData()
        pin.framesForwardKinematics(m, d, q)
        errs = [np.linalg.norm(pin.centerOfMass(m, d, q) - tasks.com)]
        for fid, target in zip(self.legs.foot_frames, tasks.feet):
            M = d.oMf[fid]
            errs += [np.linalg.norm(M.translation - target.pos), np.linalg.norm(pin.log3(M.rotation.T @ target.rot))]
        return float(max(errs))

    def _ankle_joint_axes(self, n_side: int) -> tuple[list[tuple[int, int]], list[tuple[int, int]]]:
        """Per side, (actuator index, 1 for pitch / 0 for roll) of the leg's last two joints whose axes lie along y or x."""
        m, d = self.model, self.model.createData()
        pin.forwardKinematics(m, d, self.legs.q_of(np.zeros(3), np.eye(3), np.zeros(len(self.legs.q_index))))
        out: tuple[list, list] = ([], [])
        for side in (0, 1):
            for i in (side * n_side + n_side - 2, side * n_side + n_side - 1):
                jid = m.getJointId(self.legs.leg_joints[i])
                axis = d.oMi[jid].rotation @ _joint_axis(m, jid)
                if abs(axis[1]) > 0.7:
                    out[side].append((int(self._act_leg[i]), 1))
                elif abs(axis[0]) > 0.7:
                    out[side].append((int(self._act_leg[i]), 0))
        return out

    def _bent_knees(self, joints: np.ndarray, bend: float = 0.5) -> np.ndarray:
        """``joints`` with each straight knee bent forward by ``bend`` [rad] (the standing IK starts off the stretched-leg singularity).

        The knee is the leg joint between hip and ankle pitch whose rotation moves the sole most; forward is the
        sign that moves the sole backwards (a human knee), found on the model, so no joint naming is assumed.
        """
        m, d = self.model, self.model.createData()
        q = self.legs.q_of(np.zeros(3), np.eye(3), joints)
        out = np.array(joints, float)
        n = len(self.legs.leg_joints) // 2
        for side, fid in enumerate(self.legs.foot_frames):
            base = self._foot_at(m, d, q, fid)
            best = None
            for i in range(side * n + 1, side * n + n - 1):  # not the first (hip yaw) nor the last (ankle); of the rest, the one farthest from hip and sole
                jid = m.getJointId(self.legs.leg_joints[i])
                axis = d.oMi[jid].rotation @ _joint_axis(m, jid)
                if abs(axis[1]) < 0.9:  # the knee turns about the lateral axis
                    continue
                dist = min(np.linalg.norm(d.oMi[jid].translation - d.oMi[m.getJointId(self.legs.leg_joints[side * n])].translation),
                           np.linalg.norm(d.oMi[jid].translation - base))
                if best is None or dist > best[0]:  # of those, the one farthest from both hip and sole
                    best = (dist, i)
            if best is None:
                continue
            i = best[1]
            q2 = q.copy()
            q2[self.legs.q_index[i]] += 0.05
            move = self._foot_at(m, d, q2, fid) - base
            if abs(out[i]) < 0.1:  # straight: bend it
                out[i] += bend * (1.0 if move[0] < 0 else -1.0)
        return out

    @staticmethod
    def _foot_at(m, d, q, fid) -> np.ndarray:
        pin.framesForwardKinematics(m, d, q)
        return d.oMf[fid].translation.copy()

    def reset(self, t: float) -> None:
        p = self.params
        pos, legs = self.standing_pose()
        self.ik.nominal = legs.copy()  # the posture task holds the walk's own standing pose
        q = self.legs.q_of(pos, np.eye(3), legs)
        self.ik.reset(q)
        start = self.initial_feet()
        steps = self.footsteps_given or plan_footsteps(self.command, self.n_steps, start=start, spacing_m=p.foot_spacing_m, period_s=p.step_period_s,
                                                                  ramp_steps=p.ramp_steps)
        self.plan = StepPlan.timed(start, steps, t0=t, shift_s=p.shift_s, single_support_s=p.single_support_s, double_support_s=p.double_support_s, stop_s=p.stop_s)
        self.n_planned = len(steps)  # the plan's own steps; recovery steps come after them
        self._replan()
        pin.centerOfMass(self.model, self.data, q)
        self.com_ref = self.data.com[0][:2].copy()
        self.footprint = [self._pose_of(start[0]), self._pose_of(start[1])]
        self._footprint_step = [start[0], start[1]]  # the footstep each footprint was recorded for
        self.base_pos, self.base_rot = pos.copy(), np.eye(3)
        self.q_des_prev = legs.copy()
        self._swing_from: tuple | None = None  # (step, virtual start xy, landing xy, ss start, ss end) of the swing reference
        self.touchdowns = 0
        self.phase = WalkPhase.STAND
        self.t_last = t
        self._k_done = -1
        self.xi = None
        self._xi_rate = np.zeros(2)
        self._preview_motion: tuple[float, list[np.ndarray]] | None = None
        self._com_prev = self._ref_prev = None
        self._ref_est: int | None = None  # the sole the estimate went through last tick
        self._vcom_fd = np.zeros(2)
        self._adj = None  # (step, the DCM plan as it began, its landing then) for step adjustment
        self._knee_mode = np.ones(len(self._gap_idx))  # clutch knees standing: extension
        self._id_loaded = [True, True]
        # per sole: its last early touch-down (step, its planned single support's start and end, the touch-down, when
        # the reference reaches the floor [s])
        self._landing: list[tuple[int, float, float, float, float] | None] = [None, None]
        self._xi_int = np.zeros(2)
        self._p_des_prev = self.com_ref.copy()
        self.realization = RealizationStats()  # how well the inverse dynamics realizes the DCM law (metrics qp_*)

    def _pose_of(self, step: Footstep) -> PoseTarget:
        return PoseTarget(np.array([step.x, step.y, 0.0]), _rz(step.yaw))

    def _replan(self) -> None:
        self.dcm_plan = DcmPlan(self.plan.zmp_segments(), self.params.omega)

    # --- the tick -----------------------------------------------------------
    def step(self, t: float, sensors) -> DcmCommand:
        p, plan = self.params, self.plan
        leg_q = sensors.joint_pos[self._enc]
        leg_v = sensors.joint_vel[self._enc]
        if len(self._gap_idx):  # shank angle = drive + gap
            leg_q = leg_q.copy()
            leg_q[self._gap_idx] += sensors.joint_pos[self._gap_enc]
            leg_v = leg_v.copy()
            leg_v[self._gap_idx] += sensors.joint_vel[self._gap_enc]
        fz = -sensors.foot_force[:, 2]  # the ground's normal push on each sole (the sensor reads the ankle's force on the sole)
        k, single = plan.step_at(t)
        self._touchdown(t, k, single, fz)
        k, single = plan.step_at(t)
        support = (1 - plan.steps[k].side) if single else -1
        p_ref = self.dcm_plan.zmp(t)
        ref = support if single else self._double_support_reference(p_ref, fz)
        self._ref_est = ref
        dt = max(t - self.t_last, 0.0)
        com, vcom = self._estimate(leg_q, leg_v, ref, sensors.imu_quat, dt, pivot=self._pivot(sensors, ref))
        if p.com_velocity_from_position:  # the CoM estimate differenced (and low-passed), restarted when the reference sole changes
            if self._com_prev is None or ref != self._ref_prev or dt <= 0:
                self._vcom_fd = vcom[:2].copy()
            else:
                a_v = min(1.0, dt / COM_VELOCITY_FILTER_S)
                self._vcom_fd = self._vcom_fd + a_v * ((com[:2] - self._com_prev) / dt - self._vcom_fd)
            self._com_prev, self._ref_prev = com[:2].copy(), ref
            vcom = np.array((self._vcom_fd[0], self._vcom_fd[1], vcom[2]))
        w = p.omega
        # the DCM estimate through a first-order filter: the joint velocities jump at each touch-down
        a = min(1.0, dt / DCM_FILTER_S)
        xi_prev = None if self.xi is None else self.xi.copy()
        if self.xi is not None and self._sole_unloaded(fz, ref):  # the reference sole is not on the floor: "at rest" is no
            self.xi = self.xi + dt * w * (self.xi - self._p_des_prev)  # measurement; the LIPM with the last ZMP asked predicts
        else:
            self.xi = self.xi + a * (com[:2] + vcom[:2] / w - self.xi) if self.xi is not None else com[:2] + vcom[:2] / w
        xi = self.xi
        if xi_prev is not None and dt > 0:  # the DCM's rate, low-passed as the DCM (the recovery test's)
            self._xi_rate = self._xi_rate + min(1.0, dt / DCM_RATE_FILTER_S) * ((xi - xi_prev) / dt - self._xi_rate)
        if p.recovery and not single and k >= len(plan.steps) and plan.appended < p.max_recovery_steps and not self.captured(xi, self._xi_rate):
            if self._append_recovery_step(t, xi):
                k, single = plan.step_at(t)
        self._integrate_dcm_error(dt, xi, self.dcm_plan.dcm(t)[0])
        if (p.step_adjustment or k >= self.n_planned) and (single or (p.step_adjustment_double and 1 <= k < len(plan.steps))):
            self._adjust(t, k, xi, self._desired_zmp(t, xi, support), single=single)
        if single:
            self._follow_landing(t, k)
        xi_ref, _ = self.dcm_plan.dcm(t)
        p_ref = self.dcm_plan.zmp(t)
        p_des = self._desired_zmp(t, xi, support)
        self._p_des_prev = p_des
        # CoM reference follows the reference DCM (dc/dt = omega (xi_ref - c)); the DCM error corrects the target
        self.t_last = t
        self.com_ref = self.com_ref + dt * w * (xi_ref + p.com_follow * (xi - xi_ref) - self.com_ref)
        k_win = k if single else k - 1  # the step whose single support, or the double support after it, t is in
        com_target = self.com_ref - p.com_feedback * (xi - xi_ref) + (self._swing_offset(t, k_win) if 0 <= k_win < len(plan.steps) else 0.0)
        tasks = self._tasks(t, k, single, np.array((com_target[0], com_target[1], p.com_height_m)))
        q_des = self.ik.solve(tasks)
        v_des = (q_des - self.q_des_prev) / self.dt
        self.q_des_prev = q_des
        tau_leg = self._feedforward(t, com, p_des, p_ref, support) if self.wbc is None else None
        q_cmd = np.zeros(self.n_act)
        q_cmd[self._act_j] = q_des
        if len(self._gap_idx):  # the clutch knees' scheduling: the gap closed on the side the load presses it to
            self._knee_mode = self._knee_modes(dt, support)
            q_cmd[self._act_j[self._gap_idx]] -= self._knee_mode * self._gap
        q_cmd[self._other_act] = self._other_ref
        v_cmd = np.zeros(self.n_act)
        v_cmd[self._act_j] = v_des
        tau = np.zeros(self.n_act)
        if self.wbc is None:
            tau[self._act_j] = tau_leg
        else:
            tau[self._id_act] = self._inverse_dynamics(t, k, single, support, com, p_des, tasks, q_des, v_des, leg_q, leg_v, sensors, fz)
        done = t >= plan.t_end
        phase = WalkPhase.DONE if done else (WalkPhase.SINGLE if single else (WalkPhase.STAND if t < plan.t_shift else WalkPhase.DOUBLE))
        stiff = self._stiffness_all
        stiff[self._ankles] = 1.0
        if self.wbc is not None:
            stiff[self._id_act] = p.id_joint_stiffness
        else:
            for side in ((support,) if support >= 0 else (0, 1)):
                stiff[self._ankles[2 * side : 2 * side + 2]] = p.ankle_stiffness
        swing = np.zeros(self.n_act, dtype=bool)
        if support >= 0:
            swing[self._act_side[1 - support]] = True
        return DcmCommand(q_cmd, v_cmd, tau, phase, k, support, com, np.array((self.com_ref[0], self.com_ref[1], p.com_height_m)), xi, xi_ref, p_ref, p_des, self.base_pos,
                          stiff.copy(), swing, self._ankle_limits(fz, support))

    def _ankle_limits(self, fz: np.ndarray, support: int) -> np.ndarray:
        """Torque bounds of the ankles: a sole's moment about its centre is at most its load times its half size
        (the CoP inside the sole, ``ankle_cop_fraction`` of it); more only tips the foot. The load is the
        sole's F/T reading where there is one, else its share of the weight in the feed-forward."""
        lim = self._torque_limit
        lim[:] = np.inf
        frac = self.params.ankle_cop_fraction
        if frac <= 0:
            return lim.copy()
        weight = self.mass * GRAVITY_M_S2
        shares = (1.0, 0.0) if support == 0 else (0.0, 1.0) if support == 1 else (self._left_share, 1.0 - self._left_share)
        for side in (0, 1):
            load = fz[side] if math.isfinite(fz[side]) else shares[side] * weight
            if support >= 0 and side != support:
                continue  # a swing foot's ankle is free
            for act, axis in self._ankle_axes[side]:
                lim[act] = frac * max(load, 0.0) * self.half[side][1 - axis] + 1e-3  # pitch (axis 1) bounds by the half length
        return lim.copy()

    # --- estimation ---------------------------------------------------------
    def _pivot(self, sensors, ref: int) -> np.ndarray | None:
        """With ``stance_pivot_cop``, the point of sole ``ref`` the estimate takes at rest: its centre of pressure by its F/T
        sensor (sole frame, on the sole's plane, inside the sole), when the sole carries more than ``ID_CONTACT_FRACTION``
        of the weight; else None (the sole's centre)."""
        if not self.params.stance_pivot_cop:
            return None
        f, tq = sensors.foot_force[ref], sensors.foot_torque[ref]
        if not (np.all(np.isfinite(f)) and np.all(np.isfinite(tq))):
            return None
        cop, fz = foot_cop(f, tq, fz_min=ID_CONTACT_FRACTION * self.mass * GRAVITY_M_S2)
        if fz < ID_CONTACT_FRACTION * self.mass * GRAVITY_M_S2:
            return None
        h = self.half[ref]
        return np.array([min(max(cop[0], -h[0]), h[0]), min(max(cop[1], -h[1]), h[1]), 0.0])

    def _estimate(self, leg_q: np.ndarray, leg_v: np.ndarray, ref: int, imu_quat: np.ndarray, dt: float = 0.0,
                  pivot: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Base pose from the footprint of foot ``ref`` through its leg; CoM and CoM velocity (stance foot at rest).

        The base orientation is the IMU's where the robot has one (a sole rolling on its edge then
        does not tilt the estimate), else the flat stance sole's (sec. 5.4.3). With an IMU and
        ``base_rate_from_imu`` the base's angular velocity is the IMU orientation's rate over the tick
        ``dt`` [s] and only the stance sole's centre is taken at rest (a sole rolling on its edge
        then does not swing the CoM velocity by its roll rate times the leg's length).
        """
        fp = self.footprint[ref]
        rate = self.stance.setup.imu_frame >= 0 and self.params.base_rate_from_imu
        est = self.stance.estimate(StanceInput(leg_q, leg_v, ref, imu_quat, fp.pos, fp.rot, self.base_rot, rate, dt, pivot, True))
        if est.footprint_turned:  # the stance sole's measured heading (it may slip about the vertical)
            self.footprint[ref] = PoseTarget(fp.pos, est.footprint_rot)
        self._q, self._v, self._sole_z = est.q, est.v, est.sole_z
        self.base_pos, self.base_rot = est.q[:3].copy(), est.base_rot
        return est.com, est.vcom

    def _sole_unloaded(self, fz: np.ndarray, ref: int) -> bool:
        """True when sole ``ref``'s F/T reading carries less than ``dcm_hold_unloaded`` of the weight (never without a reading)."""
        share = self.params.dcm_hold_unloaded
        return share > 0 and math.isfinite(fz[ref]) and fz[ref] < share * self.mass * GRAVITY_M_S2

    def _knee_modes(self, dt: float, support: int) -> np.ndarray:
        """Per clutch knee, +1 extension (a loaded leg flexes the knee: the shank on the drive's +gap stop) or -1
        flexion (a swinging shank hangs on the -gap stop), moved across the gap in ``KNEE_SWITCH_S`` (thesis: 50 ms)."""
        n_side = len(self.legs.leg_joints) // 2
        goal = np.array([-1.0 if support >= 0 and (i < n_side) != (support == 0) else 1.0 for i in self._gap_idx])
        step = 2.0 * dt / KNEE_SWITCH_S
        return self._knee_mode + np.clip(goal - self._knee_mode, -step, step)

    @property
    def estimate_reference(self) -> tuple[int, np.ndarray]:
        """The sole the last tick's estimate went through (0 left, 1 right) and its footprint's centre (x, y) [m]: the
        estimated DCM relative to it is what the controller knows of the DCM relative to that sole."""
        side = 0 if self._ref_est is None else self._ref_est
        return side, self.footprint[side].pos[:2].copy()

    def _double_support_reference(self, p_ref: np.ndarray, fz: np.ndarray) -> int:
        """The sole the estimate goes through in double support: the one nearer the plan's ZMP ``p_ref``, or with
        ``estimate_loaded_sole`` and both F/T readings, the sole it went through before (the last stance sole) until
        that one carries less than ``dcm_hold_unloaded`` of the weight and the other more than it."""
        prev = self._ref_est
        if not self.params.estimate_loaded_sole or prev is None or not np.all(np.isfinite(fz)):
            return self._nearer_foot(p_ref)
        share = max(self.params.dcm_hold_unloaded, ID_CONTACT_FRACTION) * self.mass * GRAVITY_M_S2
        return 1 - prev if fz[prev] < share and fz[1 - prev] > fz[prev] else prev

    def _nearer_foot(self, point: np.ndarray) -> int:
        x, y = float(point[0]), float(point[1])
        d = [(float(fp.pos[0]) - x) ** 2 + (float(fp.pos[1]) - y) ** 2 for fp in self.footprint]
        return int(d[1] < d[0])

    def _touchdown(self, t: float, k: int, single: bool, fz: np.ndarray) -> None:
        """End a single support early when the swing foot lands; record each landed footprint."""
        plan = self.plan
        if single and k < len(plan.steps):
            sw = plan.steps[k].side
            late = t - plan.ss_start[k] > 0.6 * (plan.ss_end[k] - plan.ss_start[k])
            if late and fz[sw] > FZ_CONTACT_FRACTION * self.mass * GRAVITY_M_S2:
                planned = (plan.ss_start[k], plan.ss_end[k])
                plan.move_step(k, plan.steps[k], ss_end=t)
                self._replan()
                if self.params.soft_landing:  # the swing's height goes on down as planned, on the floor by the next single support
                    floor = min(planned[1], plan.ss_start[k + 1]) if k + 1 < len(plan.steps) else planned[1]
                    self._landing[sw] = (k, *planned, t, max(floor, t))
        while self._k_done < k - 1:  # steps 0 .. k-1 have landed: where (odometry through the stance leg)?
            self._k_done += 1
            step = plan.steps[self._k_done]
            landed = measured = self._measured_footstep(step) if self.params.measured_landing else step
            err = np.array([landed.x - step.x, landed.y - step.y])
            if np.all(np.abs(err) <= LANDING_DEADBAND * self.half[step.side]) and abs(_wrap(landed.yaw - step.yaw)) <= LANDING_DEADBAND_RAD:
                landed = step  # within the odometry's noise: the plan stands
            plan.steps[self._k_done] = landed
            dx, dy = landed.x - step.x, landed.y - step.y
            for i in range(self._k_done + 1, len(plan.steps)):  # the rest of the walk goes on from where the foot is
                s_i = plan.steps[i]
                plan.steps[i] = Footstep(s_i.side, s_i.x + dx, s_i.y + dy, s_i.yaw)
            # the estimate's footprint: where the sole is by odometry (continuous when the reference sole changes), or the plan's
            self.footprint[step.side] = self._pose_of(measured if self.params.footprint_measured else landed)
            self._footprint_step[step.side] = landed
            self.touchdowns += 1
            self._replan()

    def _measured_footstep(self, step: Footstep) -> Footstep:
        """Where the sole of ``step`` is, by the last estimate of the robot's configuration (level, on the floor)."""
        d = self._preview_data  # scratch data: self.data holds the IK reference's kinematics after the feed-forward
        pin.forwardKinematics(self.model, d, self._q)
        M = pin.updateFramePlacement(self.model, d, self.legs.foot_frames[step.side])
        if not np.all(np.isfinite(M.translation)):
            return step
        return Footstep(step.side, float(M.translation[0]), float(M.translation[1]), _yaw(M.rotation))

    # --- step adjustment ----------------------------------------------------
    def _desired_zmp(self, t: float, xi: np.ndarray, support: int) -> np.ndarray:
        """The DCM law's ZMP, p = p_ref + (1 + k / omega)(xi - xi_ref) + (k_i / omega) int (xi - xi_ref) dt, inside the support."""
        p = self.params
        return self._clamp_zmp(self.dcm_plan.zmp(t) + (1.0 + p.dcm_gain / p.omega) * (xi - self.dcm_plan.dcm(t)[0]) + p.dcm_integral_gain / p.omega * self._xi_int,
                               support)

    def _integrate_dcm_error(self, dt: float, xi: np.ndarray, xi_ref: np.ndarray) -> None:
        """The DCM error's integral, bounded so that its ZMP share stays within half the sole (anti-windup)."""
        p = self.params
        if p.dcm_integral_gain <= 0:
            return
        bound = 0.5 * self.half[0] * p.omega / p.dcm_integral_gain
        self._xi_int = np.clip(self._xi_int + dt * (xi - xi_ref), -bound, bound)

    def _adjust(self, t: float, k: int, xi: np.ndarray, zmp: np.ndarray, *, single: bool = True) -> None:
        """Move step ``k`` (and the rest of the walk with it) to where the measured DCM needs it.

        At the start of the single support the plan's DCM offset ``b = xi_ref(t_T) - p_k`` (DCM at
        touch-down relative to the landing sole) is kept; each tick the landing becomes
        ``p_k = xi_T - b`` with the DCM predicted at touch-down from the measured one with the ZMP the
        DCM law asks for, held: ``xi_T = p + (xi - p) e^{omega (t_T - t)}`` (Englsberger's capture-point step
        adjustment), within the leg's reach and on its own side of the stance sole; with ``step_landing_share`` the landing
        moves by the error over the share of a landing shift the plan's rest point follows (:func:`~bipedlab.walking.
        step_adjustment.landing_share`: 1 mid-walk, where the rest of the walk moves with the step; a half on the closing
        step, whose stance sole stays), so that the DCM keeps its place relative to where the walk comes to rest. With
        ``step_timing`` an earlier touch-down is tried when the reach clips the placement. With
        ``step_adjustment_double`` the next step is adjusted already in the double support before it
        (the DCM error predicted with the law's ZMP offset from the plan's held, which in single support
        is the same prediction).
        """
        p, plan = self.params, self.plan
        if self._adj is None or self._adj[0] != k:  # the plan as the step began, its landing, and the share of a landing shift its rest point follows
            share = landing_share(plan, k, p.omega) if p.step_landing_share and k < self.n_planned else None
            self._adj = (k, self.dcm_plan, plan.steps[k].xy.copy(), share)
        _, nominal, p_nom, share = self._adj
        stance = plan.stance(k)
        t_end = plan.ss_end[k]
        tau = t_end - t
        if tau < p.step_freeze * (t_end - plan.ss_start[k]) or (single and t - plan.ss_start[k] < p.step_adjustment_from * (t_end - plan.ss_start[k])):
            return  # too early (the prediction's e^{omega tau} amplifies the estimate's errors) or the foot is about to land
        w = p.omega
        t_min = max(plan.ss_start[k] + p.min_single_support_s, t + 0.3 * tau)
        best = None
        dp = zmp - nominal.zmp(t)  # the law's ZMP relative to the plan's, held until touch-down
        for t_land in (t_end, 0.5 * (t_end + t_min), t_min) if t_min < t_end and p.step_timing and single else (t_end,):
            if k >= self.n_planned:  # a recovery step lands at the capture point: the DCM predicted at touch-down
                err = zmp + (xi - zmp) * math.exp(w * (t_land - t)) - p_nom
            else:  # the DCM error at touch-down, e' = omega (e - dp): in single support the same as xi_T = p + (xi - p) e^{omega tau}
                err = dp + (xi - nominal.dcm(t)[0] - dp) * math.exp(w * (t_land - t))
            shift = beyond_band(err, stance.yaw, p.step_deadband * self.half[0])
            if share is not None:  # the landing shift that moves the plan's rest point by the error (the closing step: twice it)
                shift = shift / share
            target = p_nom + shift
            clipped = reachable(target, stance, plan.steps[k].side, p)
            miss = float(np.linalg.norm(clipped - target))
            if best is None or miss < best[0] - 1e-3:
                best = (miss, t_land, clipped)
            if miss < 1e-3:
                break
        _, t_land, target = best
        old = plan.steps[k].xy
        if np.linalg.norm(target - old) < 2e-3 and t_land == t_end:
            return
        delta = target - old
        plan.move_step(k, Footstep(plan.steps[k].side, float(target[0]), float(target[1]), plan.steps[k].yaw), ss_end=t_land if t_land != t_end else None)
        for i in range(k + 1, len(plan.steps)):  # the rest of the walk moves with it
            s_i = plan.steps[i]
            plan.steps[i] = Footstep(s_i.side, s_i.x + float(delta[0]), s_i.y + float(delta[1]), s_i.yaw)
        self._replan()

    # --- recovery steps -----------------------------------------------------
    def captured(self, xi: np.ndarray, rate: np.ndarray | None = None) -> bool:
        """True when the DCM ``xi`` [m] is inside the support polygon of the two soles' footprints, each shrunk by
        ``recovery_margin`` of its half size (the ankle alone can bring it to rest there), or, with its ``rate``
        [m/s], outside it but not moving further out within one double support (at rest or coming back: the
        ankle and the trunk hold it, and an estimate biased by a footprint's error does not make the robot step)."""
        both = self._support(self._soles_down())
        out = _outside(both, xi)[0]
        if out <= 0.0 or rate is None:
            return out <= 0.0
        return _outside(both, xi + rate * self.params.double_support_s)[0] <= out + RECOVERY_OUTWARD_M

    def _soles_down(self) -> list[tuple[np.ndarray, np.ndarray, int]]:
        """The two footprints as (centre (2,) [m], 2x2 rotation, side)."""
        return [(fp.pos[:2], fp.rot[:2, :2], side) for side, fp in enumerate(self.footprint)]

    def _support(self, soles) -> np.ndarray:
        """The corners (n, 2) [m] of ``soles`` (centre, 2x2 rotation, side), each shrunk by ``recovery_margin`` of its half size."""
        share = 1.0 - self.params.recovery_margin
        return np.array([c + R @ (np.array([sx, sy]) * share * self.half[side]) for c, R, side in soles for sx in (-1.0, 1.0) for sy in (-1.0, 1.0)])

    def _append_recovery_step(self, t: float, xi: np.ndarray) -> bool:
        """Append a step after the last (from ``t`` on, one double support to shift the weight, then a single support),
        if a step catches the DCM better than standing; True if it did.

        Each foot's step is predicted (:func:`~bipedlab.walking.step_adjustment.recovery_landing`: the DCM after one
        double and one single support with the ZMP held on the stance sole as near the DCM as the shrunk sole allows,
        the landing at that DCM, within the reach); the one that leaves the DCM least outside the new support is taken
        (a tie: the foot farther from the DCM), when that is less than standing leaves it (the ZMP held likewise in
        both soles' polygon) by more than ``step_deadband`` sole half sizes (what the step adjustment leaves to the
        ankle). Its step is planned at that landing; the step adjustment's law then moves the landing each tick to the
        DCM predicted at touch-down (the capture point), within the reach."""
        p, plan = self.params, self.plan
        feet = plan.feet_before(len(plan.steps))
        T = p.double_support_s + p.single_support_s
        w = p.omega
        both = self._support(self._soles_down())
        zmp_both = _outside(both, xi)[1]  # standing: the ZMP in both soles' polygon as near the DCM as it goes
        stand_out = _outside(both, zmp_both + (xi - zmp_both) * math.exp(w * T))[0]
        best = None
        for side in (LEFT, RIGHT):
            stance = feet[1 - side]
            R = _rz(stance.yaw)[:2, :2]
            zmp = _outside(self._support([(stance.xy, R, 1 - side)]), xi)[1]
            landing, xi_T = recovery_landing(xi, zmp, stance, side, p, T)
            left_out = _outside(self._support([(stance.xy, R, 1 - side), (landing, R, side)]), xi_T)[0]
            far = float(np.linalg.norm(feet[side].xy - xi))
            if best is None or left_out < best[0] - 1e-3 or (abs(left_out - best[0]) <= 1e-3 and far > best[1]):
                best = (left_out, far, side, landing)
        if not best[0] < stand_out - p.step_deadband * float(np.min(self.half[best[2]])):
            return False  # a step must gain more than the ankle's share (the step adjustment's deadband) over standing
        side, landing = best[2], best[3]
        plan.append_step(Footstep(side, float(landing[0]), float(landing[1]), feet[1 - side].yaw), t, single_support_s=p.single_support_s)
        self._replan()
        return True

    def _swing_offset(self, t: float, k: int) -> np.ndarray:
        """CoM offset that makes the reference motion's multi-body ZMP the plan's (a dynamics filter, one pass per step).

        At the start of step ``k``'s single support the IK is run ahead, without the robot, over the
        reference of that step and the double support after it; the multi-body ZMP of that motion
        (centroidal momentum rate by finite differences) minus the plan's ZMP is the error ``e``; the
        bounded CoM offset with ``delta - delta'' / omega^2 = -e`` (the LIPM's ZMP of the offset cancels
        it) is the two-sided convolution of :func:`~bipedlab.walking.swing.swing_compensation`.
        """
        n = self.n_planned
        if self.params.swing_compensation == 0.0 or k >= n or (k == n - 1 and n >= 2):
            return np.zeros(2)  # not on the closing step: it brings the feet together at rest, and its preview (a stop) is no swing to cancel;
            # nor on recovery steps (appended in a hurry, their landing moved by the law every tick)
        if self._delta is None or self._delta[0] != k:
            self._delta = (k, self.plan.ss_start[k], self._preview_offset(k))
        _, t0, delta = self._delta
        i = min(max(int(round((t - t0) / self.dt)), 0), len(delta) - 1)
        return delta[i]

    def _preview_offset(self, k: int) -> np.ndarray:
        plan, p, dt = self.plan, self.params, self.dt
        t0 = plan.ss_start[k]
        t1 = plan.ss_start[k + 1] if k + 1 < len(plan.steps) else plan.ss_end[k] + plan.double_support_s
        n = max(int(round((t1 - t0) / dt)) + 1, 5)
        ik = QpIk(self.legs, trunk_frame=self._trunk_frame, nominal=self.ik.nominal, dt=dt, momentum_weight=self.params.upper_body_momentum)
        ik.q = self.ik.q.copy()
        ik.step_bound, ik.lower, ik.upper = self.ik.step_bound, self.ik.lower, self.ik.upper
        com = self.com_ref.copy()
        qs, zr = [], []
        for i in range(n):
            t = t0 + i * dt
            kk, single = plan.step_at(t)
            com = com + dt * p.omega * (self.dcm_plan.dcm(t)[0] - com)
            ik.solve(self._tasks(t, kk, single, np.r_[com, p.com_height_m]))
            qs.append(ik.q.copy())
            zr.append(self.dcm_plan.zmp(t))
        err = multibody_zmp(self.model, self._preview_data, qs, dt, self.mass) - np.array(zr)
        self._preview_motion = (t0, qs)  # the step's reference motion, for the inertial feed-forward
        return cancelling_com_offset(err, dt, p.omega, gain=p.swing_compensation)

    def _reference_rates(self, t: float) -> tuple[np.ndarray, np.ndarray] | None:
        """Velocity and acceleration of the previewed reference motion at ``t`` (central differences), or None."""
        if self._preview_motion is None:
            return None
        t0, qs = self._preview_motion
        i = int(round((t - t0) / self.dt))
        if not 1 <= i < len(qs) - 1:
            return None
        m, dt = self.model, self.dt
        v = pin.difference(m, qs[i - 1], qs[i + 1]) / (2 * dt)
        a = (pin.difference(m, qs[i], qs[i + 1]) - pin.difference(m, qs[i - 1], qs[i])) / dt**2
        return v, a

    def _soft_landing_z(self, t: float, land: tuple[int, float, float, float, float]) -> float:
        """The height of an early-landed sole's reference at ``t`` (``soft_landing``): the swing's planned height, less
        that height at the floor time ``land[4]`` growing linearly from the touch-down ``land[3]`` (continuous there, only
        down, on the floor at ``land[4]``: the planned touch-down, or the next single support if that comes first)."""
        _, t0, t1, t_td, t_floor = land

        def planned(tt: float) -> float:
            return float(swing_height((tt - t0) / max(t1 - t0, 1e-6), self.params.step_height_m))

        share = (t - t_td) / (t_floor - t_td) if t_floor > t_td else 1.0
        return planned(t) - planned(t_floor) * min(max(share, 0.0), 1.0)

    def _tasks(self, t: float, k: int, single: bool, com: np.ndarray) -> IkTasks:
        plan = self.plan
        feet = plan.feet_before(k) if k < len(plan.steps) else plan.feet_before(len(plan.steps))
        targets = [self._ground_target(feet, i) for i in (0, 1)]
        weights = [100.0, 100.0]
        for i in (0, 1):  # an early touch-down's sole, until it swings again: its height lowered on the swing's planned path
            land = self._landing[i]
            if land is not None and t < land[4] and not any(plan.steps[j].side == i for j in range(land[0] + 1, min(k + 1 if single else k, len(plan.steps)))):
                targets[i] = PoseTarget(np.array([targets[i].pos[0], targets[i].pos[1], self._soft_landing_z(t, land)]), targets[i].rot)
        if single:
            sw = plan.steps[k].side
            targets[sw] = self._swing_target(t, k, targets[sw])
            weights[sw] = 30.0
        yaw = 0.5 * (_yaw(targets[0].rot) + _yaw(targets[1].rot))
        return IkTasks(feet=(targets[0], targets[1]), com=com, trunk_rot=_rz(yaw), foot_weights=(weights[0], weights[1]))

    def _ground_target(self, feet: tuple[Footstep, Footstep], i: int) -> PoseTarget:
        """Sole ``i``'s target on the ground below the footsteps ``feet``: where it is, if it landed there (its yaw as
        measured: a sole that slipped is not turned back), else the footstep's pose."""
        return self.footprint[i] if feet[i] == self._footprint_step[i] else self._pose_of(feet[i])

    def _swing_target(self, t: float, k: int, start: PoseTarget) -> PoseTarget:
        """Step ``k``'s swing sole's target at ``t`` [s] from its pose on the ground ``start`` (or the virtual start of
        :meth:`_follow_landing`) to its landing."""
        p, plan = self.params, self.plan
        step = plan.steps[k]
        start_yaw = _yaw(start.rot)
        tau = (t - plan.ss_start[k]) / max(plan.ss_end[k] - plan.ss_start[k], 1e-6)
        xy0 = self._swing_from[1] if self._swing_from is not None and self._swing_from[0] == k else start.pos[:2]
        pos = swing_foot(tau, xy0, step.xy, p.step_height_m, lift=p.swing_lift, ramp=p.swing_ramp)
        yaw = start_yaw + min(max(tau, 0.0), 1.0) * _wrap(step.yaw - start_yaw)
        return PoseTarget(pos, _rz(yaw))

    def _travel(self, t: float, t0: float, t1: float) -> float:
        """The swing's horizontal travel share at ``t`` of a single support from ``t0`` to ``t1`` [s] (0 .. 1)."""
        return swing_travel((t - t0) / max(t1 - t0, 1e-6), lift=self.params.swing_lift, ramp=self.params.swing_ramp)

    def _follow_landing(self, t: float, k: int) -> None:
        """Keep the swing sole's reference continuous when step adjustment moves its landing (or its time): the
        travel goes on from where the reference is at ``t`` to the new landing, through a virtual start ``S`` with
        ``S + s (p_new - S)`` equal to the old reference at the new travel share ``s``."""
        plan = self.plan
        step, t0, t1 = plan.steps[k], plan.ss_start[k], plan.ss_end[k]
        fr = self._swing_from
        if fr is None or fr[0] != k:
            feet = plan.feet_before(k)
            i = step.side
            start = self.footprint[i].pos[:2] if feet[i] == self._footprint_step[i] else feet[i].xy
            self._swing_from = (k, np.array(start, float), step.xy.copy(), t0, t1)
            return
        _, S, old, o0, o1 = fr
        if np.array_equal(old, step.xy) and o1 == t1:
            return
        here = S + self._travel(t, o0, o1) * (old - S)
        s_new = min(self._travel(t, t0, t1), 0.95)
        self._swing_from = (k, (here - s_new * step.xy) / (1.0 - s_new), step.xy.copy(), t0, t1)

    def _clamp_zmp(self, p_des: np.ndarray, support: int) -> np.ndarray:
        """``p_des`` inside the stance sole (single support) or the two soles' bounding region."""
        if support >= 0:
            return self._in_sole(p_des, support, 0.9)
        a, b = self._in_sole(p_des, 0, 0.9), self._in_sole(p_des, 1, 0.9)
        ab = b - a
        ab2 = float(np.dot(ab, ab))
        s = min(max(float(np.dot(p_des - a, ab)) / max(ab2, 1e-12), 0.0), 1.0) if ab2 > 0 else 0.0
        return a + s * ab

    def _in_sole(self, point: np.ndarray, side: int, fraction: float) -> np.ndarray:
        fp = self.footprint[side]
        R = fp.rot[:2, :2]
        local = R.T @ (point - fp.pos[:2])
        h = fraction * self.half[side]
        return fp.pos[:2] + R @ np.minimum(np.maximum(local, -h), h)

    # --- inverse dynamics ----------------------------------------------------
    def _inverse_dynamics(self, t: float, k: int, single: bool, support: int, com: np.ndarray, p_des: np.ndarray, tasks: IkTasks,
                          q_ref: np.ndarray, v_ref: np.ndarray, leg_q: np.ndarray, leg_v: np.ndarray, sensors, fz: np.ndarray) -> np.ndarray:
        """Joint torques (legs, then the upper body) from the whole-body inverse dynamics QP: the CoM acceleration of the
        DCM law's ZMP (LIPM, ``omega^2 (c - p_des)``), the trunk and swing sole of the IK's tasks, the IK's posture for the
        legs and the nominal one for the upper body, the angular momentum damped.

        A sole the plan puts on the ground counts as loaded only once it touches (its F/T sensor reads more than
        ``ID_CONTACT_FRACTION`` of the weight, or without a sensor, its estimated height is below ``ID_CONTACT_HEIGHT_M``);
        until then it keeps descending onto its footprint (the QP must not lean on a sole in the air)."""
        p = self.params
        n_leg = len(self.legs.leg_joints)
        acc = p.omega**2 * (com[:2] - p_des)
        acc = np.array((acc[0], acc[1], 0.0))
        swing: list[SwingTarget | None] = [None, None]
        dt = self.dt
        if single:
            sw = 1 - support  # the swing target a tick either side, for its rates (the rest of the tasks is not needed there)
            start = self._ground_target(self.plan.feet_before(k), sw)
            pos = [self._swing_target(t - dt, k, start).pos, tasks.feet[sw].pos, self._swing_target(t + dt, k, start).pos]
            swing[sw] = SwingTarget(pos[1], (pos[2] - pos[0]) / (2 * dt), (pos[2] - 2 * pos[1] + pos[0]) / dt**2, tasks.feet[sw].rot)
        planned = [support != 1, support != 0]
        contacts = list(planned)
        weight = self.mass * GRAVITY_M_S2
        for side in (0, 1):
            if not planned[side]:
                self._id_loaded[side] = False
                continue
            if not self._id_loaded[side]:  # latched until the plan lifts the sole: a sole's load wavers around any threshold
                if math.isfinite(fz[side]):
                    self._id_loaded[side] = fz[side] > ID_CONTACT_FRACTION * weight
                else:
                    self._id_loaded[side] = self._sole_z[side] < ID_CONTACT_HEIGHT_M
            if not self._id_loaded[side]:
                contacts[side] = False
                target = tasks.feet[side]
                swing[side] = SwingTarget(target.pos - np.array([0.0, 0.0, ID_CONTACT_HEIGHT_M]), np.array([0.0, 0.0, -LANDING_SPEED_M_S]), np.zeros(3), target.rot)
        if not any(contacts):  # neither planned sole touches: lean on the one that carries more
            side = int(np.nan_to_num(fz[1], nan=0.0) > np.nan_to_num(fz[0], nan=0.0))
            contacts[side], swing[side] = True, None
        q, v, L = self._id_q, self._id_v, self.id_legs
        q[:7] = self._q[:7]  # the estimated base pose and velocity
        v[:6] = self._v[:6]
        q[L.q_index], v[L.v_index] = leg_q[:n_leg], leg_v[:n_leg]
        q[L.free_q_index], v[L.free_v_index] = sensors.joint_pos[self._id_enc_free], sensors.joint_vel[self._id_enc_free]
        targets = WbcTargets(contacts=(contacts[0], contacts[1]), com_acc=acc, com_z=p.com_height_m, trunk_rot=tasks.trunk_rot,
                             swing=(swing[0], swing[1]), posture_q=np.concatenate((q_ref[:n_leg], self._id_free_ref)),
                             posture_v=np.concatenate((v_ref[:n_leg], np.zeros(len(self._id_free_ref)))))
        sol = self.wbc.solve(q, v, targets)
        self.realization.add(acc[:2], sol.com_acc[:2], sol.cop_at_edge, contacts)
        self._left_share = 0.5
        return sol.tau

    # --- feed-forward -------------------------------------------------------
    def _feedforward(self, t: float, com: np.ndarray, p_des: np.ndarray, p_ref: np.ndarray, support: int) -> np.ndarray:
        """Joint torques of the reference motion at the IK's solution (statics, or with ``inertial_feedforward`` the
        previewed motion's rates) plus the CoM acceleration that moves the ZMP from the plan's ``p_ref`` to
        ``p_des``, with the contact wrench on the stance sole(s)."""
        m, d = self.model, self.data
        p = self.params
        q = self.ik.q
        rates = self._reference_rates(t) if p.inertial_feedforward else None
        v, a = rates if rates is not None else (np.zeros(m.nv), np.zeros(m.nv))
        R = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
        acc = p.omega**2 * ((com[:2] - p_des) - (self.com_ref - p_ref))
        a = a.copy()
        a[:3] += R.T @ np.array([acc[0], acc[1], 0.0])
        tau = pin.rnea(m, d, q, v, a)
        pin.computeJointJacobians(m, d, q)
        J = np.vstack([pin.getFrameJacobian(m, d, fid, _LWA) for fid in self.legs.foot_frames])
        if support >= 0:
            left = 1.0 if support == 0 else 0.0
        else:  # the weight shared by where p_des lies between the soles' centres
            fl, fr = self.footprint[0].pos[:2], self.footprint[1].pos[:2]
            ab = fr - fl
            left = 1.0 - float(np.clip(np.dot(p_des - fl, ab) / max(np.dot(ab, ab), 1e-12), 0.0, 1.0))
        self._left_share = left
        return contact_torques(tau, J, foot_weights(left), self._vi)
