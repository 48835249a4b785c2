r"""DC motor + gearbox + H-bridge: PWM duty in, joint torque, current and PWM ratio out.

Averaged H-bridge (PWM much faster than the electrical time constant):
armature voltage :math:`V = d\,V_{bus}` for duty :math:`d \in [-1, 1]`; a
braked bridge shorts the armature (:math:`V = 0`). Electrical equation
:math:`L\,di/dt = V - R i - k_e \omega_m` (exact exponential step for constant
:math:`V, \omega_m`; quasi-static when :math:`L = 0`), the bridge's current
limit clamps :math:`|i|`. Shaft torque :math:`k_t i - \tau_f \tanh(\omega_m/\omega_\epsilon)`
(Coulomb friction :math:`k_t i_0` from the no-load current); joint torque
:math:`N \eta \tau_m` when the motor drives the load and :math:`N \tau_m / \eta`
when the load back-drives the gear. Rotor inertia is not added here: the robot
spec's armature already holds the reflected rotor inertia.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Sequence

import numpy as np

from bipedlab.actuators.joint_side import reflected_inertia_kgm2
from bipedlab.exceptions import ConfigError
from bipedlab.models.drive_spec import no_load_speed_rad_s, peak_joint_torque_nm


@dataclass(frozen=True, kw_only=True)
class DriveParams:
    """One joint drive.

    Attributes:
        bus_voltage_v: H-bridge supply [V].
        resistance_ohm: armature resistance [Ohm].
        inductance_h: armature inductance [H] (0: quasi-static current).
        torque_constant_nm_a: k_t [N m/A].
        back_emf_v_s_rad: k_e [V s/rad], the voltage law's constant: the motor record's 1 / k_n from a datasheet, as the
            selection's voltage line takes it (0: k_t, their SI identity).
        friction_torque_nm: motor Coulomb friction k_t i_0 [N m].
        gear_ratio: N (motor turns per joint turn).
        gear_efficiency: eta in (0, 1].
        current_limit_a: H-bridge current limit [A] (LMD18200: 3 A).
        friction_smoothing_rad_s: motor speed of the tanh friction ramp [rad/s].
        reflected_inertia_kgm2: N^2 (rotor + gear input inertia) [kg m^2], what the joint feels of the drive
            (0: not known; the robot's own armature stands).
        strain_wave_rated_torque_nm: a strain-wave gear's rated output torque [N m]: its efficiency follows the
            catalogue's curves over input speed and load (:func:`gear_efficiency`), ``gear_efficiency`` being the
            one at rated torque and 1000 rpm; 0: a gear of constant efficiency.
    """

    bus_voltage_v: float
    resistance_ohm: float
    torque_constant_nm_a: float
    gear_ratio: float
    gear_efficiency: float = 1.0
    inductance_h: float = 0.0
    friction_torque_nm: float = 0.0
    current_limit_a: float = 3.0
    friction_smoothing_rad_s: float = 1.0
    reflected_inertia_kgm2: float = 0.0
    strain_wave_rated_torque_nm: float = 0.0
    back_emf_v_s_rad: float = 0.0

    def __post_init__(self) -> None:
        default_back_emf(self)
        for name in ("bus_voltage_v", "resistance_ohm", "torque_constant_nm_a", "back_emf_v_s_rad", "gear_ratio", "current_limit_a",
                     "friction_smoothing_rad_s"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ConfigError(f"drive {name} must be finite and > 0, got {v!r}", field=name)
        if not 0 < self.gear_efficiency <= 1:
            raise ConfigError(f"drive gear_efficiency must be in (0, 1], got {self.gear_efficiency!r}", field="gear_efficiency")
        for name in ("inductance_h", "friction_torque_nm", "reflected_inertia_kgm2", "strain_wave_rated_torque_nm"):
            if not (np.isfinite(getattr(self, name)) and getattr(self, name) >= 0):
                raise ConfigError(f"drive {name} must be >= 0, got {getattr(self, name)!r}", field=name)

    @staticmethod
    def from_datasheet(motor, gearbox, *, bus_voltage_v: float | None = None, current_limit_a: float = 3.0) -> "DriveParams":
        """Build from :class:`bipedlab.actuators.DCMotor` and :class:`~bipedlab.actuators.Gearbox` (their reflected
        inertia by :func:`bipedlab.actuators.joint_side.reflected_inertia_kgm2`).

        Args:
            bus_voltage_v: supply [V]; defaults to the motor's nominal voltage.
        """
        return DriveParams(
            bus_voltage_v=motor.nominal_voltage_v if bus_voltage_v is None else bus_voltage_v,
            resistance_ohm=motor.resistance_ohm,
            inductance_h=motor.inductance_h,
            torque_constant_nm_a=motor.torque_constant_nm_a,
            back_emf_v_s_rad=motor.back_emf_constant_v_s_rad,
            friction_torque_nm=motor.friction_torque_nm,
            gear_ratio=gearbox.ratio,
            gear_efficiency=gearbox.efficiency,
            current_limit_a=current_limit_a,
            reflected_inertia_kgm2=reflected_inertia_kgm2(motor, gearbox),
            strain_wave_rated_torque_nm=strain_wave_rating(gearbox),
        )

    @property
    def stall_torque_per_duty_nm(self) -> float:
        """Joint torque per unit duty at standstill, below the current limit [N m]."""
        return bus_stall_torque_nm(self)


@dataclass(frozen=True)
class DriveOutput:
    """Attributes (arrays, one entry per joint):
    torque_nm: joint torque [N m]. current_a: armature current [A].
    voltage_v: armature voltage [V]. pwm_ratio: |duty| in [0, 1].
    current_limited: the bridge clamped the current.
    """

    torque_nm: np.ndarray
    current_a: np.ndarray
    voltage_v: np.ndarray
    pwm_ratio: np.ndarray
    current_limited: np.ndarray


class DriveBank:
    """The fields of one drive record per joint (all :class:`DriveParams`, or all
    :class:`~bipedlab.joints.foc_drive.FocParams`), each an array over the joints: the drives of a robot whose
    joints have different motors and gears; the drive models and :func:`joint_torque` take it as they take one
    record."""

    def __init__(self, **arrays: np.ndarray) -> None:
        self.__dict__.update(arrays)

    @classmethod
    def of(cls, drives: Sequence) -> "DriveBank":
        kinds = {type(d) for d in drives}
        if len(kinds) != 1:
            raise ConfigError(f"a drive bank holds one kind of drive record, got {sorted(k.__name__ for k in kinds)}", field="drives")
        return cls(**{f.name: np.array([getattr(d, f.name) for d in drives], float) for f in fields(kinds.pop())})


def default_back_emf(record) -> None:
    """A drive record's k_e defaults to its k_t (0 given): the SI identity, for records typed without a speed constant."""
    if record.back_emf_v_s_rad == 0:
        object.__setattr__(record, "back_emf_v_s_rad", record.torque_constant_nm_a)


def bus_stall_torque_nm(p) -> float:
    """Joint torque at standstill with the whole bus voltage across the winding, below the current limit, at the gear's
    reference efficiency [N m]: the stall end of the drive's voltage line (B.9) (``p``: DriveParams or FocParams)."""
    return p.bus_voltage_v / p.resistance_ohm * p.torque_constant_nm_a * p.gear_ratio * p.gear_efficiency


def per_joint(params, kind: type, n: int):
    """``params`` as a drive model holds them: one ``kind`` record for all n joints as it is, a sequence of n
    records as a :class:`DriveBank`."""
    if isinstance(params, (kind, DriveBank)):
        return params
    params = list(params)
    if len(params) != n:
        raise ConfigError(f"{len(params)} drives for {n} joints", field="drives")
    return DriveBank.of(params)


def strain_wave_rating(gearbox) -> float:
    """A catalog gear's ``strain_wave_rated_torque_nm``: its rated torque if it is a strain-wave gear, else 0."""
    return float(gearbox.max_continuous_torque_nm) if getattr(gearbox, "technology", "") == "strain-wave" else 0.0


def gear_efficiency(p, motor_speed_rad_s, output_torque_nm) -> np.ndarray:
    """The gear's efficiency at a motor speed [rad/s] and output torque [N m]: constant ``gear_efficiency``, or for a
    strain-wave gear (``strain_wave_rated_torque_nm`` > 0) the catalogue curves of
    :func:`bipedlab.actuators.strain_wave.strain_wave_efficiency` (the one law the selection uses too)."""
    rated = np.asarray(p.strain_wave_rated_torque_nm, float)
    eta = np.broadcast_to(np.asarray(p.gear_efficiency, float), np.broadcast_shapes(np.shape(motor_speed_rad_s), np.shape(output_torque_nm), rated.shape))
    if not np.any(rated > 0):
        return eta
    from bipedlab.actuators.strain_wave import strain_wave_efficiency

    curve = strain_wave_efficiency(np.asarray(p.gear_efficiency, float), np.where(rated > 0, rated, 1.0), motor_speed_rad_s, output_torque_nm)
    return np.where(rated > 0, curve, eta)


def driving_motor_torque(p, output_torque_nm, motor_speed_rad_s) -> np.ndarray:
    """The motor torque [N m] that gives ``output_torque_nm`` through the gear at ``motor_speed_rad_s``: the inverse
    of :func:`joint_torque` (without the motor's friction), in its driving branch (tau_m = tau / (N eta)) and, where
    the torque opposes the motion and the load back-drives the gear, in its braking branch (tau_m = tau eta / N;
    a strain-wave gear's eta there by three fixed-point passes on its load). A strain-wave gear's efficiency depends on
    the load; N |tau_m| eta(N |tau_m| eta_ref) rises with |tau_m| (K does not fall with the load), so |tau_m| is found
    in the bracket between the gear at eta = 1 and at its no-load efficiency (a plain fixed-point pass oscillates where
    K is steep: six passes gave 13 % too little torque at 8 % of rated torque)."""
    tau = np.asarray(output_torque_nm, float)
    braking = tau * np.asarray(motor_speed_rad_s, float) < 0  # joint_torque's back-driven branch: N tau_m / eta
    tau_m = np.where(braking, tau * p.gear_efficiency / p.gear_ratio, tau / (p.gear_ratio * p.gear_efficiency))
    rated = np.asarray(p.strain_wave_rated_torque_nm, float)
    if not np.any(rated > 0):
        return tau_m
    brake_m = np.abs(tau_m)
    for _ in range(3):
        brake_m = np.abs(tau) * gear_efficiency(p, motor_speed_rad_s, p.gear_ratio * brake_m * p.gear_efficiency) / p.gear_ratio
    shape = np.broadcast_shapes(tau.shape, np.shape(motor_speed_rad_s), rated.shape)
    w = np.broadcast_to(np.asarray(motor_speed_rad_s, float), shape)
    want = np.broadcast_to(np.abs(tau), shape)

    def excess(m):  # the output torque of |tau_m| = m beyond the one wanted: rises with m
        return p.gear_ratio * m * gear_efficiency(p, w, p.gear_ratio * m * p.gear_efficiency) - want

    lo, hi = want / p.gear_ratio, want / (p.gear_ratio * gear_efficiency(p, w, np.zeros(shape)))
    f_lo, f_hi = excess(lo), excess(hi)
    side = np.zeros(shape)  # which end moved last: +1 hi, -1 lo
    for _ in range(_PASSES):  # regula falsi, Illinois: an end kept twice in a row has its excess halved
        span = f_hi - f_lo
        m = np.where(span > 0, (lo * f_hi - hi * f_lo) / np.where(span > 0, span, 1.0), lo)
        f_m = excess(m)
        right = f_m > 0
        f_lo = np.where(right, np.where(side > 0, 0.5 * f_lo, f_lo), f_m)
        f_hi = np.where(right, f_m, np.where(side < 0, 0.5 * f_hi, f_hi))
        lo, hi = np.where(right, lo, m), np.where(right, m, hi)
        side = np.where(right, 1.0, -1.0)
    m = np.where(np.abs(f_lo) <= np.abs(f_hi), lo, hi)
    return np.where(rated > 0, np.sign(tau) * np.where(braking, brake_m, m), tau_m)


_PASSES = 10  # the bracket closes superlinearly: < 1e-12 relative over the bundled curves (tests/joints/test_drive_set.py)


def peak_torque_nm(p) -> np.ndarray | float:
    """Joint torque at the bridge's current limit, the motor driving the load at standstill [N m] (``p``: DriveParams or
    DriveBank): :func:`bipedlab.models.drive_spec.peak_joint_torque_nm` with the gear's efficiency at that point."""
    return peak_joint_torque_nm(p, gear_efficiency(p, 0.0, peak_joint_torque_nm(p)))


class MotorDrive:
    """The drives of n joints (vectorized); holds the armature currents.

    Args:
        params: one :class:`DriveParams` for all joints, or one per joint (a sequence of n, or a :class:`DriveBank`).
        n: number of joints.
    """

    def __init__(self, params: DriveParams | DriveBank | Sequence[DriveParams], n: int) -> None:
        self.params = per_joint(params, DriveParams, n)
        self.n = n
        self.current_a = np.zeros(n)

    def reset(self) -> None:
        self.current_a = np.zeros(self.n)

    def command_for(self, torque_nm: np.ndarray, joint_velocity_rad_s: np.ndarray) -> np.ndarray:
        """The duty that asks joint torques ``torque_nm`` at speeds ``joint_velocity_rad_s``: the armature current of
        that torque through the gear (driving) times R, plus the back-EMF, over the bus voltage (clipped to [-1, 1])."""
        p = self.params
        w_m = p.gear_ratio * np.asarray(joint_velocity_rad_s, float)
        i_cmd = driving_motor_torque(p, torque_nm, w_m) / p.torque_constant_nm_a
        emf = p.back_emf_v_s_rad * w_m
        return np.clip((i_cmd * p.resistance_ohm + emf) / p.bus_voltage_v, -1.0, 1.0)

    def step(self, duty: np.ndarray, joint_velocity_rad_s: np.ndarray, dt: float, *, brake: np.ndarray | None = None) -> DriveOutput:
        """Advance the currents by ``dt`` [s] and return the joint torques.

        Args:
            duty: PWM duty per joint in [-1, 1] (clipped).
            joint_velocity_rad_s: joint speeds [rad/s].
            dt: time step [s].
            brake: True where the bridge brakes (armature shorted).
        """
        p = self.params
        d = np.clip(np.asarray(duty, dtype=float), -1.0, 1.0)
        if brake is not None:
            d = np.where(brake, 0.0, d)
        w_m = np.asarray(joint_velocity_rad_s, dtype=float) * p.gear_ratio
        v = d * p.bus_voltage_v
        i_ss = (v - p.back_emf_v_s_rad * w_m) / p.resistance_ohm
        L = np.asarray(p.inductance_h, float)
        if np.any(L > 0):
            decay = np.exp(-p.resistance_ohm * dt / np.where(L > 0, L, 1.0))
            i = np.where(L > 0, i_ss + (self.current_a - i_ss) * decay, i_ss)
        else:
            i = i_ss
        limited = np.abs(i) > p.current_limit_a
        i = np.clip(i, -p.current_limit_a, p.current_limit_a)
        self.current_a = i
        tau = joint_torque(p, i, w_m)
        return DriveOutput(torque_nm=tau, current_a=i.copy(), voltage_v=v, pwm_ratio=np.abs(d), current_limited=limited)


def joint_torque(p, current_a: np.ndarray, motor_speed_rad_s: np.ndarray) -> np.ndarray:
    """Joint torque [N m] of motor currents through the gear: k_t i less the motor's Coulomb friction, times
    N eta when the motor drives the load and N / eta when the load back-drives the gear, eta the gear's efficiency
    at that speed and load (:func:`gear_efficiency`; ``p``: the drive's torque constant, friction, smoothing speed,
    gear ratio and efficiency)."""
    tau_m = p.torque_constant_nm_a * current_a - p.friction_torque_nm * np.tanh(motor_speed_rad_s / p.friction_smoothing_rad_s)
    driving = tau_m * motor_speed_rad_s >= 0
    eta = gear_efficiency(p, motor_speed_rad_s, p.gear_ratio * tau_m * p.gear_efficiency)  # the load the curve's K sees: the output torque at the reference efficiency
    return p.gear_ratio * tau_m * np.where(driving, eta, 1.0 / eta)
