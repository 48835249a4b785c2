r"""BLDC motor + FOC driver + gearbox: a current (torque) command in, joint torque out.

The board's PD output, a ratio :math:`d \in [-1, 1]`, is the torque command of a
field-oriented current loop: :math:`i^* = d\,I_{peak}`. The loop is modelled in the
motor's DC-equivalent (q axis, phase-to-phase quantities, as the catalog's BLDC
entries are written), the d-axis current held at zero: a first-order current response of
bandwidth :math:`\omega_c`,

.. math::

    L\,\frac{di}{dt} = v_q - R i - k_e \omega_m, \qquad
    v_q = R i + k_e \omega_m + L\,\omega_c (i^* - i), \qquad v_d = -p\,\omega_m L\,i, \qquad
    \sqrt{v_q^2 + v_d^2} \le V_{bus}

so the current follows its command as fast as the loop asks while the driver has voltage
left (solved exactly: :math:`i \to i^*` with time constant :math:`1/\omega_c`, stable for
any step), and no further than the voltage allows at speed: the currents the bus holds at
:math:`\omega_m` are :func:`bipedlab.actuators.voltage_limit.current_range_a` (the voltage
law the selection's drive check uses, with the reactive :math:`p\omega_m L i` for a motor of
given pole pairs; no field weakening), the torque-speed envelope of the drive. The loop's
step does not carry the current past that range; saturated (the loop's voltage beyond the
bus), the driver applies the voltage that holds the range's end on the side it pushes to, and
the current approaches that end with the winding's :math:`L/R`, not past the command (exact
for a constant speed; the exact RL step of the DC line without reactance). :math:`|i| \le I_{peak}`.
Without an inductance (catalog modules whose datasheet gives none) the saturated current is
quasi-static, the range's end, :math:`(V_{bus} - k_e \omega_m) / R`, as the DC drive's is.
Shaft torque and gear as in :mod:`bipedlab.joints.motor_drive`. A braked driver commands
zero current. The same ``step(duty, velocity, dt, brake=...)`` as :class:`MotorDrive`, so
the boards-in-the-loop simulation runs on either.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from bipedlab.actuators.joint_side import reflected_inertia_kgm2
from bipedlab.actuators.voltage_limit import current_range_a, reactance_ohm
from bipedlab.exceptions import ConfigError
from bipedlab.joints.motor_drive import DriveBank, DriveOutput, default_back_emf, bus_stall_torque_nm, driving_motor_torque, joint_torque, per_joint, strain_wave_rating


@dataclass(frozen=True, kw_only=True)
class FocParams:
    """One BLDC joint drive with its FOC driver.

    Attributes:
        bus_voltage_v: driver supply [V].
        resistance_ohm: phase-to-phase resistance [Ohm].
        inductance_h: phase-to-phase inductance [H] (0: not known, a quasi-static current under voltage saturation).
        torque_constant_nm_a: k_t [N m/A].
        back_emf_v_s_rad: k_e [V s/rad], the voltage law's constant (the motor record's 1 / k_n; 0: k_t).
        gear_ratio: N.
        gear_efficiency: eta in (0, 1].
        peak_current_a: driver (or module) peak current [A]; the full-scale command.
        current_bandwidth_rad_s: current-loop bandwidth [rad/s] (e.g. 2 pi 1 kHz).
        friction_torque_nm: motor Coulomb friction [N m].
        friction_smoothing_rad_s: motor speed of the tanh friction ramp [rad/s].
        reflected_inertia_kgm2: N^2 (rotor + gear input inertia) [kg m^2] (0: not known).
        strain_wave_rated_torque_nm: a strain-wave gear's rated output torque [N m] (its efficiency over speed and load,
            :func:`~bipedlab.joints.motor_drive.gear_efficiency`); 0: constant efficiency.
        pole_pairs: the motor's pole pairs p (0: not known, no reactive voltage p w L i).
    """

    bus_voltage_v: float
    resistance_ohm: float
    inductance_h: float
    torque_constant_nm_a: float
    gear_ratio: float
    gear_efficiency: float = 1.0
    peak_current_a: float = 20.0
    current_bandwidth_rad_s: float = 2 * np.pi * 1000.0
    friction_torque_nm: float = 0.0
    friction_smoothing_rad_s: float = 1.0
    reflected_inertia_kgm2: float = 0.0
    strain_wave_rated_torque_nm: float = 0.0
    pole_pairs: float = 0.0
    back_emf_v_s_rad: float = 0.0

    def __post_init__(self) -> None:
        default_back_emf(self)
        for name in ("bus_voltage_v", "resistance_ohm", "torque_constant_nm_a", "back_emf_v_s_rad", "gear_ratio", "peak_current_a",
                     "current_bandwidth_rad_s", "friction_smoothing_rad_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
                raise ConfigError(f"FOC drive {name} must be finite and > 0, got {v!r}", field=name)
        if not 0 < self.gear_efficiency <= 1:
            raise ConfigError(f"FOC drive gear_efficiency must be in (0, 1], got {self.gear_efficiency!r}", field="gear_efficiency")
        for name in ("inductance_h", "friction_torque_nm", "reflected_inertia_kgm2", "strain_wave_rated_torque_nm", "pole_pairs"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v >= 0):
                raise ConfigError(f"FOC drive {name} must be finite and >= 0, got {v!r}", field=name)

    @property
    def current_limit_a(self) -> float:
        """The driver's current limit [A] (its peak current: the full-scale command)."""
        return self.peak_current_a

    @property
    def stall_torque_per_duty_nm(self) -> float:
        """Joint torque at standstill with the whole bus voltage across the winding, below the current limit [N m]
        (the voltage line of the torque-speed envelope, (B.9))."""
        return bus_stall_torque_nm(self)

    @staticmethod
    def from_datasheet(motor, gearbox, *, bus_voltage_v: float | None = None, peak_current_a: float | None = None) -> "FocParams":
        """From a catalog BLDC motor (``bipedlab.actuators.DCMotor`` with ``technology = bldc``) and gearbox; the
        peak current is the lower of ``peak_current_a`` (the driver's) and the motor's or module's own.

        Raises:
            ConfigError: not a BLDC motor.
        """
        if str(motor.technology) != "bldc":
            raise ConfigError(f"motor '{motor.name}' is not a BLDC motor (technology {motor.technology}); the FOC drive runs BLDC motors", field="motor")
        limits = [c for c in (peak_current_a, motor.peak_current_a) if c]
        peak = min(limits) if limits else 20.0
        return FocParams(bus_voltage_v=motor.nominal_voltage_v if bus_voltage_v is None else bus_voltage_v,
                         resistance_ohm=motor.resistance_ohm, inductance_h=motor.inductance_h, torque_constant_nm_a=motor.torque_constant_nm_a,
                         back_emf_v_s_rad=motor.back_emf_constant_v_s_rad, gear_ratio=gearbox.ratio, gear_efficiency=gearbox.efficiency, peak_current_a=peak, friction_torque_nm=motor.friction_torque_nm,
                         reflected_inertia_kgm2=reflected_inertia_kgm2(motor, gearbox), strain_wave_rated_torque_nm=strain_wave_rating(gearbox),
                         pole_pairs=float(motor.pole_pairs))


