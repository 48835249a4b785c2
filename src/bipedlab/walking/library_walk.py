r"""Walking a gait library's optimized steps under whole-body inverse dynamics, on level ground and slopes.

:class:`LibraryWalkController` looks up one step of the library per step (the speed of the walk's
speed profile at that step, ramped by at most ``max_speed_change_m_s`` a step), anchors it at the
stance sole where that sole landed, and tracks it with :class:`~bipedlab.walking.wbc.InverseDynamicsQp`:

- posture task: the gait's joint trajectory (q, v and its accelerations as feed-forward; cubic Hermite between the
  nodes), the legs' part corrected by Jacobi Compensation so that the swing sole stays flat (the gaits pitch it
  toe-down, their toe below the ground), its upper body joined from where the last step left it;
- swing task: the gait's swing-sole trajectory (position, velocity, acceleration; the sole kept flat; on level
  ground its horizontal travel done ``swing_lead`` of the step early and ``swing_lift_m`` higher), blended from
  where it lifted off to a landing point moved by the DCM error (a capture-point step adjustment);
- CoM task: the gait's CoM acceleration plus a PD on its CoM position and velocity (the feedback that the
  open-loop replay lacks), trunk task: the gait's pelvis orientation.

On a slope of angle :math:`\alpha` (positive uphill, along x), :class:`SlopeAdaptation`:

- ``COMPENSATION`` (thesis sec. 4.1): the level gait's soles follow the ground (height :math:`x \tan\alpha`,
  pitched by :math:`-\alpha`), the CoM and pelvis ride the ground under the CoM (lowered by half a step's rise),
  the trunk stays upright, and Jacobi Compensation (:class:`~bipedlab.posture.JacobiCompensator`, SR-inverse)
  corrects the legs' joint trajectory so that both soles take these poses relative to the pelvis;
- ``LIBRARY``: the library's gait for the slope, rotated onto it (beyond the library's slopes: compensated
  for the rest);
- ``NONE``: the level gait as it is, each step relative to the height of its stance sole.

Every step lasts its gait's time: a swing sole that touches down before the end carries the robot from then on
(double support for the rest of the step), so every new gait starts in phase with the robot. After the last step
(and one closing step, or ``closing_steps``) both soles carry the robot and the CoM is brought to rest between them;
the braking stop (``closing_brake``, ``closing_swing_lead``, ``stop_unlatch``, off by default) brakes in the closing step
and lands it early; the capture stop (``capture_stop``, off by default) runs the closing steps and the standing under a DCM
law whose ZMP is held on the soles' CoP polygon, as the QP's hard CoM rows (docs/library_walk.md, "The capture stop":
with 3 closing steps every measured walk of prototype17's fast gaits on App. A's drives and on the spec's ideal drives
that walked its steps stood; on unlimited drives and the BLDC design it stands less often than the default).

Each step's reference is anchored, along the walk, where the gait put its stance sole (``anchor_to_plan``), across the
walk where that sole landed: a swing sole that lands past its aim is not walked on, and the walked speed is the gait's
(docs/library_walk.md, "Where the swing sole lands").
"""

from __future__ import annotations

import dataclasses
import enum
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from scipy.interpolate import CubicHermiteSpline
from scipy.spatial.transform import Rotation

from bipedlab.balance import support_polygon
from bipedlab.dynamics.pinocchio_model import RobotModel
from bipedlab.exceptions import ConfigError
from bipedlab.gait.whole_body.result import WholeBodyResult
from bipedlab.posture import CompensationParams, Configuration, FrameTask, InverseKind, JacobiCompensator, OrientationTask
from bipedlab.walking.ik import LegModel
from bipedlab.walking.stance_estimate import StanceEstimator, StanceInput
from bipedlab.walking.wbc import InverseDynamicsQp, SwingTarget, WbcGains, WbcTargets

CONTACT_FRACTION = 0.15  # a planned sole counts as loaded once it carries this share of the weight
LANDED_HEIGHT_M = 0.006  # a sole lower than this over the ground has landed
SPEED_OFFSET_MAX_M_S = 0.3  # the speed feedback changes the looked-up speed by at most this [m/s]
COMPENSATION_ITERATIONS = 60  # at most this many compensator ticks per reference sample (each removes compensation_gain of the error)
COMPENSATION_TOL = 1e-4  # until the soles' error is below this [m, rad]
# the gait's joint trajectory weighs ten times the inverse dynamics' default in the library walk: it is a dynamically
# consistent plan (measured: prototype17 0.3 m/s, 0.2 s steps within the spec's 12 N m: 4 steps with 0.1, 10 and standing with 1)
LIBRARY_WBC_GAINS = WbcGains(w_posture=1.0)


class SlopeAdaptation(enum.Enum):
    """How the walk meets a slope.

    NONE: the level gait as it is, each step relative to its stance sole's height.
    COMPENSATION: the level gait, corrected by Jacobi Compensation so that the soles meet the slope (sec. 4.1).
    LIBRARY: the library's gait for the slope (optimized under the tilted gravity), rotated onto it; beyond the
    library's slopes, the nearest one corrected by Jacobi Compensation for the rest.
    """

    NONE = "none"
    COMPENSATION = "compensation"
    LIBRARY = "library"


class LibraryPhase(enum.Enum):
    WALK = "walk"
    STOP = "stop"


