r"""Parameters of the DCM walk, derived from the robot's own leg geometry.

:meth:`DcmWalkParams.for_robot` scales every length with the leg length :math:`L` and every
time with the pendulum time constant :math:`\tau = \sqrt{z_c / g}`, so that walks of robots of
different size are dynamically similar (equal Froude number :math:`v^2 / (g L)` at equal
dimensionless speed). Nothing is typed for a particular robot; each value can be overridden
by name (``bipedlab walk --set key=value`` or a TOML file), and the walk writes the values it
used to ``metrics.json``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

from bipedlab.exceptions import ConfigError, is_finite_number
from bipedlab.walking.leg_geometry import GRAVITY, LegGeometry
from bipedlab.walking.overrides import with_overrides

# Dimensionless choices (the only constants of the derivation; see docs/walking.md)
HIP_HEIGHT_FRACTION = 0.96  # walking hip height / leg length (knees bent ~32 deg; 0.94 saturated prototype17's knees)
MIN_HIP_HEIGHT_FRACTION = 0.90  # the lowest hip a fast command may ask for (longer steps)
REACH_FRACTION = 0.98  # the stance leg stretches to at most this fraction of its length
REACH_USE = 0.9  # a commanded step uses at most this share of the reach (the rest is left to the stabilizer)
STEP_PERIOD_TAU = 1.8  # step period / pendulum time constant at slow speeds (prototype17: 2.7 steps/s)
FAST_STEP_PERIOD_TAU = 1.5  # ... at the Froude speed FAST_FROUDE_SPEED and above (cadence rises with speed, as in human gait)
FAST_FROUDE_SPEED = 0.3  # v / sqrt(g L)
DOUBLE_SUPPORT_FRACTION = 0.15  # double support / step period
STEP_HEIGHT_FRACTION = 0.1  # swing apex / leg length
SOLE_CLEARANCE_FRACTION = 0.3  # least lateral gap between the soles / sole width
STANCE_WIDTH_SOLES = 1.6  # default sole-centre spacing / sole width, unless the hips are wider (room for side steps)


# the numbers' ranges: every other one is > 0
MAX_PHASE_S = 60.0  # s: the longest phase duration (single/double support, weight shifts); longer is not a walk
MAY_BE_ZERO = frozenset({"dcm_integral_gain", "id_joint_stiffness", "min_single_support_s", "ankle_stiffness", "swing_lift", "swing_ramp", "upper_body_momentum", "step_deadband", "com_follow", "ankle_cop_fraction", "step_adjustment_from", "step_freeze", "dcm_hold_unloaded", "recovery_margin"})
MAY_BE_NEGATIVE = frozenset({"dcm_gain", "com_feedback", "swing_compensation"})


@dataclass(frozen=True, kw_only=True)
class DcmWalkParams:
    """Walk parameters [SI].

    Attributes:
        com_height_m: CoM height of the pendulum above the soles.
        foot_spacing_m: lateral distance of the sole centres standing and walking straight.
        min_foot_spacing_m: least lateral distance of the sole centres (the soles never touch).
        single_support_s, double_support_s: phase durations of one step.
        shift_s: initial weight shift onto the first stance foot. stop_s: final shift to the middle.
        step_height_m: swing-foot apex above the floor.
        max_step_length_m: largest sagittal distance between consecutive footsteps (reach).
        max_step_width_m: largest lateral sole distance (reach).
        max_yaw_step_rad: largest yaw change per step.
        dcm_gain: DCM feedback gain k [-] of p = xi + (k / omega)(xi - xi_ref) - xi_ref' / omega.
        dcm_integral_gain: integral gain k_i [1/s] of the DCM law (a steady model bias; 0: off).
        com_feedback: gain of the DCM error on the CoM target [-].
        com_follow: share of the measured DCM the CoM reference follows (dc/dt = omega (xi_ref + s (xi - xi_ref) - c)) [-].
        ankle_cop_fraction: bound a loaded ankle's torque to its sole's load x this fraction of the sole's half size (0: off).
        ankle_stiffness: share of the PD gains at the stance ankles (small: the ankle torque fed forward sets the CoP).
        inertial_feedforward: feed forward the inverse dynamics of the reference motion (else statics only).
        upper_body_momentum: weight of the IK task that keeps the vertical angular momentum zero with the
            upper-body joints (waist, arms) free in the IK (0: they hold the nominal pose).
        swing_lift: share of the swing at each end in which the foot only lifts or lowers, in [0, 0.45].
        swing_ramp: the swing's horizontal travel profile: 0 minimum jerk (peak rate 1.875 x the mean); in (0, 0.5] a
            constant rate between half-cosine ramps over this share of the travel at each end (peak rate 1 / (1 - ramp) x
            the mean, peak acceleration (pi / 2) / (ramp (1 - ramp)) x the mean rate / the travel time): lower swing joint
            speeds for higher accelerations (off by default; docs/walking.md, "What falls short").
        swing_compensation: gain on the CoM offset that cancels the swing leg's ZMP shift (thesis walk's law; 0: off).
        step_adjustment: move the remaining footsteps with the measured DCM (off by default: with the DCM estimate held
            through unloaded soles and the small deadband it raises prototype17's weakest push direction from 0.1 to
            0.15 m/s, but it shortens Robotis OP3's side steps below what they walk without it; docs/walking.md, "Pushes").
        step_adjustment_from: share of the single support before which the step is not adjusted [-].
        step_deadband: landing errors within this many sole half sizes are left to the ankle [-].
        step_freeze: share of the single support at its end in which the landing is no longer moved [-].
        step_adjustment_double: adjust the next step already in the double support before it.
        step_landing_share: the step adjustment moves the landing by the predicted DCM error over the share of a landing
            shift that the plan's rest point follows (:func:`~bipedlab.walking.step_adjustment.landing_share`: 1 mid-walk,
            a half on the closing step, whose stance sole stays), so that the DCM keeps its place relative to where the walk
            comes to rest; else by the error itself (the closing step then corrects the rest point by half of it). Off by
            default: on prototype17's walk-push grid (step adjustment and ``soft_landing`` on) no direction gains and 180 deg
            falls from 0.15 to 0.05 m/s (the closing step lands 10 cm behind the stance sole; docs/walking.md, "Pushes").
        recovery: recovery steps: once the planned steps have landed, while the DCM is outside the support polygon
            (the soles shrunk by ``recovery_margin``) and moving out, a step is appended to the plan and placed by the
            step adjustment's law (at the capture point, within the reach, never across the stance sole), up to
            ``max_recovery_steps`` (off by default: on prototype17's walk-push grid every direction's figure stays as it
            is and no fall is caught, and pushed while standing 4 of 16 pushes are survived with it, 7 without;
            docs/walking.md, "Recovery steps").
        max_recovery_steps: the most steps a walk appends [-].
        recovery_margin: share of each sole's half size (each axis) the support polygon of the recovery test is
            shrunk by (the realized CoP falls short of the law's near the soles' edges) [-].
        step_timing: let step adjustment also land earlier when the reach clips the placement
            (off by default: it destabilized prototype17's walk in our trials, docs/walking.md).
        com_velocity_from_position: the CoM velocity from the differenced CoM estimate (else from the stance foot at rest).
        base_rate_from_imu: with an IMU, the base's angular velocity from the IMU orientation's rate and only the stance
            sole's centre at rest (else the whole stance sole at rest: a sole rolling on its edge tilts the CoM velocity).
        stance_pivot_cop: with ``base_rate_from_imu``, the point of the stance sole taken at rest is its centre of pressure
            by its F/T sensor instead of its centre (a sole that rolls on an edge or spins about the vertical turns about it;
            off by default: with ``estimate_loaded_sole`` the DCM error after a push falls from up to 8 cm to under 2 cm,
            but prototype17's weakest push direction stays 0.15 m/s; docs/walking.md, "The estimate through a spinning
            stance sole").
        estimate_loaded_sole: in double support the estimate goes through the last stance sole until it carries less
            than ``dcm_hold_unloaded`` of the weight and the other sole more (by their F/T sensors), instead of through
            the sole nearer the plan's ZMP (which may be in the air: the DCM is then predicted, not measured).
        soft_landing: a swing sole that touches down before its planned touch-down (the stance knee yielded, the trunk
            tilted) keeps its reference's height on the swing's planned path down to the floor, reached at the planned
            touch-down, instead of the reference jumping to the floor there (which drives the landed leg into the ground
            by that height at the joints' speed limit and throws the body off the new sole; off by default: it changes
            the unpushed walks, docs/walking.md, Pushes).
        measured_landing: replan from where each foot landed (leg odometry) instead of where it was sent.
        dcm_hold_unloaded: while the estimate's reference sole carries less than this share of the weight (by its F/T
            sensor: a bounce at touch-down, a sole rolling off), the DCM is predicted by the LIPM with the last ZMP asked
            instead of measured through that sole taken at rest (0: off) [-].
        footprint_measured: the estimate takes a landed sole where odometry puts it even when the plan stands (a
            landing within ``LANDING_DEADBAND`` of the plan), so that the estimate does not jump when it changes soles.
        min_single_support_s: shortest single support that step timing adjustment may choose.
        kp_nm_rad_per_kg_m: joint PD stiffness of a loaded leg per (mass x CoM height) [N m/rad / (kg m)].
        kd_s: joint PD damping time kd / kp [s].
        inverse_dynamics: the joint torques from the whole-body inverse dynamics QP
            (:mod:`bipedlab.walking.wbc`: contact wrenches in the soles, torques inside the drives), the IK's
            posture as its reference; else the IK's posture through the stiff joint servo plus the static feed-forward.
        ramp_steps: steps over which the walk reaches the commanded velocity from rest, and stops from it (>= 1;
            1: a half step first, the closing step last).
        id_joint_stiffness: with ``inverse_dynamics``, the share of the joint servo's PD gains kept around the torques [-].
        id_com_hard: with ``inverse_dynamics``, the DCM law's horizontal CoM acceleration as an equality of the QP
            (:attr:`~bipedlab.walking.wbc.WbcGains.com_xy_hard`) instead of its most weighted task.
        id_wrench_cone: with ``inverse_dynamics``, each sole's wrench inside its rectangle's contact wrench cone
            (:attr:`~bipedlab.walking.wbc.WbcGains.wrench_cone`: the torsion bound follows the CoP) instead of a
            torsion bound proportional to the load (measured and left off: docs/walking.md, Pushes).
    """

    com_height_m: float
    foot_spacing_m: float
    min_foot_spacing_m: float
    single_support_s: float
    double_support_s: float
    shift_s: float
    stop_s: float
    step_height_m: float
    max_step_length_m: float
    max_step_width_m: float
    max_yaw_step_rad: float = 0.4
    dcm_gain: float = 3.0
    dcm_integral_gain: float = 0.0
    com_feedback: float = 0.0
    com_follow: float = 0.0
    swing_compensation: float = 1.0
    swing_lift: float = 0.1
    swing_ramp: float = 0.0
    upper_body_momentum: float = 0.0
    inertial_feedforward: bool = False
    ankle_stiffness: float = 1.0
    ankle_cop_fraction: float = 0.9
    step_adjustment: bool = False
    step_timing: bool = False
    step_deadband: float = 0.2
    step_freeze: float = 0.15
    step_adjustment_double: bool = False
    step_landing_share: bool = False
    recovery: bool = False
    max_recovery_steps: int = 4
    recovery_margin: float = 0.3
    step_adjustment_from: float = 0.0
    soft_landing: bool = False
    measured_landing: bool = True
    footprint_measured: bool = False
    dcm_hold_unloaded: float = 0.3
    com_velocity_from_position: bool = False
    base_rate_from_imu: bool = True
    stance_pivot_cop: bool = False
    estimate_loaded_sole: bool = False
    min_single_support_s: float = 0.0
    kp_nm_rad_per_kg_m: float = 80.0
    kd_s: float = 0.02
    inverse_dynamics: bool = True
    ramp_steps: float = 1.0
    id_joint_stiffness: float = 0.3
    id_com_hard: bool = False
    id_wrench_cone: bool = False

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if f.type == "bool" or isinstance(v, bool):
                continue
            if not is_finite_number(v):
                raise ConfigError(f"walk parameter `{f.name}` must be a finite number, got {v!r}", field=f.name)
            if v <= 0 and f.name not in MAY_BE_ZERO | MAY_BE_NEGATIVE:
                raise ConfigError(f"walk parameter `{f.name}` must be > 0, got {v!r}", field=f.name)
            if v < 0 and f.name not in MAY_BE_NEGATIVE:
                raise ConfigError(f"walk parameter `{f.name}` must be >= 0, got {v!r}", field=f.name)
        for name in ("single_support_s", "double_support_s", "shift_s", "stop_s", "min_single_support_s"):
            if getattr(self, name) > MAX_PHASE_S:
                raise ConfigError(f"walk parameter `{name}` must be at most {MAX_PHASE_S:g} s (a phase of a step), got {getattr(self, name)!r}", field=name)
        if self.ramp_steps < 1.0:
            raise ConfigError(f"walk parameter `ramp_steps` must be >= 1, got {self.ramp_steps!r}", field="ramp_steps")
        if not 0.0 <= self.recovery_margin < 1.0:
            raise ConfigError(f"walk parameter `recovery_margin` must be in [0, 1) (a share of the sole's half size), got {self.recovery_margin!r}", field="recovery_margin")
        if not 0.0 <= self.swing_ramp <= 0.5:
            raise ConfigError(f"walk parameter `swing_ramp` must be in [0, 0.5], got {self.swing_ramp!r}", field="swing_ramp")
        if not 0.0 <= self.swing_lift <= 0.45:
            raise ConfigError(f"walk parameter `swing_lift` must be in [0, 0.45], got {self.swing_lift!r}", field="swing_lift")
        if self.foot_spacing_m < self.min_foot_spacing_m:
            raise ConfigError(f"`foot_spacing_m` = {self.foot_spacing_m:.3f} m is below the soles' least spacing `min_foot_spacing_m` = {self.min_foot_spacing_m:.3f} m (the soles would touch)", field="foot_spacing_m")
        if self.foot_spacing_m > self.max_step_width_m:
            raise ConfigError(f"`foot_spacing_m` = {self.foot_spacing_m:.3f} m exceeds the legs' lateral reach `max_step_width_m` = {self.max_step_width_m:.3f} m", field="foot_spacing_m")

    @property
    def omega(self) -> float:
        """Pendulum frequency sqrt(g / z_c) [1/s]."""
        return math.sqrt(GRAVITY / self.com_height_m)

    @property
    def step_period_s(self) -> float:
        return self.single_support_s + self.double_support_s

    def check_reach(self, command) -> None:
        """A velocity command the legs cannot reach at this step timing is a ConfigError naming the bound.

        Args:
            command: a :class:`~bipedlab.walking.footsteps.VelocityCommand`.
        """
        T = self.step_period_s
        step = abs(command.vx) * T
        if step > self.max_step_length_m:
            raise ConfigError(f"--speed {command.vx} m/s needs steps of {step:.3f} m at {1 / T:.2f} steps/s; the legs reach {self.max_step_length_m:.3f} m "
                              f"(|speed| <= {self.max_step_length_m / T:.3f} m/s; shorten single_support_s with --set to step faster)", field="speed")
        lat = abs(command.vy) * T
        if self.foot_spacing_m + lat > self.max_step_width_m or self.foot_spacing_m - lat < self.min_foot_spacing_m:
            vmax = min(self.max_step_width_m - self.foot_spacing_m, self.foot_spacing_m - self.min_foot_spacing_m) / T
            raise ConfigError(f"--lateral {command.vy} m/s is out of reach: |lateral| <= {max(vmax, 0.0):.3f} m/s at foot_spacing_m = {self.foot_spacing_m:.3f} m "
                              f"(the soles need {self.min_foot_spacing_m:.3f} m; widen foot_spacing_m with --set)", field="lateral")
        if abs(command.yaw_rate) * T > self.max_yaw_step_rad:
            raise ConfigError(f"--yaw-rate {command.yaw_rate} rad/s turns {abs(command.yaw_rate) * T:.2f} rad per step; at most {self.max_yaw_step_rad} rad "
                              f"(|yaw rate| <= {self.max_yaw_step_rad / T:.3f} rad/s)", field="yaw_rate")

    @classmethod
    def for_robot(cls, geom: LegGeometry, *, speed_m_s: float = 0.0, **overrides) -> DcmWalkParams:
        """The parameters of a robot from its leg geometry and the forward speed it is to walk, then ``overrides`` by name.

        The cadence rises with the Froude speed :math:`s = v / \\sqrt{g L}`: the step period falls
        linearly from ``STEP_PERIOD_TAU`` pendulum time constants at rest to ``FAST_STEP_PERIOD_TAU`` at
        ``s = FAST_FROUDE_SPEED``. The hip is lowered from ``HIP_HEIGHT_FRACTION`` L as far as the step at
        that cadence needs (it uses at most ``REACH_USE`` of the leg's reach), not below ``MIN_HIP_HEIGHT_FRACTION`` L.

        Raises:
            ConfigError: an unknown parameter name or a bad value.
        """
        L = geom.leg_length_m
        above = max(geom.com_above_hip_m, 0.0)
        froude = min(abs(speed_m_s) / math.sqrt(GRAVITY * L), FAST_FROUDE_SPEED) if math.isfinite(speed_m_s) else 0.0
        period_tau = STEP_PERIOD_TAU - (STEP_PERIOD_TAU - FAST_STEP_PERIOD_TAU) * froude / FAST_FROUDE_SPEED
        hip = HIP_HEIGHT_FRACTION * L
        for _ in range(3):  # the period depends on the hip height, the hip height on the step: a few fixed-point passes
            step = abs(speed_m_s) * period_tau * math.sqrt((hip + above) / GRAVITY) if math.isfinite(speed_m_s) else 0.0
            need = (REACH_FRACTION * L) ** 2 - (0.5 * step / REACH_USE) ** 2
            hip = min(HIP_HEIGHT_FRACTION * L, max(MIN_HIP_HEIGHT_FRACTION * L, math.sqrt(max(need, 0.0))))
        com = hip + above
        tau = math.sqrt(com / GRAVITY)
        period = period_tau * tau
        sole_w = 2.0 * geom.sole_half_size[1]
        min_spacing = sole_w * (1.0 + SOLE_CLEARANCE_FRACTION)
        reach = math.sqrt(max((REACH_FRACTION * L) ** 2 - hip**2, 0.0))  # horizontal reach of a leg at the hip height
        # a 5-joint leg cannot roll its sole: its stance is the legs' own width; else the hips' or 1.6 soles, the wider
        spacing = geom.sole_spacing_m if geom.leg_joints == 5 and geom.sole_spacing_m > 0 else max(geom.hip_width_m, STANCE_WIDTH_SOLES * sole_w)
        base = cls(
            com_height_m=com,
            foot_spacing_m=spacing,
            min_foot_spacing_m=max(min_spacing, 1e-3),
            single_support_s=(1 - DOUBLE_SUPPORT_FRACTION) * period,
            double_support_s=DOUBLE_SUPPORT_FRACTION * period,
            shift_s=2.0 * period,
            stop_s=2.0 * period,
            step_height_m=STEP_HEIGHT_FRACTION * L,
            max_step_length_m=2.0 * reach,
            max_step_width_m=max(geom.hip_width_m + reach, 1.5 * spacing),  # the hips' roll reaches at least half a stance wider
            min_single_support_s=0.6 * (1 - DOUBLE_SUPPORT_FRACTION) * period,
        )
        return base.with_overrides(overrides)

    def with_overrides(self, overrides: dict) -> DcmWalkParams:
        """A copy with ``overrides`` (name -> value; strings are parsed) applied (:func:`bipedlab.walking.overrides.with_overrides`)."""
        return with_overrides(self, overrides)

    def as_dict(self) -> dict:
        return asdict(self)

