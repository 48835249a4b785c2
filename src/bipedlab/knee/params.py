"""Parameters of the knee controller (thesis sec. 5.3), validated on construction."""

from __future__ import annotations

import math
from dataclasses import dataclass

from bipedlab.exceptions import ConfigError
from bipedlab.knee.drive import KneeDrive
from bipedlab.knee.modes import KneeVariant

THESIS_GAP_RAD = math.radians(5.0)  # half the backlash gap of the thesis's knee (sec. 5.2.2: 2 theta_gap = 10 deg)

_DRIVE = KneeDrive()
_A_ACCEL, _A_BRAKE = _DRIVE.max_accelerations()


@dataclass(frozen=True, kw_only=True)
class KneeParams:
    """Everything the knee controller needs; defaults = theta's knee and :class:`KneeDrive`.

    Attributes:
        theta_gap_rad: half the backlash gap theta_gap [rad], > 0.
        a_max_accel_rad_s2: maximum acceleration of the driven part [rad/s^2], > 0.
        a_max_brake_rad_s2: maximum deceleration [rad/s^2], > 0 (the real one; see ``brake_margin``).
        brake_margin: fraction of the drive's braking capacities used in the switching curve (5.3), in
            (0, 1]: a_max_brake, and a_max_accel for the part of the brake after the drive reverses
            (the thesis' safety margin against friction changes, which it applies to a_max,brake).
        torque_limit_nm: joint torque command of the maximum permissible current [N m];
            it produces a_max_accel / a_max_brake.
        friction_decel_rad_s2: deceleration of the driven part by friction alone (zero torque) [rad/s^2],
            >= 0, < a_max_brake; makes the torque map affine.
        control_dt_s: sampling time T [s] (1 kHz default; 250 Hz works).
        kp_nm_rad, kd_nms_rad: contact-mode PD on the driven part [N m/rad], [N m s/rad].
        free_kp_nm_rad, free_kd_nms_rad: PD of the driven part alone in free mode.
        spline_time_s: default blending time t_f - t_c [s], > 0 (a command may override).
        comp_gain_1_s: k of the integral compensation [1/s].
        comp_rate_max_rad_s: delta_max, the saturation of the integration rate [rad/s].
        comp_limit_rad: |theta_comp| bound [rad].
        contact_tol_rad: gap distance q below which contact is established [rad] ...
        contact_vel_tol_rad_s: ... once the closing rate is below this [rad/s] (or q <= 0).
        lost_contact_rad: q above which contact counts as lost (hysteresis) [rad].
        beyond_tol_rad: how far beyond the commanded angle the shank must be to go free
            (or, in the position variant, to switch sides) [rad].
        variant: free swing (CLUTCH) or side switching (POSITION).
        free_follows_shank: in free mode the drive always follows the shank mid-gap, and contact
            is re-established by a transition when the shank returns, instead of the thesis'
            waiting at the commanded contact point (which the returning shank hits).
        anticipation_s: position variant only: decide the side on the error predicted this far
            ahead [s] (about one switching time) instead of the present error (thesis: 0).
        spline_matches_velocity: start the blending spline with the shank's velocity error
            (cubic Hermite, s_dot(0) = theta_shank_dot - theta_cmd_dot) instead of the thesis'
            s_dot(0) = 0, so that a shank moving at contact is not stopped abruptly.
        contact_follows_shank: in contact mode, while the shank runs ahead of the drive's reference in
            the pushing direction (e.g. falling towards the commanded angle faster than the blending
            spline), the reference is the contact position itself (the drive follows the shank and
            keeps touching instead of letting the gap re-open; ours, not the thesis').
        contact_friction_ff: add the drive's friction torque along the reference velocity to the
            contact PD (ours; the PD alone lags a moving reference by friction / kp).
        friction_ff_vel_rad_s: reference speed [rad/s], > 0, below which that feed-forward is scaled
            down linearly (a smoothed sign).
        lagged_velocity: the sensor velocities are backward differences of the encoders
            (thesis: (q_k - q_{k-1}) / T), i.e. half a sample old; the controller adds
            T/2 times the drive acceleration it asked for in the last sample.
        shank_acc_max_rad_s2: bound on the accelerations the transition feeds forward [rad/s^2], >= 0:
            the shank's (the difference of the last two shank velocity readings, i.e. a second
            difference of encoder counts) and the observed error of the landing.
        accel_observer_gain: the landing's error observer (ours), in [0, 1]: while the landing creeps
            (|dq/dt| <= ``creep_rate_rad_s``), each sample moves an estimate of the relative
            acceleration's error by this fraction of the difference between what the last sample got
            and what its plan wanted (e.g. friction the model lacks; the estimate keeps growing while the
            drive is held), and the next input is corrected by it; reset when a sample is not a landing
            sample or the torque saturated. 0 switches it off.
        creep_rate_rad_s: |dq/dt| [rad/s], >= 0, at or below which the landing counts as creeping
            (the observer learns only then: faster landing samples carry the sampled model's own errors).
    """

    theta_gap_rad: float = THESIS_GAP_RAD
    a_max_accel_rad_s2: float = _A_ACCEL
    a_max_brake_rad_s2: float = _A_BRAKE
    brake_margin: float = 0.9
    torque_limit_nm: float = _DRIVE.torque_limit_nm
    friction_decel_rad_s2: float = _DRIVE.friction_decel_rad_s2
    control_dt_s: float = 0.001
    kp_nm_rad: float = 150.0
    kd_nms_rad: float = 6.0
    free_kp_nm_rad: float = 100.0
    free_kd_nms_rad: float = 2.5
    spline_time_s: float = 0.4
    comp_gain_1_s: float = 5.0
    comp_rate_max_rad_s: float = 0.05
    comp_limit_rad: float = 0.05
    contact_tol_rad: float = 2e-4
    contact_vel_tol_rad_s: float = 0.01
    lost_contact_rad: float = math.radians(1.0)
    beyond_tol_rad: float = math.radians(1.0)
    variant: KneeVariant = KneeVariant.CLUTCH
    free_follows_shank: bool = False
    anticipation_s: float = 0.0
    spline_matches_velocity: bool = False
    contact_follows_shank: bool = True
    contact_friction_ff: bool = True
    friction_ff_vel_rad_s: float = 0.01
    lagged_velocity: bool = False
    shank_acc_max_rad_s2: float = 50.0
    accel_observer_gain: float = 0.5
    creep_rate_rad_s: float = 0.05

    def __post_init__(self) -> None:
        for name in ("theta_gap_rad", "a_max_accel_rad_s2", "a_max_brake_rad_s2", "torque_limit_nm", "control_dt_s", "spline_time_s"):
            _positive(name, getattr(self, name))
        for name in ("kp_nm_rad", "kd_nms_rad", "free_kp_nm_rad", "free_kd_nms_rad", "comp_gain_1_s", "comp_rate_max_rad_s", "comp_limit_rad", "contact_tol_rad", "contact_vel_tol_rad_s", "beyond_tol_rad", "friction_decel_rad_s2", "anticipation_s", "shank_acc_max_rad_s2", "accel_observer_gain", "creep_rate_rad_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ConfigError(f"{name} must be a finite number >= 0, got {v!r}", field=name)
        _positive("friction_ff_vel_rad_s", self.friction_ff_vel_rad_s)
        if not self.accel_observer_gain <= 1.0:
            raise ConfigError(f"accel_observer_gain must be in [0, 1], got {self.accel_observer_gain!r}", field="accel_observer_gain")
        if not (0.0 < self.brake_margin <= 1.0):
            raise ConfigError(f"brake_margin must be in (0, 1], got {self.brake_margin!r}", field="brake_margin")
        if not (self.contact_tol_rad < self.lost_contact_rad < 2 * self.theta_gap_rad):
            raise ConfigError(
                f"need contact_tol_rad < lost_contact_rad < 2 theta_gap_rad, got {self.contact_tol_rad!r}, "
                f"{self.lost_contact_rad!r}, {2 * self.theta_gap_rad!r}",
                field="lost_contact_rad",
            )
        if self.friction_decel_rad_s2 >= self.a_max_brake_rad_s2:
            raise ConfigError("friction_decel_rad_s2 must be below a_max_brake_rad_s2", field="friction_decel_rad_s2")
        if not isinstance(self.variant, KneeVariant):
            raise ConfigError(f"variant must be a KneeVariant, got {self.variant!r}", field="variant")

    @property
    def a_brake_curve_rad_s2(self) -> float:
        """The deceleration of the switching curve: brake_margin * a_max_brake [rad/s^2]."""
        return self.brake_margin * self.a_max_brake_rad_s2

    @classmethod
    def ideal_actuator(cls, *, torque_limit_nm: float, inertia_kgm2: float, **overrides) -> "KneeParams":
        """Parameters for a knee driven by an ideal torque source (e.g. theta's MuJoCo motor used directly).

        a_max,accel = a_max,brake = torque_limit / inertia, no friction.

        Args:
            torque_limit_nm: the torque the controller may command [N m], > 0.
            inertia_kgm2: driven part + reflected rotor inertia [kg m^2], > 0.
        """
        _positive("torque_limit_nm", torque_limit_nm)
        _positive("inertia_kgm2", inertia_kgm2)
        a = torque_limit_nm / inertia_kgm2
        values = dict(a_max_accel_rad_s2=a, a_max_brake_rad_s2=a, torque_limit_nm=torque_limit_nm, friction_decel_rad_s2=0.0)
        values.update(overrides)
        return cls(**values)

    @classmethod
    def from_drive(cls, drive: KneeDrive, **overrides) -> "KneeParams":
        """Parameters whose a_max and torque limit come from ``drive`` (the model the controller holds)."""
        a_acc, a_brk = drive.max_accelerations()
        values = dict(a_max_accel_rad_s2=a_acc, a_max_brake_rad_s2=a_brk, torque_limit_nm=drive.torque_limit_nm, friction_decel_rad_s2=drive.friction_decel_rad_s2)
        values.update(overrides)
        return cls(**values)


def _positive(name: str, v: float) -> None:
    if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
        raise ConfigError(f"{name} must be a finite number > 0, got {v!r}", field=name)