@dataclass(frozen=True, kw_only=True)
class LibraryWalkParams:
    """What to walk and how hard to hold it.

    Attributes:
        speed_profile: forward speeds [m/s], spread evenly over the steps (0.2, 0.5, 0.3: a third each).
        step_time_s: step time of every looked-up gait [s]. steps: steps to walk (>= 1).
        slope_deg: ground slope along x [deg], positive uphill.
        adaptation: how the gait meets the slope (:class:`SlopeAdaptation`).
        max_speed_change_m_s: largest speed change from one step to the next [m/s].
        closing_speed_m_s: the walk ends with steps slowing down to this speed [m/s] (a library clips it to its grid;
            None: one closing step at the last speed), then both soles carry the robot and the CoM comes to rest
            between them. Measured on 15 walks, slowing to 0.1 or 0.2 m/s did not stand more often than one step at
            the last speed (the slower gaits' arms differ the most).
        com_kp, com_kd: CoM feedback about the gait's CoM [1/s^2], [1/s].
        stop_com_kp, stop_com_kd: CoM feedback while coming to rest after the last step.
        joint_stiffness: share of the joint servo's PD kept around the inverse dynamics' torques.
        step_adjustment: gain of the DCM error on the swing sole's landing point [-]; max_step_adjustment_m: its bound [m].
        compensation_gain: Jacobi Compensation's Gamma_P times the control period (per tick), in (0, 1].
        touchdown_fraction: a swing sole that touches down (F/T above 15 % of the weight, less than 6 mm over the
            ground) after this share of its step carries the robot from then on.
        early_landing_ends_step: such a touch-down also ends the step (the next gait starts at once); False: the step
            keeps its gait's time, both soles loaded for the rest of it (measured: 0.5 m/s, 0.3 s steps on App. A's
            drives, 20 steps either way with ``swing_lead`` 0.15, but the steps cut short at 0.18-0.3 s put every new
            gait out of phase with the robot when they end early).
        posture_feedforward: the gait's joint accelerations enter the posture task (else only its angles and speeds).
        flat_swing: the legs' joint trajectory corrected by Jacobi Compensation so that the swing sole stays flat (as the
            swing task holds it): the optimized gaits pitch the swing sole up to 15 deg toe-down, its toe 4.5 mm below
            the ground (their clearance holds at the sole's centre only), and the posture and swing tasks fought
            (without it: 1 step at 0.5 m/s on App. A's drives).
        swing_lead: share of the step by which the swing sole's horizontal travel is done early (time-warped): a sole
            that touches down from 80 % of the step has made its step (without: 0.41 m/s measured from the 0.5 m/s
            gait, 0.2 falls at once; 0.1 walked it at 0.50 m/s). Level ground only: on one test library -10 deg down
            walked 5 of 10 steps with it, 10 and standing without. Off by default since the IMU-rate estimate
            (``base_rate_from_imu``): the 0.5 m/s, 0.3 s gait on App. A's drives with 0.15 made its 20 steps at 0.76-0.82 m/s
            and fell in the standing on three library builds (the swing sole, 18 % faster, lagged on the drives' torque-speed
            line, current-limited 12-13 % of the leg samples, the steps landed 0.25 m apart for the gait's 0.15); with 0 it
            walked 0.56-0.59 m/s and stood on all three (current-limited 4 %), and on spec and unlimited drives stood too.
        swing_lift_m: extra swing height at mid-step [m] (16 s^2 (1 - s)^2 times this: the sole still lifts and lands at
            rest); level ground only. Measured at 0.5 m/s on App. A's drives: without it a neighbouring build of the
            same gait and the gaits at 0.31 and 0.333 s steps fell within 3 steps (the swing toe caught the floor at
            lift-off), with 0.02 m all four walked 20 steps and stood; on slopes it cost steps (+15 deg: 9 of 10 with it,
            10 and standing without; -15 deg: 4 of 10 with it).
        capture_closing_step: the closing step lands (by up to ``max_step_adjustment_m`` more) where the DCM predicted at
            its touch-down lies on the landing sole: a periodic gait's DCM runs ahead of the sole it lands on (by
            L / (exp(omega T) - 1) for steps L at step time T), and the robot stands after the walk only if it lies on
            the soles (measured: the 0.5 m/s, 0.3 s gait on unlimited drives, DCM 3 cm ahead of the front sole, 0.3 cm
            from its CoP bound: fell 0.9 s into the standing without it, stood with it). Level ground only: at -15 deg
            (compensated, 0.3 m/s, 0.2 s) the walk fell 1 s into the standing with it, stood without.
        base_rate_from_imu: on level ground, the base's angular velocity is the IMU orientation's rate and only the
            reference sole's centre is taken at rest (as ``DcmController``'s option of that name); else the whole sole
            (flat and at rest). Measured on the test library's 0.3 m/s, 0.2 s walk: the CoM velocity estimate's RMS error
            0.09 m/s with it, 0.20 without (0.04 and 0.19-0.21 with the swing lead 0.15; a sole rolling onto its heel or
            toe swung it by up to 1 m/s at 0.5 m/s).
            Not on slopes: there the compensated walk at -10 deg made 6 of 10 steps with it, 10 and standing without.
        closing_steps: at least this many closing steps (the last ones at the closing speed) before both soles carry the
            robot: a multi-step stop (docs/library_walk.md).
        capture_every_closing_step: every closing step, not only the last, lands by the capture rule of
            ``capture_closing_step``, its DCM at touch-down aimed at the next gait's DCM lead at its start (how far that
            gait's DCM lies ahead of its stance sole), scaled down to 0 over the closing steps. Measured on prototype17's
            0.8 m/s, 0.25 s gait (3 closing steps, with or without slowing to 0.6 m/s): no walk stood that did not stand
            without it (docs/library_walk.md, "The multi-step stop"); off by default.
        speed_feedback: the looked-up speed is the walk's less this gain times the accumulated error of the walked speed
            (the last two footprints' step lengths over the step time, against the speeds they were meant to walk), by at
            most 0.3 m/s. Measured (0.8 m/s, 0.25 s gait, gain 0.5 and 1): the walks went faster (BLDC drives 0.92 m/s
            against 0.88): a slower gait's shorter nominal steps do not set the walked step, the landing does; off.
        closing_brake: in the closing steps the CoM law is the stop's (PD ``stop_com_kp``/``stop_com_kd`` towards the
            middle between the stance sole and the gait's landing point, at rest) instead of the gait's CoM: the closing
            step brakes on the stance sole's toe. closing_swing_lead: a closing step's swing sole path (all three axes)
            time-warped to land this share of the step early (the last swing sole was 2-3 cm above the ground at the step's
            end). stop_unlatch: in the standing, a sole latched as loaded that carries < 2 % of the weight and is over
            6 mm above the ground is released and put back down. Measured together (lead 0.15), the fast stop:
            docs/library_walk.md, "A braking stop"; off by default.
        capture_stop: the closing steps and the standing after them run a capture-point (DCM) law instead of the gait's
            CoM and the standing's PD: the ZMP that brings the DCM xi = c + c'/omega to its target (in a closing step: the
            middle between the stance sole and the landing point at the step's end, p = (xi_T - xi e^(omega tau)) /
            (1 - e^(omega tau)) for the time tau left; standing: the middle of the soles, p = xi + capture_stop_gain
            (xi - xi_T)), held on the support polygon the inverse dynamics' CoP bound allows (the loaded soles' hull,
            ``WbcGains.cop_fraction`` of each half size), and the CoM acceleration omega^2 (c - p) that this ZMP gives. A
            DCM on the polygon is then stopped (the ZMP on it holds the DCM still while the CoM joins it), one beyond is
            braked as hard as the sole allows. capture_stop_gain: the standing's DCM convergence rate over omega. Measured
            with ``closing_steps`` 3 (docs/library_walk.md, "The capture stop"): on App. A's drives and the spec's ideal
            drives every walk of prototype17's 0.25-0.3 s gaits that walked its steps stood (rig up to 0.829 m/s; the
            default stop 7 of 16 and 0 of 6), on unlimited drives and BLDC designs not more often than the default (flight
            phases at the fast walk's touch-downs); off by default.
        anchor_to_plan: share, in [0, 1], of the way from where a swing sole landed to where the gait put it (along the
            walk, the gait's x) that the next step's reference is anchored at: 1 anchors every step at the gait's own
            landing point, the walk's steps a plan of the gait's step lengths that the CoM feedback holds the robot to,
            while across the walk and as the contact the sole stays where it landed; 0 anchors at the landing (before
            2026-12-22). The walked speed was set by the landing, not by the gait (docs/library_walk.md, "Where the swing
            sole lands"): on App. A's drives the swing sole lands 3-4 cm past its aim (it follows the gait's joints from a
            pelvis 2-3 cm ahead of the gait's), each step anchored there, and the 0.5-0.8 m/s gaits at 0.3 s steps walked
            14-17 % faster than their speed; with 1, 5-7 % (the stance sole creeps 6-9 mm forward in every stance, unseen
            by the estimate). Measured on prototype17 (rig, spec drives, the 5 deg slope): every demo walk stands.
    """

    speed_profile: tuple[float, ...] = (0.3,)
    step_time_s: float = 0.2
    steps: int = 10
    slope_deg: float = 0.0
    adaptation: SlopeAdaptation = SlopeAdaptation.COMPENSATION
    max_speed_change_m_s: float = 0.1
    closing_speed_m_s: float | None = None
    com_kp: float = 60.0
    com_kd: float = 15.0
    stop_com_kp: float = 40.0
    stop_com_kd: float = 14.0
    joint_stiffness: float = 0.3
    step_adjustment: float = 1.0
    max_step_adjustment_m: float = 0.05
    compensation_gain: float = 0.5
    touchdown_fraction: float = 0.6
    posture_feedforward: bool = True
    flat_swing: bool = True
    early_landing_ends_step: bool = False
    swing_lead: float = 0.0
    swing_lift_m: float = 0.02
    capture_closing_step: bool = True
    capture_every_closing_step: bool = False
    closing_steps: int = 1
    base_rate_from_imu: bool = True
    speed_feedback: float = 0.0
    closing_brake: bool = False
    closing_swing_lead: float = 0.0
    stop_unlatch: bool = False
    capture_stop: bool = False
    capture_stop_gain: float = 1.0
    anchor_to_plan: float = 1.0

    def __post_init__(self) -> None:
        if not self.speed_profile or not all(math.isfinite(v) and v >= 0 for v in self.speed_profile):
            raise ConfigError(f"speed profile must be speeds >= 0 [m/s], got {self.speed_profile!r}", field="speed_profile")
        if not (math.isfinite(self.step_time_s) and self.step_time_s > 0):
            raise ConfigError(f"step_time_s must be > 0 [s], got {self.step_time_s}", field="step_time_s")
        if self.steps < 1:
            raise ConfigError(f"steps must be >= 1, got {self.steps}", field="steps")
        if not (math.isfinite(self.slope_deg) and abs(self.slope_deg) < 45.0):
            raise ConfigError(f"slope must be in (-45, 45) deg, got {self.slope_deg}", field="slope")
        if self.closing_speed_m_s is not None and not (math.isfinite(self.closing_speed_m_s) and self.closing_speed_m_s >= 0):
            raise ConfigError(f"closing_speed_m_s must be >= 0 [m/s] or None, got {self.closing_speed_m_s}", field="closing_speed_m_s")
        if not isinstance(self.adaptation, SlopeAdaptation):
            raise ConfigError(f"adaptation must be one of {', '.join(a.value for a in SlopeAdaptation)}, got {self.adaptation!r}", field="adaptation")
        if not 0.0 <= self.touchdown_fraction <= 1.0:
            raise ConfigError(f"touchdown_fraction must be in [0, 1], got {self.touchdown_fraction}", field="touchdown_fraction")
        if not 0.0 <= self.swing_lead < 0.5:
            raise ConfigError(f"swing_lead must be in [0, 0.5), got {self.swing_lead}", field="swing_lead")
        if not (math.isfinite(self.swing_lift_m) and 0.0 <= self.swing_lift_m <= 0.1):
            raise ConfigError(f"swing_lift_m must be in [0, 0.1] m, got {self.swing_lift_m}", field="swing_lift_m")
        if self.closing_steps < 1:
            raise ConfigError(f"closing_steps must be >= 1, got {self.closing_steps}", field="closing_steps")
        if not 0.0 <= self.closing_swing_lead < 0.5:
            raise ConfigError(f"closing_swing_lead must be in [0, 0.5), got {self.closing_swing_lead}", field="closing_swing_lead")
        if not (math.isfinite(self.capture_stop_gain) and 0.0 < self.capture_stop_gain <= 10.0):
            raise ConfigError(f"capture_stop_gain must be in (0, 10], got {self.capture_stop_gain}", field="capture_stop_gain")
        if not (math.isfinite(self.speed_feedback) and self.speed_feedback >= 0.0):
            raise ConfigError(f"speed_feedback must be >= 0, got {self.speed_feedback}", field="speed_feedback")
        if not (math.isfinite(self.anchor_to_plan) and 0.0 <= self.anchor_to_plan <= 1.0):
            raise ConfigError(f"anchor_to_plan must be in [0, 1], got {self.anchor_to_plan}", field="anchor_to_plan")
        if not 0.0 < self.compensation_gain <= 1.0:
            raise ConfigError(f"compensation_gain must be in (0, 1], got {self.compensation_gain}", field="compensation_gain")

    def step_speeds(self) -> np.ndarray:
        """The speed of every step [m/s]: the profile's segment, ramped by ``max_speed_change_m_s`` a step, then the
        closing steps down to ``closing_speed_m_s`` (at least one)."""
        n = len(self.speed_profile)
        out, v = [], self.speed_profile[0]
        for k in range(self.steps):
            target = self.speed_profile[min(k * n // self.steps, n - 1)]
            v = v + float(np.clip(target - v, -self.max_speed_change_m_s, self.max_speed_change_m_s))
            out.append(v)
        close = v if self.closing_speed_m_s is None else self.closing_speed_m_s
        while True:
            v = max(v - self.max_speed_change_m_s, close) if v > close else v
            out.append(v)
            if v <= close + 1e-12:
                break
        out += [v] * max(self.closing_steps - (len(out) - self.steps), 0)
        return np.array(out)


class LibraryCommand(NamedTuple):
    """One tick's joint command (actuator order), as :class:`bipedlab.sim.dcm_walk.JointServo` reads it, with the
    estimated CoM ``com`` [m] and its velocity ``com_v`` [m/s] and the CoM reference ``com_ref`` [m]."""

    q_des: np.ndarray
    v_des: np.ndarray
    tau_ff: np.ndarray
    stiffness: np.ndarray
    swing: np.ndarray
    torque_limit: np.ndarray
    phase: LibraryPhase
    step: int
    com: np.ndarray
    com_ref: np.ndarray
    com_v: np.ndarray


class StepReference(NamedTuple):
    """One step of the gait, sampled every control period, in the world (arrays: time along axis 0).

    Attributes:
        t0: start time [s]. stance: 0 left, 1 right. joints_q, joints_v: (n, m) the model's joints [rad, rad/s].
        com, com_v, com_a: (n, 3). soles, soles_v, soles_a: (n, 2, 3) sole origins. sole_rot: (n, 2, 3, 3).
        trunk_rot: (n, 3, 3) pelvis orientation. base: (n, 3) pelvis position [m].
    """

    t0: float
    stance: int
    joints_q: np.ndarray
    joints_v: np.ndarray
    joints_a: np.ndarray
    joints_u: np.ndarray
    com: np.ndarray
    com_v: np.ndarray
    com_a: np.ndarray
    soles: np.ndarray
    soles_v: np.ndarray
    soles_a: np.ndarray
    sole_rot: np.ndarray
    trunk_rot: np.ndarray
    base: np.ndarray


def _smoothstep(s: float, duration_s: float) -> tuple[float, float]:
    """3 s^2 - 2 s^3 and its time derivative [1/s] over ``duration_s``."""
    return 3 * s**2 - 2 * s**3, (6 * s - 6 * s**2) / duration_s


def _sole_corners(center: np.ndarray, rot: np.ndarray, half: np.ndarray) -> np.ndarray:
    """The four ground-plane corners (4, 2) of a sole at ``center`` with rotation ``rot`` and half sizes ``half`` (x, y)."""
    signs = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])
    return center[:2] + (signs * half[:2]) @ rot[:2, :2].T