class FocDrive:
    """The FOC drives of n joints (vectorized); holds the q-axis currents.

    Args:
        params: one :class:`FocParams` for all joints, or one per joint (a sequence of n, or a
            :class:`~bipedlab.joints.motor_drive.DriveBank` of them).
        n: number of joints.
    """

    def __init__(self, params: FocParams | DriveBank | Sequence[FocParams], n: int) -> None:
        self.params = per_joint(params, FocParams, n)
        self.n = n
        self.current_a = np.zeros(n)

    def command_for(self, torque_nm: np.ndarray, joint_velocity_rad_s: np.ndarray) -> np.ndarray:
        """The current command (over the peak current, clipped to [-1, 1]) of joint torques ``torque_nm``: the q-axis
        current of that torque through the gear, the motor driving (the speed sets a strain-wave gear's efficiency; the
        current loop takes out the back-EMF itself)."""
        p = self.params
        i_cmd = driving_motor_torque(p, torque_nm, p.gear_ratio * np.asarray(joint_velocity_rad_s, float)) / p.torque_constant_nm_a
        return np.clip(i_cmd / p.peak_current_a, -1.0, 1.0)

    def reset(self) -> None:
        self.current_a = np.zeros(self.n)

    def step(self, duty: np.ndarray, joint_velocity_rad_s: np.ndarray, dt: float, *, brake: np.ndarray | None = None) -> DriveOutput:
        """Advance the currents by ``dt`` [s]; ``duty`` in [-1, 1] is the current command over the peak current."""
        p = self.params
        d = np.clip(np.asarray(duty, dtype=float), -1.0, 1.0)
        if brake is not None:
            d = np.where(brake, 0.0, d)
        i_ref = d * p.peak_current_a
        w_m = np.asarray(joint_velocity_rad_s, dtype=float) * p.gear_ratio
        emf = p.back_emf_v_s_rad * w_m
        i0 = self.current_a
        L = np.asarray(p.inductance_h, float)
        terms = dict(resistance_ohm=p.resistance_ohm, back_emf_v_s_rad=p.back_emf_v_s_rad, inductance_h=p.inductance_h, pole_pairs=p.pole_pairs)
        lo, hi = current_range_a(p.bus_voltage_v, w_m, **terms)  # what the bus holds at this speed (the selection's law)
        # the q-axis voltage the loop asks for; without an inductance the current is quasi-static, so it is the commanded
        # current's own (from the last current, an unreachable command would pass unsaturated every other step)
        v_q = np.where(L > 0, p.resistance_ohm * i0 + p.inductance_h * p.current_bandwidth_rad_s * (i_ref - i0), p.resistance_ohm * i_ref) + emf
        v_d = -reactance_ohm(w_m, p.inductance_h, p.pole_pairs) * np.where(L > 0, i0, i_ref)
        saturated = np.hypot(v_q, v_d) > p.bus_voltage_v
        # in the loop's range the current follows its first-order response exactly (stable for any dt), not carried out of
        # the range the bus holds; saturated, it approaches the end it is pushed to with L/R (exact RL step), not past the command
        i_loop = i_ref + (i0 - i_ref) * np.exp(-p.current_bandwidth_rad_s * dt)
        i_loop = np.clip(i_loop, np.minimum(i0, lo), np.maximum(i0, hi))
        end = np.where(v_q >= 0, hi, lo)
        i_sat = np.where(L > 0, end + (i0 - end) * np.exp(-p.resistance_ohm * dt / np.where(L > 0, L, 1.0)), end)
        i_sat = np.where((L > 0) & ((i_sat - i_ref) * (i0 - i_ref) < 0), i_ref, i_sat)  # a transient stops at the command; quasi-static (L = 0) it is the line
        i = np.where(saturated, i_sat, i_loop)
        v = np.where(saturated, p.bus_voltage_v, np.hypot(v_q, v_d)) * np.where(v_q >= 0, 1.0, -1.0)
        limited = np.abs(i) > p.peak_current_a
        i = np.clip(i, -p.peak_current_a, p.peak_current_a)
        self.current_a = i
        tau = joint_torque(p, i, w_m)
        return DriveOutput(torque_nm=tau, current_a=i.copy(), voltage_v=v, pwm_ratio=np.abs(v) / p.bus_voltage_v, current_limited=limited)
