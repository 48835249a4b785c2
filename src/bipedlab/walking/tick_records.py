"""The public typed records of the thesis walk's 1 kHz tick (sec. 5.4, Fig. 5.14).

The tick's law is written once: compiled (``bipedlab.native``, C++ on Pinocchio and MuJoCo) where
the walk runs, with :meth:`~bipedlab.walking.WalkingController.step` as its Python twin, the test
reference (and the fallback where the compiled tick does not apply). Both read the same records,
the way Ruckig's Python hands its C++ an ``InputParameter`` and reads an ``OutputParameter``:

- :class:`TickConfig`: the law's constants over a walk (gains, thresholds, index maps, the leg
  model), built once by the controller from its parameters;
- :class:`TickSegment` and :class:`TickPlan`: what the planner hands the tick (the segment with its
  CoM curve, the footprints, the knee modes, the equilibrium control's running state);
- :class:`TickState`: what the tick hands back to the planner at a segment change;
- :class:`TickLoop`: the plant-side constants of the compiled loop (sensor addresses, noise, fall
  limits), built by ``sim``.

Every field's name is the C++ field it fills (``native/walk_tick.hpp``); units SI.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

Ints = tuple[int, ...]
Floats = tuple[float, ...]
Vec2 = tuple[float, float]


@dataclass(frozen=True, kw_only=True)
class TickConfig:
    """The constants of the tick's law over one walk.

    Attributes:
        enc: ``Sensors.joint_pos`` index of each of the 12 leg joints (the drive encoder at a clutch knee).
        gap_leg, gap_enc: leg index of each clutch knee and its gap encoder's ``joint_pos`` index.
        act_leg: actuator index of each leg joint. other, other_enc, other_ref: the other actuators
            (arms, head), their ``joint_pos`` indices and the nominal angles they hold [rad].
        effort: torque limit per actuator [N m] (inf: unclipped). shank_enc: ``joint_vel`` index of each
            clutch knee's gap joint. nu: number of actuators.
        kp_leg, kd_leg, kp_other, kd_other: joint PD gains [N m/rad, N m s/rad]. gravity_ff: gravity feed-forward on.
        impact_fz: swing-foot normal force that counts as touch-down [N], from swing phase ``impact_phase``
            on; ``late_landing_s``: after the planned touch-down the landing is forced this late [s].
        lowering_speed_m_s, lowering_depth_m: a late swing foot keeps lowering at this speed to this depth.
        correction_from, correction_at: swing phases between which the landing correction (5.22) is updated.
        com_height, step_height, swing_lift, zmp_gain, zmp_correction_max: the walk's
            :class:`~bipedlab.walking.WalkParams`. gam: the LIPM's sqrt(g / z_c) [1/s].
        kappa: swing compensation gain (0: off); offset_rate_hz: rate of the planned CoM offsets [1/s].
        half_x, half_y: sole half size [m]. sole_mass: mass below a foot's F/T sensor [kg].
        gravity: [m/s^2]. cop_fz_min: below this normal force [N] a foot's CoP is (0, 0); zmp_min_load: below
            this total normal force [N] the feet's ZMP is NaN.
        flat_fz_min, flat_cop_fraction: the flat-foot condition (``FlatFootParams``).
        min_foot_share: weight of an unloaded foot in the gravity feed-forward's force split.
        model: the legs-only Pinocchio model (``pinocchio.Model.saveToString``). q_index, v_index: the leg
            joints' indices in its q and v. foot_frames: left and right sole frame ids. ik_damping: the IK's.
    """

    enc: Ints
    gap_leg: Ints
    gap_enc: Ints
    act_leg: Ints
    other: Ints
    other_enc: Ints
    other_ref: Floats
    effort: Floats
    shank_enc: Ints
    nu: int
    kp_leg: float
    kd_leg: float
    kp_other: float
    kd_other: float
    gravity_ff: bool
    impact_fz: float
    impact_phase: float
    late_landing_s: float
    lowering_speed_m_s: float
    lowering_depth_m: float
    correction_from: float
    correction_at: float
    com_height: float
    step_height: float
    swing_lift: float
    zmp_gain: float
    zmp_correction_max: float
    gam: float
    kappa: float
    offset_rate_hz: float
    half_x: float
    half_y: float
    sole_mass: float
    gravity: float
    cop_fz_min: float
    zmp_min_load: float
    flat_fz_min: float
    flat_cop_fraction: float
    min_foot_share: float
    model: str
    q_index: Ints
    v_index: Ints
    foot_frames: tuple[int, int]
    ik_damping: float


@dataclass(frozen=True, kw_only=True)
class TickSegment:
    """One planned segment (:class:`~bipedlab.walking.pattern.Segment`) with its CoM curve.

    Attributes:
        phase: index of the segment's :class:`~bipedlab.walking.pattern.Phase` (in member order).
        t0, duration: start [s] and length [s]. support: 0 left, 1 right, -1 both feet. step: step number.
        lipm: the CoM curve is a LIPM arc (``c`` = c1, c2, p_sf, (gamma, 0)), else a cubic Hermite
            (``c`` = power-basis rows c0..c3; ``p1``, ``v1`` its end for a zero duration).
        swing_from, swing_to: the swing foot's footprints [m] (zeros outside single support).
        delta: planned CoM offsets of the single support, ``offset_rate_hz`` per second [m] (swing compensation).
    """

    phase: int
    t0: float
    duration: float
    support: int
    step: int
    lipm: bool
    c: tuple[Vec2, Vec2, Vec2, Vec2]
    p1: Vec2
    v1: Vec2
    swing_from: Vec2
    swing_to: Vec2
    delta: Floats


@dataclass(frozen=True, kw_only=True)
class TickPlan:
    """What the planner hands the tick: the segment, the footprints, the knee modes, the equilibrium state.

    Attributes:
        segment: the current segment. feet_left, feet_right: footprints (x, y) [m].
        knee_modes: the two knees' modes, +1 extension, -1 flexion (``KneeMode.value``).
        zmp_err: running mean of the sagittal ZMP error (5.21) [m] over ``zmp_n`` samples.
        correction: the landing correction (5.22) [m]. done: the walk is over.
    """

    segment: TickSegment
    feet_left: Vec2
    feet_right: Vec2
    knee_modes: tuple[int, int]
    zmp_err: float
    zmp_n: int
    correction: float
    done: bool


@dataclass(frozen=True, kw_only=True, eq=False)
class TickState:
    """What the tick hands back when the planner must run (at ``t``).

    Attributes:
        t: time of the tick [s]. fz: the feet's normal forces [N] (left, right).
        est_pos, est_rot, est_valid: the posture estimate (trunk position [m], rotation, verified).
        feet_base: the soles' poses in the trunk frame, ((R, p) left, (R, p) right).
        zmp_err, zmp_n, correction: the equilibrium control's state (see :class:`TickPlan`).
    """

    t: float
    fz: Vec2
    est_pos: np.ndarray
    est_rot: np.ndarray
    est_valid: bool
    feet_base: tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
    zmp_err: float
    zmp_n: int
    correction: float


@dataclass(frozen=True, kw_only=True)
class TickLoop:
    """The plant-side constants of the compiled loop (``sim`` builds it).

    Attributes:
        pos_adr, vel_adr: ``sensordata`` addresses of the joint position/velocity sensors (``Sensors`` order).
        force_adr, torque_adr: of the feet's F/T sensors (left xyz, right xyz).
        encoder_counts, force_std, torque_std: the sensor errors (``SensorNoise``).
        dof: qvel index of each actuator's joint. torso: trunk body id. z_fall [m], cos_fall: fall limits.
        time_tol_s: a tick at ``t >= t_stop - time_tol_s`` reaches ``t_stop`` (the loop's log/video/progress times) [s].
    """

    pos_adr: Ints
    vel_adr: Ints
    force_adr: Ints
    torque_adr: Ints
    encoder_counts: int
    force_std: float
    torque_std: float
    dof: Ints
    torso: int
    z_fall: float
    cos_fall: float
    time_tol_s: float