def _ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


class LibraryWalkController:
    """Feedback tracking of looked-up library gaits (see the module doc).

    Args:
        robot: the controller's model of the robot (all joints of the gaits).
        lookup: ``lookup(speed_m_s, step_time_s, slope_deg) -> WholeBodyResult``, a gait (left stance) whose
            ``options.slope_deg`` is the slope it was made for (a library clips to its grid).
        params: the walk. joint_names: encoder order. actuator_names: command order.
        dt: control period [s]. effort_limit, velocity_limit: per actuator [N m], [rad/s] (inf: none).
        motor_line: per actuator name, a DC drive's (stall torque [N m], no-load speed [rad/s]).
        gains: the inverse dynamics' task gains and weights (default ``LIBRARY_WBC_GAINS``).
    """

    def __init__(self, robot: RobotModel, lookup, params: LibraryWalkParams, *, joint_names, actuator_names, dt: float,
                 effort_limit: dict[str, float], velocity_limit: dict[str, float], motor_line: dict[str, tuple[float, float]] | None = None, gains: WbcGains | None = None) -> None:
        spec = robot.spec
        self.robot, self.lookup, self.params, self.dt = robot, lookup, params, dt
        legs_all = tuple(spec.legs["left"]) + tuple(spec.legs["right"])
        an, jn = list(actuator_names), list(joint_names)
        upper = tuple(n for n in an if n not in legs_all)
        self.legs = LegModel.build(robot, free=upper)
        self.names = tuple(self.legs.leg_joints) + tuple(self.legs.free_joints)
        missing = [n for n in self.names if n not in jn]
        if missing:
            raise ConfigError(f"robot {spec.name!r}: joints {missing} have no encoder", field="robot")
        self._enc = np.array([jn.index(n) for n in self.names])
        self._act = np.array([an.index(n) for n in self.names])
        self.n_act = len(an)
        feet = {f.side: f for f in spec.feet}
        self.half = [np.array(feet["left"].half_size), np.array(feet["right"].half_size)]
        line = None
        if motor_line:
            line = (np.array([motor_line.get(n, (np.inf, np.inf))[0] for n in self.names]), np.array([motor_line.get(n, (np.inf, np.inf))[1] for n in self.names]))
        limits = dict(sole_half_sizes=self.half, effort_limit=np.array([effort_limit.get(n, np.inf) for n in self.names]),
                      velocity_limit=np.array([velocity_limit.get(n, np.inf) for n in self.names]), dt=dt, motor_line=line)
        self.wbc = InverseDynamicsQp(self.legs, **limits, gains=gains or LIBRARY_WBC_GAINS)
        # the capture stop's CoM law as the QP's equality (its ZMP is on the CoP polygon by construction): the same QP, hard CoM rows
        self._stop_wbc = InverseDynamicsQp(self.legs, **limits, gains=dataclasses.replace(self.wbc.gains, com_xy_hard=True)) if params.capture_stop else None
        self.model, self.data = self.legs.model, self.legs.model.createData()
        self.mass = float(pin.computeTotalMass(self.model))
        self.stance = StanceEstimator(self.legs, imu_frame=spec.imu)
        self._ref_data = self.model.createData()
        self._tan = math.tan(math.radians(params.slope_deg))
        self._rot_slope = _ry(-math.radians(params.slope_deg))
        self.speeds = params.step_speeds()
        conf = Configuration(robot, self.legs.leg_joints)
        base = spec.root_link
        tasks = [t for f in (feet["left"].name, feet["right"].name) for t in (FrameTask(f, relative_to=base), OrientationTask(f, relative_to=base))]
        self._comp = JacobiCompensator(conf, tasks, CompensationParams(gain_p=params.compensation_gain / dt, inverse=InverseKind.SR, k=1e-6, ctrl_dt=dt, velocity_limit=1e3))
        self._robot_q_legs = np.array([robot.joint_q_index[n] for n in self.legs.leg_joints])
        self._gait_cache: dict[float, WholeBodyResult] = {}
        self._lead_cache: dict[float, float] = {}

    # --- the reference ------------------------------------------------------
    def gait(self, speed: float) -> WholeBodyResult:
        key = round(float(speed), 9)
        if key not in self._gait_cache:
            slope = self.params.slope_deg if self.params.adaptation is SlopeAdaptation.LIBRARY else 0.0
            self._gait_cache[key] = self.lookup(key, self.params.step_time_s, slope)
        return self._gait_cache[key]

    def lookup_speed(self, k: int) -> float:
        """The speed step ``k``'s gait is looked up at [m/s]: the walk's speed for that step, less the accumulated
        speed error (``speed_feedback``), in steps of 0.01 m/s (the lookups are cached)."""
        return round(max(float(self.speeds[min(k, len(self.speeds) - 1)]) + self._speed_offset, 0.0), 2) if self.params.speed_feedback else float(self.speeds[k])

    def _q_of(self, names, qrow: np.ndarray, cols: np.ndarray | None = None) -> np.ndarray:
        q = pin.neutral(self.model)
        q[:3] = qrow[:3]
        q[3:7] = Rotation.from_euler("ZYX", qrow[3:6]).as_quat()  # x, y, z, w: Pinocchio's order
        q[self.legs.joint_q_index] = qrow[self._gait_cols if cols is None else cols]
        return q

    def step_reference(self, k: int, t0: float, anchor: np.ndarray, stance_z: float) -> StepReference:
        """Step ``k`` of the walk from ``t0`` [s], its stance sole's origin put at ``anchor`` (x, y) [m]."""
        g = self.gait(self.lookup_speed(k))
        self._gait_cols = np.array([g.names.index(n) for n in self.names])
        q, v = g.q_full, g.v_full
        u = g.u
        if k % 2:
            q, v = q @ g.mirror.T, v @ g.mirror.T
            ua = g.actuated
            u = u @ g.mirror[np.ix_(ua, ua)].T
        T = g.step_time_s
        spline = CubicHermiteSpline(g.t, q, v, axis=0)
        ts = np.arange(0.0, T + 0.5 * self.dt, self.dt)
        Q, V, A = spline(ts), spline(ts, 1), spline(ts, 2)
        stance = k % 2
        m, d = self.model, self._ref_data
        n = len(ts)
        com, soles, rots, trunk = np.zeros((n, 3)), np.zeros((n, 2, 3)), np.zeros((n, 2, 3, 3)), np.zeros((n, 3, 3))
        base = np.zeros((n, 3))
        for i in range(n):
            qq = self._q_of(g.names, Q[i])
            pin.forwardKinematics(m, d, qq)
            pin.updateFramePlacements(m, d)
            com[i] = pin.centerOfMass(m, d, qq)
            for s in (0, 1):
                M = d.oMf[self.legs.foot_frames[s]]
                soles[i, s], rots[i, s] = M.translation, M.rotation
            trunk[i], base[i] = d.oMi[1].rotation, qq[:3]
        yaw = np.arctan2(rots[:, :, 1, 0], rots[:, :, 0, 0])  # the soles kept flat (the gait's clearance holds at the sole's
        c, s_ = np.cos(yaw), np.sin(yaw)                       # centre only: a swing sole pitched toe-down scuffs)
        rots = np.zeros_like(rots)
        rots[..., 0, 0], rots[..., 0, 1], rots[..., 1, 0], rots[..., 1, 1], rots[..., 2, 2] = c, -s_, s_, c, 1.0
        a_g = math.radians(float(g.options.slope_deg))  # the gait's own slope (its floor), rotated onto the world's
        Rg = _ry(-a_g)
        com, soles, base = com @ Rg.T, soles @ Rg.T, base @ Rg.T
        rots, trunk = np.einsum("ij,nsjk->nsik", Rg, rots), np.einsum("ij,njk->nik", Rg, trunk)
        d = anchor - soles[0, stance, :2]
        shift = np.r_[d, math.tan(a_g) * d[0]]  # along the gait's floor
        com, soles, base = com + shift, soles + shift, base + shift
        joints_q, joints_v, joints_a = Q[:, self._gait_cols].copy(), V[:, self._gait_cols].copy(), A[:, self._gait_cols].copy()
        u_cols = [g.joints.index(nm) for nm in self.names]
        joints_u = np.stack([np.interp(ts, g.t, u[:, c]) for c in u_cols], axis=1)
        residual = math.radians(self.params.slope_deg) - a_g
        self._shape_swing(soles, 1 - stance, closing=k >= self.params.steps)
        if self.params.adaptation is not SlopeAdaptation.NONE and abs(residual) > 1e-9:
            dtan = self._tan - math.tan(a_g)
            # the CoM rides the ground under it, lowered by the most a sole lies below it (half a step's rise):
            # the level gait's nearly straight stance knee cannot reach a sole lower than the gait's
            lift = dtan * com[:, 0] - abs(dtan) * 0.5 * abs(g.step_length_m)
            com[:, 2] += lift
            base[:, 2] += lift
            soles[:, :, 2] += dtan * soles[:, :, 0]
            rots = np.einsum("ij,nsjk->nsik", _ry(-residual), rots)
            compensate = True
        else:
            dz = stance_z - soles[0, stance, 2]
            com[:, 2] += dz
            soles[:, :, 2] += dz
            base[:, 2] += dz
            compensate = self.params.flat_swing
        if compensate:  # the legs' joints such that the soles take these (flat) poses: the posture and swing tasks agree
            n_legs = len(self.legs.leg_joints)
            joints_q[:, :n_legs] = self._compensate(Q, g, base, trunk, soles, rots)
            joints_v[:, :n_legs] = np.gradient(joints_q[:, :n_legs], self.dt, axis=0)
            joints_a[:, :n_legs] = np.gradient(joints_v[:, :n_legs], self.dt, axis=0)
        grad = lambda x: np.gradient(x, self.dt, axis=0)  # noqa: E731
        return StepReference(t0, stance, joints_q, joints_v, joints_a, joints_u, com, grad(com), grad(grad(com)), soles, grad(soles), grad(grad(soles)), rots, trunk, base)

    def _shape_swing(self, soles: np.ndarray, side: int, *, closing: bool = False) -> None:
        """The swing sole's path (in place): its horizontal travel done ``swing_lead`` of the step early (time-warped), and
        ``swing_lift_m`` x 16 s^2 (1 - s)^2 higher, so that a sole that touches down before the step's end has made its step."""
        p = self.params
        n = len(soles) - 1
        s = np.arange(n + 1) / n
        if self.params.slope_deg != 0.0:  # on a slope the gait's own swing walked better (measured, see the params)
            return
        if p.swing_lead > 0:
            w = np.minimum(s / (1.0 - p.swing_lead), 1.0) * n
            for ax in (0, 1):
                soles[:, side, ax] = np.interp(w, np.arange(n + 1), soles[:, side, ax])
        soles[:, side, 2] += p.swing_lift_m * 16 * s**2 * (1 - s) ** 2  # lifts and lands at rest, as the gait's sole
        if closing and p.closing_swing_lead > 0:  # a closing step's sole lands early (all of its path time-warped)
            w = np.minimum(s / (1.0 - p.closing_swing_lead), 1.0) * n
            for ax in (0, 1, 2):
                soles[:, side, ax] = np.interp(w, np.arange(n + 1), soles[:, side, ax])

    def _compensate(self, Q, g, base, trunk, soles, rots) -> np.ndarray:
        """The legs' joint trajectory corrected by Jacobi Compensation so that the soles take ``soles``/``rots``
        relative to the pelvis (``base``, ``trunk``): the compensator iterated at the corrected angles themselves."""
        comp = self._comp
        legs_cols = np.array([g.names.index(n) for n in self.legs.leg_joints])
        out = np.zeros((len(Q), len(legs_cols)))
        for i in range(len(Q)):
            targets = []
            for s in (0, 1):
                targets.append(trunk[i].T @ (soles[i, s] - base[i]))
                targets.append(pin.log3(trunk[i].T @ rots[i, s]))
            x_d = np.concatenate(targets)
            q_t = Q[i, legs_cols]
            for _ in range(COMPENSATION_ITERATIONS):  # warm from the previous sample's correction
                cmd = comp.step(0.0, q_t + comp.q_c, q_t, x_d)
                if float(np.abs(cmd.error).max()) < COMPENSATION_TOL:
                    break
            out[i] = q_t + comp.q_c
        return out

    # --- estimation -----------------------------------------------------------
    def _estimate(self, qj: np.ndarray, vj: np.ndarray, ref: int, imu_quat: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Base pose from the footprint of sole ``ref`` through its leg and the IMU; base twist with that sole at rest:
        ``(q, v, com, vcom)``, the configuration, its velocity, and the CoM and its velocity there.

        With an IMU the base's angular velocity is the IMU orientation's rate over the control period and only the
        sole's centre is taken at rest (as ``DcmController``'s ``base_rate_from_imu``): a sole that rolls onto its heel,
        toe or edge then does not swing the CoM velocity by its roll rate times the leg's length (``base_rate_from_imu``,
        level ground). Without (prototype17, 0.5 m/s gait, unlimited drives): the CoM velocity estimate was off by up to
        1 m/s, and the DCM step adjustment flipped between its +-5 cm bounds from tick to tick."""
        pos, rot = self.footprint[ref]
        R_prev = self._base_rot
        rate = R_prev is not None and self.params.base_rate_from_imu and self.params.slope_deg == 0.0
        est = self.stance.estimate(StanceInput(qj, vj, ref, imu_quat, pos, rot, np.eye(3) if R_prev is None else R_prev, rate, self.dt, None, False))
        self._base_rot = est.base_rot
        return est.q, est.v, est.com, est.vcom

    def _height(self, q: np.ndarray, side: int) -> float:
        """Estimated height of a sole above the (known) ground [m]."""
        pos, _ = self._sole_pose(q, side)
        return float(pos[2] - self._tan * pos[0])

    def _sole_pose(self, q: np.ndarray, side: int) -> tuple[np.ndarray, np.ndarray]:
        pin.forwardKinematics(self.model, self.data, q)
        M = pin.updateFramePlacement(self.model, self.data, self.legs.foot_frames[side])
        return M.translation.copy(), M.rotation.copy()

    # --- the loop ------------------------------------------------------------
    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        """The walk's start: the first step's first sample as the reduced model's ``(q, v)`` (world frame)."""
        self.reset(0.0)
        r = self.ref
        q = pin.neutral(self.model)
        q[:3] = self._base0
        q[3:7] = pin.Quaternion(r.trunk_rot[0]).coeffs()
        q[self.legs.joint_q_index] = r.joints_q[0]
        v = np.zeros(self.model.nv)
        v[self.legs.joint_v_index] = r.joints_v[0]
        v[:3] = r.trunk_rot[0].T @ self._base_v0  # Pinocchio's free flyer: the base's linear velocity in its own frame
        v[3:6] = r.trunk_rot[0].T @ self._base_w0
        return q, v

    def reset(self, t: float) -> None:
        """Start at step 0 (left stance) at time ``t`` [s], the gait's own frame as the world."""
        self._step_lengths: list[float] = []
        self._speed_offset = 0.0
        g = self.gait(self.speeds[0])
        self.k, self.phase = 0, LibraryPhase.WALK
        stance_z = 0.0
        self.ref = self.step_reference(0, t, self._gait_sole_xy(g), stance_z)
        g = self.gait(self.speeds[0])
        self._base0 = self.ref.base[0].copy()
        self._base_v0 = (self.ref.base[1] - self.ref.base[0]) / self.dt
        yaw, pitch = g.q_full[0, 3], g.q_full[0, 4]
        Rz, Rzy = Rotation.from_euler("z", yaw).as_matrix(), Rotation.from_euler("ZY", [yaw, pitch]).as_matrix()
        w = g.v_full[0, 3] * np.array([0, 0, 1.0]) + g.v_full[0, 4] * Rz[:, 1] + g.v_full[0, 5] * Rzy[:, 0]
        self._base_w0 = _ry(-math.radians(float(g.options.slope_deg))) @ w
        self.footprint = [(self.ref.soles[0, s].copy(), self.ref.sole_rot[0, s].copy()) for s in (0, 1)]
        self.loaded = [True, False]
        self.touchdowns = 0
        self._landed = False
        self._base_rot: np.ndarray | None = None
        self.t_stop: float | None = None
        self._swing_off0: np.ndarray | None = None

    def _gait_sole_xy(self, g: WholeBodyResult) -> np.ndarray:
        self._gait_cols = np.array([g.names.index(n) for n in self.names])
        qq = self._q_of(g.names, g.q_full[0])
        pin.forwardKinematics(self.model, self._ref_data, qq)
        return pin.updateFramePlacement(self.model, self._ref_data, self.legs.foot_frames[0]).translation[:2].copy()

    def _swing_target(self, r: StepReference, i: int, side: int, c: np.ndarray, vc: np.ndarray) -> SwingTarget:
        """The gait's swing sole, blended from where it lifted off (``_swing_off0``) to the landing point moved by the
        DCM error (capture-point step adjustment, gain ``step_adjustment``), smoothstep over the step."""
        n = len(r.com) - 1
        b, db = _smoothstep(i / n, n * self.dt)
        omega = math.sqrt(9.81 / max(r.com[i, 2] - r.soles[i, r.stance, 2], 0.05))
        e = (c[:2] + vc[:2] / omega) - (r.com[i, :2] + r.com_v[i, :2] / omega)
        lim = self.params.max_step_adjustment_m
        e = np.clip(self.params.step_adjustment * e, -lim, lim)
        last = self.k == len(self.speeds) - 1
        closing = last or (self.params.capture_every_closing_step and self.k >= self.params.steps)
        if self.params.capture_closing_step and self.params.slope_deg == 0.0 and self.phase is LibraryPhase.WALK and closing:
            # the closing step lands so that the DCM predicted at its touch-down (the stance sole's centre as the ZMP:
            # xi(T) = p + (xi(t) - p) exp(omega (T - t))) lies on the landing sole, not ahead of it; a closing step that
            # another follows: that it lies as far ahead of the landing sole as the next gait's DCM at its start
            heading = self.footprint[r.stance][1][:2, 0] / max(float(np.linalg.norm(self.footprint[r.stance][1][:2, 0])), 1e-9)  # along the stance sole
            p_st = self.footprint[r.stance][0][:2]
            xi_end = p_st + (c[:2] + vc[:2] / omega - p_st) * math.exp(omega * (n - i) * self.dt)
            n_close, j = len(self.speeds) - self.params.steps, self.k - self.params.steps + 1  # closing step j of n_close
            lead = 0.0 if last else self._start_dcm_lead(self.lookup_speed(self.k + 1), omega) * (n_close - j) / n_close
            ahead = float(heading @ (xi_end - (r.soles[-1, side, :2] + e))) - lead
            e = e + heading * min(max(ahead, 0.0), lim)
        end = np.r_[e, self._tan * e[0] if self.params.adaptation is not SlopeAdaptation.NONE else 0.0]
        off = (1 - b) * self._swing_off0 + b * end
        return SwingTarget(r.soles[i, side] + off, r.soles_v[i, side] + db * (end - self._swing_off0), r.soles_a[i, side], r.sole_rot[i, side])

    def _start_dcm_lead(self, speed: float, omega: float) -> float:
        """How far the DCM of the gait at ``speed`` lies ahead of its stance sole at its start, along its heading [m]."""
        key = round(float(speed), 9)
        if key not in self._lead_cache:
            g = self.gait(key)
            cols = np.array([g.names.index(n) for n in self.names])
            spline = CubicHermiteSpline(g.t, g.q_full, g.v_full, axis=0)
            d, pts = self._ref_data, []
            for qrow in (spline(0.0), spline(self.dt)):  # the CoM's speed by a control period's difference
                com = pin.centerOfMass(self.model, d, self._q_of(g.names, qrow, cols)).copy()
                pts.append((com, pin.updateFramePlacement(self.model, d, self.legs.foot_frames[0]).translation.copy()))
            (c0, s0), (c1, _) = pts
            self._lead_cache[key] = float((c0[0] + (c1[0] - c0[0]) / self.dt / omega) - s0[0])
        return self._lead_cache[key]

    def _capture_acc(self, c: np.ndarray, vc: np.ndarray, goal: np.ndarray, contacts, *, tau: float | None) -> np.ndarray:
        """The CoM acceleration (x, y) of the capture stop (``capture_stop``): the ZMP that takes the DCM to ``goal`` in
        the time ``tau`` left (None: at the rate ``capture_stop_gain`` omega), held on the loaded soles' CoP polygon."""
        z = c[2] - 0.5 * (self.footprint[0][0][2] + self.footprint[1][0][2])
        omega = math.sqrt(9.81 / max(z, 0.05))
        xi = c[:2] + vc[:2] / omega
        if tau is None:
            zmp = xi + self.params.capture_stop_gain * (xi - goal)
        else:
            grow = math.exp(omega * max(tau, self.dt))  # xi(T) = p + (xi - p) grow = goal
            zmp = (goal - xi * grow) / (1.0 - grow)
        frac = self.wbc.gains.cop_fraction
        corners = np.vstack([_sole_corners(self.footprint[s][0], self.footprint[s][1], frac * self.half[s]) for s in (0, 1) if contacts[s]])
        zmp = support_polygon(corners).nearest(zmp)
        return omega**2 * (c[:2] - zmp)

    def _reference_sole(self, fz: np.ndarray) -> int:
        """The sole the base estimate hangs on: the loaded one, of two the one that carries more (F/T), else the stance."""
        if self.loaded[0] and self.loaded[1] and np.all(np.isfinite(fz)):
            return int(fz[1] > fz[0])
        if self.loaded[self.ref.stance] or not self.loaded[1 - self.ref.stance]:
            return self.ref.stance
        return 1 - self.ref.stance

    def _set_footprint(self, q: np.ndarray, side: int) -> None:
        """The sole's footprint where the estimate ``q`` puts it: on the known ground, flat, at its measured heading."""
        pos, rot = self._sole_pose(q, side)
        yaw = math.atan2(rot[1, 0], rot[0, 0])
        c, s = math.cos(yaw), math.sin(yaw)
        pos[2] = self._tan * pos[0]
        self.footprint[side] = (pos, self._rot_slope @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]))

    def _advance(self, t: float, q: np.ndarray) -> None:
        """The step's time is up: the swing sole's footprint is where it is; the next step, or the stop."""
        sw = 1 - self.ref.stance
        planned = self.ref.soles[-1, sw, :2].copy()  # where the gait lands this step, from this step's anchor
        self._set_footprint(q, sw)
        self.loaded[sw] = False
        self._landed = False
        st = self.ref.stance
        heading = self.footprint[st][1][:2, 0] / max(float(np.linalg.norm(self.footprint[st][1][:2, 0])), 1e-9)
        self._step_lengths.append(float(heading @ (self.footprint[sw][0][:2] - self.footprint[st][0][:2])))
        if self.params.speed_feedback and len(self._step_lengths) >= 3:  # the walked speed of the last two steps against
            walked = 0.5 * (self._step_lengths[-1] + self._step_lengths[-2]) / self.params.step_time_s  # what they were meant to walk
            meant = 0.5 * (self.speeds[self.k] + self.speeds[self.k - 1])
            self._speed_offset = float(np.clip(self._speed_offset - self.params.speed_feedback * (walked - meant), -SPEED_OFFSET_MAX_M_S, SPEED_OFFSET_MAX_M_S))
        self.k += 1
        if self.k >= len(self.speeds):
            self.phase, self.t_stop = LibraryPhase.STOP, t
            self._stop_rot = self.ref.trunk_rot[-1].copy()
            self._stop_q = self.ref.joints_q[-1].copy()
            self._stop_z = float(self.ref.com[-1, 2] - 0.5 * (self.ref.soles[-1, 0, 2] + self.ref.soles[-1, 1, 2]))
            return
        fp = self.footprint[sw][0]
        # the next step's anchor: where the sole landed, across the walk; along it (the gait's x, which the references keep),
        # ``anchor_to_plan`` of the way to where the gait put it, so that a landing's error is not walked on
        along = float(planned[0] - fp[0]) * self.params.anchor_to_plan
        self.ref = self.step_reference(self.k, t, fp[:2] + np.array([along, 0.0]), float(fp[2]) + self._tan * along)
        self._swing_off0 = None

    def step(self, t: float, sensors) -> LibraryCommand:
        """Joint torques (and the servo's references) for one control period from the sensor readings."""
        qj, vj = sensors.joint_pos[self._enc], sensors.joint_vel[self._enc]
        p = self.params
        fz = -sensors.foot_force[:, 2]
        weight = self.mass * 9.81
        r = self.ref
        ref = self._reference_sole(fz)
        q, v, c, vc = self._estimate(qj, vj, ref, sensors.imu_quat)
        if self.phase is LibraryPhase.WALK:
            sw = 1 - r.stance
            late = t >= r.t0 + (len(r.com) - 1) * self.dt - 1e-9
            early = t >= r.t0 + p.touchdown_fraction * (len(r.com) - 1) * self.dt and np.isfinite(fz[sw]) and fz[sw] > CONTACT_FRACTION * weight
            early = early and self._height(q, sw) < LANDED_HEIGHT_M  # a loaded F/T reading in the air is the swing's own inertia
            if early and not self._landed and not p.early_landing_ends_step:  # it carries from now on; the step keeps its time
                self._landed = True
                self._set_footprint(q, sw)
            if late or (early and p.early_landing_ends_step):  # the step is over: where the swing sole is, is its footprint
                self._advance(t, q)
                r = self.ref
        planned = ((r.stance, 1 - r.stance) if self._landed else (r.stance,)) if self.phase is LibraryPhase.WALK else (0, 1)
        for s in planned:  # a planned sole carries the robot once it touches (latched until the plan lifts it)
            if not self.loaded[s] and (fz[s] > CONTACT_FRACTION * weight if np.isfinite(fz[s]) else True):
                self.loaded[s] = True
                self.touchdowns += 1
                if self.phase is LibraryPhase.STOP:  # a late last touch-down: where it landed
                    self._set_footprint(q, s)
        for s in (0, 1):
            if s not in planned and self.loaded[s] and self.loaded[1 - s]:
                self.loaded[s] = False  # lift-off: the other sole carries
            if p.stop_unlatch and self.phase is LibraryPhase.STOP and self.loaded[s] and self.loaded[1 - s] and np.isfinite(fz[s]) \
                    and fz[s] < 0.02 * weight and self._height(q, s) > LANDED_HEIGHT_M:
                self.loaded[s] = False  # a latched sole that carries nothing, in the air: put it back down
        i = int(np.clip(round((t - r.t0) / self.dt), 0, len(r.com) - 1))
        if self._swing_off0 is None and self.phase is LibraryPhase.WALK:  # the swing sole and the joints start from where they are
            self._swing_off0 = self._sole_pose(q, 1 - r.stance)[0] - r.soles[0, 1 - r.stance]
            self._joint_off0 = qj - r.joints_q[0]
            self._joint_off0[: len(self.legs.leg_joints)] = 0.0  # the legs follow their swing and CoM tasks
        if not any(self.loaded):  # neither sole counts as loaded (both bounced off): lean on the one that carries more
            self.loaded[int(np.nan_to_num(fz[1]) > np.nan_to_num(fz[0]))] = True
        contacts = [self.loaded[0], self.loaded[1]]
        swing: list[SwingTarget | None] = [None, None]
        for s in (0, 1):
            if contacts[s]:
                continue
            if s in planned or self.phase is LibraryPhase.STOP:  # late touch-down: keep descending onto the landing point
                if self.phase is LibraryPhase.STOP and s != r.stance:
                    land = self._swing_target(r, len(r.com) - 1, s, c, vc)
                    pos, rot = land.pos, land.rot
                else:
                    pos, rot = self.footprint[s] if self.phase is LibraryPhase.STOP else (r.soles[-1 if s != r.stance else 0, s], r.sole_rot[0, s])
                swing[s] = SwingTarget(pos - np.array([0.0, 0.0, 0.01]), np.array([0.0, 0.0, -0.1]), np.zeros(3), rot)
            else:
                swing[s] = self._swing_target(r, i, s, c, vc)
        p = self.params
        if self.phase is LibraryPhase.WALK:
            com_ref, acc = r.com[i], r.com_a[i].copy()
            acc[:2] += p.com_kp * (com_ref[:2] - c[:2]) + p.com_kd * (r.com_v[i, :2] - vc[:2])
            if p.closing_brake and self.k >= p.steps:  # a closing step brakes the CoM (the stop's law) towards the middle of its soles
                com_ref = np.r_[0.5 * (self.footprint[r.stance][0][:2] + r.soles[-1, 1 - r.stance, :2]), com_ref[2]]
                acc[:2] = p.stop_com_kp * (com_ref[:2] - c[:2]) - p.stop_com_kd * vc[:2]
            if p.capture_stop and self.k >= p.steps and p.slope_deg == 0.0:  # the DCM to the middle of the soles at touch-down
                sw = 1 - r.stance
                land = self.footprint[sw][0][:2] if self._landed else self._swing_target(r, len(r.com) - 1, sw, c, vc).pos[:2]
                goal = 0.5 * (self.footprint[r.stance][0][:2] + land)
                com_ref = np.r_[goal, com_ref[2]]
                acc[:2] = self._capture_acc(c, vc, goal, contacts, tau=r.t0 + (len(r.com) - 1) * self.dt - t)
            n = len(r.com) - 1
            b, db = _smoothstep(i / n, n * self.dt)
            # a new gait's upper body (weakly determined: the arms differ most between neighbouring gaits) is joined
            # from where the last step left it, over the step
            trunk, pq, pv = r.trunk_rot[i], r.joints_q[i] + (1 - b) * self._joint_off0, r.joints_v[i] - db * self._joint_off0
            pa = r.joints_a[i] if p.posture_feedforward else np.zeros(len(self.names))
        else:
            mid = 0.5 * (self.footprint[0][0] + self.footprint[1][0])
            com_ref = np.r_[mid[:2], mid[2] + self._stop_z]
            acc = np.zeros(3)
            acc[:2] = p.stop_com_kp * (com_ref[:2] - c[:2]) - p.stop_com_kd * vc[:2]
            if p.capture_stop and p.slope_deg == 0.0:
                acc[:2] = self._capture_acc(c, vc, mid[:2], contacts, tau=None)
            trunk, pq, pv = self._stop_rot, self._stop_q, np.zeros(len(self.names))
            pa = np.zeros(len(self.names))
        # the posture task is kp (q* - q) + kd (v* - v): the gait's joint accelerations enter it as v* + a* / kd
        targets = WbcTargets(contacts=(contacts[0], contacts[1]), com_acc=acc, com_z=float(com_ref[2]), trunk_rot=trunk,
                             swing=(swing[0], swing[1]), posture_q=pq, posture_v=pv + pa / self.wbc.gains.posture_kd)
        capture = self._stop_wbc is not None and p.slope_deg == 0.0 and (self.phase is LibraryPhase.STOP or self.k >= p.steps)
        sol = self.solution = (self._stop_wbc if capture else self.wbc).solve(q, v, targets)
        n_act = self.n_act
        q_des, v_des, tau = np.zeros(n_act), np.zeros(n_act), np.zeros(n_act)
        q_des[self._act], v_des[self._act], tau[self._act] = pq, pv, sol.tau
        swing_mask = np.zeros(n_act, bool)
        n_side = len(self.legs.leg_joints) // 2
        for s in (0, 1):
            if not contacts[s]:
                swing_mask[self._act[s * n_side : (s + 1) * n_side]] = True
        return LibraryCommand(q_des, v_des, tau, np.full(n_act, p.joint_stiffness), swing_mask, np.full(n_act, np.inf), self.phase, self.k, c, com_ref.copy(), vc)
