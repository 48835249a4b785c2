"""The walking controller of theta (thesis Fig. 5.14): pattern generator, IK, equilibrium and knee control.

:class:`WalkingController` reads only :class:`~bipedlab.sim.sensors.Sensors`
(encoders and foot F/T sensors; no IMU, no plant state) and returns joint
torques. It never steps the simulator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from enum import Enum
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from bipedlab.dynamics.pinocchio_model import RobotModel
from bipedlab.exceptions import ConfigError
from bipedlab.knee import KneeController, KneeParams
from bipedlab.knee import KneeMode as ClutchMode
from bipedlab.knee import KneePhase
from bipedlab.walking.contact_torques import contact_torques, foot_weights
from bipedlab.walking.equilibrium import foot_cop, landing_correction, zmp
from bipedlab.walking.ik import IkTargets, LegModel, WholeBodyIK, as_slice
from bipedlab.walking.knee_schedule import KneeDrivePD, KneeMode, KneePdParams
from bipedlab.walking.params import WalkParams
from bipedlab.walking.pattern import PatternGenerator, Phase, Segment, Side
from bipedlab.walking.posture import FlatFootParams, PostureEstimator, is_flat
from bipedlab.walking.swing import swing_compensation, swing_foot


class KneeControl(Enum):
    """Which controller drives the clutch knees."""

    PD = "pd"  # drive PD with the gap held on the mode's side (walking/knee_schedule.py)
    CLUTCH = "clutch"  # bipedlab.knee.KneeController (sec. 5.3) + gravity feed-forward in contact


class WalkStatus(Enum):
    WALKING = "walking"
    DONE = "done"


@dataclass(frozen=True, kw_only=True)
class GainParams:
    """Joint PD gains and contact thresholds.

    Attributes:
        kp_leg, kd_leg: hip/ankle PD [N m/rad, N m s/rad]. kp_other, kd_other: arms and head.
        impact_fz: swing-foot normal force that counts as touch-down [N].
        correction_at: swing phase after which the landing correction (5.22) is frozen.
        gravity_ff: add model-based gravity torques.
        knee_control: clutch controller of ``bipedlab.knee`` (default) or the plain drive PD.
        clutch_kp, clutch_kd, clutch_beyond_tol: contact gains and free-mode tolerance of the clutch controller.
        clutch_comp_gain: its integral compensation gain [1/s]; 0 because in double support the
            closed chain of both legs turns it into a foot-to-foot rocking limit cycle.
        swing_compensation: gain on the CoM offset that cancels the swing leg's ZMP shift (0: off).
    """

    kp_leg: float = 3000.0
    kd_leg: float = 50.0
    kp_other: float = 150.0
    kd_other: float = 4.0
    impact_fz: float = 40.0
    correction_at: float = 0.8
    gravity_ff: bool = True
    knee: KneePdParams = KneePdParams()
    knee_control: KneeControl = KneeControl.CLUTCH
    clutch_kp: float = 1500.0
    swing_compensation: float = 1.0
    clutch_kd: float = 20.0
    clutch_beyond_tol: float = 0.0174533
    clutch_comp_gain: float = 0.0


class WalkCommand(NamedTuple):
    """Output of one control step (torques plus what the log needs).

    Immutable like a frozen dataclass; a NamedTuple because one is built every 1 kHz tick
    (about 15x cheaper to construct than a frozen dataclass of 15 fields).
    """

    torque: np.ndarray
    status: WalkStatus
    phase: Phase
    step: int
    com_ref: np.ndarray
    zmp_ref: np.ndarray
    zmp: np.ndarray
    base_pos: np.ndarray
    base_rot: np.ndarray
    posture_valid: bool
    knee_modes: tuple[KneeMode, KneeMode]
    cops: np.ndarray
    fzs: np.ndarray
    feet: np.ndarray
    support: int


class WalkingController:
    """LIPM walking with ZMP landing correction, kinematic posture estimation and knee scheduling.

    Args:
        robot: the controller's Pinocchio model.
        params: walking parameters.
        gains: PD gains and thresholds.
        joint_names: order of ``Sensors.joint_pos``. actuator_names: order of the torque vector.
    """

    def __init__(self, robot: RobotModel, params: WalkParams, *, joint_names, actuator_names, gains: GainParams | None = None) -> None:
        gains = gains or GainParams()
        if gains.knee.gap is None:  # the robot's own backlash: its knee gap joints' range
            gaps = [j.upper for j in robot.spec.joints if j.name.endswith("_knee_gap")]
            gains = replace(gains, knee=replace(gains.knee, gap=float(gaps[0]) if gaps else KneeParams().theta_gap_rad))
        self.robot, self.params, self.gains = robot, params, gains
        self.legs = LegModel.build(robot)
        self.ik = WholeBodyIK(self.legs)
        self.estimator = PostureEstimator(self.legs)
        self.pattern = PatternGenerator(params)
        self.flat_params = FlatFootParams()
        spec = robot.spec
        feet = {f.side: f for f in spec.feet}
        self.half_size = feet["left"].half_size
        self.sole_mass = spec.link(feet["left"].link).inertial.mass
        jn, an = list(joint_names), list(actuator_names)
        legs = self.legs.leg_joints
        if len(legs) != 12:
            raise ConfigError(f"robot {spec.name!r} has legs of {len(spec.legs['left'])} and {len(spec.legs['right'])} joints; the walk needs 6 per leg", field="robot")
        for n in legs:
            if n not in jn or n not in an:
                raise ConfigError(f"robot {spec.name!r}: leg joint {n!r} has no {'encoder' if n not in jn else 'actuator'}; the walk drives 6 actuated joints per leg", field="robot")
        self._enc = np.array([jn.index(n) for n in self.legs.leg_joints])
        self._gap = {i: jn.index(n + "_gap") for i, n in enumerate(self.legs.leg_joints) if n + "_gap" in jn}
        self._act_leg = np.array([an.index(n) for n in self.legs.leg_joints])
        self._knees = [i for i in range(12) if i in self._gap]
        self._gap_leg = np.array(list(self._gap), dtype=int)  # leg indices of the knees with a clutch gap
        self._gap_enc = np.array(list(self._gap.values()), dtype=int)  # their gap encoders
        self._v_leg = as_slice(self.legs.v_index)
        nominal = spec.nominal_q()
        self._other = np.array([an.index(n) for n in an if n not in self.legs.leg_joints])
        self._other_enc = np.array([jn.index(an[i]) for i in self._other])
        self._other_ref = np.array([nominal[an[i]] for i in self._other])
        self._eff = np.array([spec.joint(n).effort_or(np.inf) for n in an])  # unknown limit: unclipped
        self._neg_eff = -self._eff
        self.knee_pd = [KneeDrivePD(self.gains.knee), KneeDrivePD(self.gains.knee)]
        self._shank_enc = [jn.index(self.legs.leg_joints[i] + "_gap") for i in self._knees]
        self.clutch = None
        if self.gains.knee_control is KneeControl.CLUTCH:
            kp = KneeParams(kp_nm_rad=self.gains.clutch_kp, kd_nms_rad=self.gains.clutch_kd, theta_gap_rad=self.gains.knee.gap, beyond_tol_rad=self.gains.clutch_beyond_tol, comp_gain_1_s=self.gains.clutch_comp_gain,
                            # a stance knee holds its reference when the load lets the shank run ahead, and theta's
                            # knee in MuJoCo has no gear friction to feed forward
                            contact_follows_shank=False, contact_friction_ff=False)
            self.clutch = [KneeController(kp), KneeController(kp)]
        self.n_act = len(an)
        m_leg = _subtree_mass(spec, spec.legs["left"][0])
        self._kappa = self.gains.swing_compensation * m_leg * params.com_height / (sum(lk.inertial.mass for lk in spec.links) * 9.81)
        self._delta = np.zeros(0)

    # --- setup ----------------------------------------------------------
    def initial_feet(self) -> tuple[np.ndarray, np.ndarray]:
        """Footprints (x, y) [m] the walk starts from: on the lines a and d."""
        x = 0.0
        return np.array([x, self.params.d_feet / 2]), np.array([x, -self.params.d_feet / 2])

    def standing_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Base position [m] and 12 leg angles [rad] (shank angles at the knees) of the start pose."""
        lf, rf = self.initial_feet()
        ik = WholeBodyIK(self.legs, iterations=30)
        q0 = self.legs.q_of([0, 0, self.params.com_height], np.eye(3), np.zeros(12))
        q0[self.legs.q_index[[3, 9]]] = 0.6
        q0[self.legs.q_index[[2, 8]]] = -0.3
        q0[self.legs.q_index[[4, 10]]] = -0.3
        ik.reset(q0)
        legs = ik.solve(IkTargets(left_foot=np.r_[lf, 0.0], right_foot=np.r_[rf, 0.0], com=np.array([0.5 * (lf[0] + rf[0]), 0.0, self.params.com_height])))
        m = self.legs.model
        lo, hi = m.lowerPositionLimit[self.legs.q_index], m.upperPositionLimit[self.legs.q_index]
        if not ik.residual < 1e-6 or np.any(legs < lo - 1e-6) or np.any(legs > hi + 1e-6):
            raise ConfigError(
                f"robot {self.robot.spec.name!r} cannot stand on feet {self.params.d_feet} m apart with the CoM at "
                f"com_height = {self.params.com_height} m (standing IK residual {ik.residual:.2g} m; the walk is set up for theta)",
                field="com_height",
            )
        return ik.q[:3].copy(), legs

    def reset(self, t: float) -> None:
        """Start standing on :meth:`initial_feet` at time ``t`` [s]."""
        lf, rf = self.initial_feet()
        pos, legs = self.standing_pose()
        self.ik.reset(self.legs.q_of(pos, np.eye(3), legs))
        self.estimator.reset(pos)
        self.segment = self.pattern.reset(t, lf, rf)
        self.queue = list(self.pattern.queue)
        for k in self.knee_pd:
            k.reset(KneeMode.EXTENSION)
        for c in self.clutch or ():
            c.reset()
        self.zmp_err, self._zmp_n = 0.0, 0
        self.swing_to: np.ndarray | None = None
        self.correction = 0.0
        self.status = WalkStatus.WALKING

    # --- the loop -------------------------------------------------------
    def step(self, t: float, sensors) -> WalkCommand:
        """Torques [N m] (actuator order) from one sensor sample at time ``t`` [s]."""
        enc = sensors.joint_pos[self._enc]  # drive encoders (fancy indexing: copies)
        leg_v = sensors.joint_vel[self._enc]
        leg_q = enc.copy()
        leg_q[self._gap_leg] += sensors.joint_pos[self._gap_enc]  # shank angle = drive + gap at the knees
        ff, ft = sensors.foot_force, sensors.foot_torque
        cop_l, fz_l = foot_cop(ff[0], ft[0], self.sole_mass)
        cop_r, fz_r = foot_cop(ff[1], ft[1], self.sole_mass)
        cops, fzs = (cop_l, cop_r), (fz_l, fz_r)
        self._advance(t, fzs)
        seg = self.segment
        p, v, a = seg.com.at(t - seg.t0)
        feet = self.pattern.feet
        fl, fr = feet[Side.LEFT], feet[Side.RIGHT]
        targets = [np.array([fl[0], fl[1], 0.0]), np.array([fr[0], fr[1], 0.0])]
        if seg.phase is Phase.SINGLE:
            tau = (t - seg.t0) / seg.duration
            sw = 0 if seg.support is Side.RIGHT else 1
            end = seg.swing_to.copy()
            end[0] += self.correction
            targets[sw] = swing_foot(tau, seg.swing_from, end, self.params.step_height, lift=self.params.swing_lift)
            if tau > 1.0:  # late: keep lowering until the impact is felt
                targets[sw][2] = -min(0.05 * (t - seg.t_end), 0.02)
        com = np.array([p[0], p[1], self.params.com_height])
        if seg.phase is Phase.SINGLE and self._kappa:
            k = int((t - seg.t0) * 1000.0)
            if 0 <= k < len(self._delta):
                com[0] += self._delta[k]
        q_des = self.ik.solve(IkTargets(left_foot=targets[0], right_foot=targets[1], com=com))
        # posture estimation (no IMU): flat support foot + encoders
        support = self._support_index(seg, fzs)
        flat = is_flat(cops[support], fzs[support], self.half_size, self.flat_params)
        foot_xy = [fl, fr]
        self.estimator.update(leg_q, support, foot_xy[support], flat)
        z = zmp(cops, fzs, foot_xy)
        zmp_ref = p - a / self.pattern.gam**2
        if seg.phase is Phase.SINGLE:
            self._equilibrium(t, seg, z)
        torque = self._torques(t, sensors, enc, leg_q, leg_v, q_des, seg, zmp_ref)
        return WalkCommand(
            torque, self.status, seg.phase, seg.step, com, zmp_ref, z, self.estimator.pos, self.estimator.rot,  # rebound, never written in place
            self.estimator.valid, (self.knee_pd[0].mode, self.knee_pd[1].mode), np.array(cops), np.array(fzs),
            np.array(foot_xy), -1 if seg.support is None else (0 if seg.support is Side.LEFT else 1),
        )

    def _support_index(self, seg: Segment, fzs) -> int:
        if seg.support is not None:
            return 0 if seg.support is Side.LEFT else 1
        return 0 if fzs[0] >= fzs[1] else 1

    def _equilibrium(self, t: float, seg: Segment, z: np.ndarray) -> None:
        """ZMP error (5.21) averaged over the single support so far; landing correction (5.22).

        The running mean (not the instantaneous error) is used because the swing leg's
        acceleration and deceleration move the ZMP back and forth within a step.
        """
        tau = (t - seg.t0) / seg.duration
        if math.isfinite(z[0]) and math.isfinite(z[1]) and tau < self.gains.correction_at:
            err = z[0] - self.pattern.feet[seg.support][0]
            self._zmp_n += 1
            self.zmp_err += (err - self.zmp_err) / self._zmp_n
            if tau > 0.3:
                self.correction = landing_correction(0.0, self.zmp_err, gain=self.params.zmp_gain, limit=self.params.zmp_correction_max)

    def _advance(self, t: float, fzs) -> None:
        seg = self.segment
        if seg.phase is Phase.SINGLE:
            sw = 1 if seg.support is Side.LEFT else 0
            tau = (t - seg.t0) / seg.duration
            if (tau >= 0.75 and fzs[sw] > self.gains.impact_fz) or t >= seg.t_end + 0.3:
                self._land(t, seg, sw)
            return
        if t < seg.t_end:
            return
        if seg.phase is not Phase.DOUBLE and not self.queue:
            self.status = WalkStatus.DONE
            return
        if seg.phase is Phase.DOUBLE:
            p, v, _ = seg.com.at(seg.duration)
            nxt = self.pattern.single(seg.t_end, p, v)
            self.segment = nxt
            self._delta = self._swing_offset(nxt)
            self.zmp_err, self.correction, self._zmp_n = 0.0, 0.0, 0
            self.knee_pd[1 if nxt.support is Side.LEFT else 0].set_mode(KneeMode.FLEXION)
            return
        self.segment = self.queue.pop(0)

    def _swing_offset(self, seg: Segment) -> np.ndarray:
        """Planned CoM offset over the single support (1 ms grid) against the swing leg's ZMP shift."""
        if not self._kappa:
            return np.zeros(0)
        dt = 1e-3
        tau = np.arange(0.0, seg.duration, dt) / seg.duration
        x = np.array([swing_foot(s, seg.swing_from, seg.swing_to, self.params.step_height, lift=self.params.swing_lift)[0] for s in tau])
        a = np.gradient(np.gradient(x, dt), dt)
        return swing_compensation(a, dt, kappa=self._kappa, gam=self.pattern.gam, ramp=max(1, len(a) // 10))

    def _land(self, t: float, seg: Segment, sw: int) -> None:
        p, v, _ = seg.com.at(t - seg.t0)
        xy = self.estimator.foot_world(sw)[:2] if self.estimator.valid else seg.swing_to + np.array([self.correction, 0.0])
        self.queue = self.pattern.land(t, p, v, seg.support.other, xy)
        self.segment = self.queue.pop(0)
        self.knee_pd[sw].set_mode(KneeMode.EXTENSION)

    def _torques(self, t: float, sensors, enc, leg_q, leg_v, q_des, seg: Segment, zmp_ref) -> np.ndarray:
        g = self.gains
        tau = np.zeros(self.n_act)
        ff = self._gravity(seg, zmp_ref) if g.gravity_ff else np.zeros(12)
        leg_tau = g.kp_leg * (q_des - leg_q) - g.kd_leg * leg_v + ff
        for side, i in enumerate(self._knees):
            if self.clutch is None:
                leg_tau[i] = self.knee_pd[side].step(t, q_des[i], enc[i], leg_v[i], ff[i])
            else:
                leg_tau[i] = self._clutch_torque(t, side, i, sensors, enc, leg_q, leg_v, q_des, ff[i])
        tau[self._act_leg] = leg_tau
        qo = sensors.joint_pos[self._other_enc]
        vo = sensors.joint_vel[self._other_enc]
        tau[self._other] = g.kp_other * (self._other_ref - qo) - g.kd_other * vo
        return np.minimum(np.maximum(tau, self._neg_eff, out=tau), self._eff, out=tau)

    def _clutch_torque(self, t: float, side: int, i: int, sensors, enc, leg_q, leg_v, q_des, ff: float) -> float:
        drive_v = float(leg_v[i])
        shank_v = drive_v + float(sensors.joint_vel[self._shank_enc[side]])
        mode = ClutchMode.EXTENSION if self.knee_pd[side].mode is KneeMode.EXTENSION else ClutchMode.FLEXION
        clutch = self.clutch[side]
        tau = clutch.step_values(t, float(enc[i]), drive_v, float(leg_q[i]), shank_v, mode, float(q_des[i]))
        if clutch.phase is KneePhase.CONTACT:
            tau += ff
        return tau

    def _gravity(self, seg: Segment, zmp_ref) -> np.ndarray:
        """Static joint torques at the IK solution with the weight shared by the feet (ZMP-based)."""
        m, d = self.legs.model, self.ik.data
        gq = pin.computeGeneralizedGravity(m, d, self.ik.q)
        J = self.ik.jacobian[:12]  # feet Jacobians of the IK's last iterate (LOCAL_WORLD_ALIGNED)
        if seg.support is Side.LEFT:
            wl = 1.0
        elif seg.support is Side.RIGHT:
            wl = 0.0
        else:
            yl, yr = self.pattern.feet[Side.LEFT][1], self.pattern.feet[Side.RIGHT][1]
            wl = min(max(float((zmp_ref[1] - yr) / (yl - yr)), 0.0), 1.0)
        return contact_torques(gq, J, foot_weights(wl), self._v_leg)


def _subtree_mass(spec, joint_name: str) -> float:
    """Mass [kg] of everything below joint ``joint_name`` (one leg)."""
    children: dict[str, list[str]] = {}
    for j in spec.joints:
        children.setdefault(j.parent, []).append(j.child)
    todo, mass = [spec.joint(joint_name).child], 0.0
    while todo:
        name = todo.pop()
        mass += spec.link(name).inertial.mass
        todo += children.get(name, [])
    return mass
