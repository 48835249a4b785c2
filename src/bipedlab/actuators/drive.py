r"""A drive train (motor + gearbox at a supply voltage) and its achievable workspace.

Physically consistent form of thesis eqs. (3.3)-(3.4). The thesis scales the
*requirement* to the motor side, :math:`\tau_{stall} = \tau/(N\eta)`,
:math:`n_r = n_o N`; here the motor's line is mapped to the *output*:

.. math::

    \tau_{out} = N \eta\, \tau_m, \qquad \omega_{out} = \omega_m / N

(motoring; a back-driven gear returns :math:`\tau_{out} = N\tau_m/\eta`), and a
required sample :math:`(\omega, \tau)` at the joint is checked on the motor side:
:math:`\omega_m = N\omega`, :math:`\tau_m` from :meth:`Gearbox.motor_torque_nm`,
:math:`i = (\tau_m + \tau_f\,\mathrm{sign}\,\omega_m)/k_t`,
:math:`V = R i + k_e \omega_m`. Limits, each as a utilization (needed / available):

- voltage: :math:`|V| / V_a` with :math:`V_a = \min(V_{supply}, f_{ov} V_{nom})` (PWM can
  only lower the supply; the motor is not driven above ``max_overvoltage`` times its rating),
- peak current: :math:`|i| / I_{peak}` (the H-bridge's peak, 4 A in appendix A),
- gearbox: :math:`|\tau_{out}| / \tau_{int}` and :math:`|\omega_m| / \omega_{in,max}`,
- thermal: RMS current / min(motor continuous current, driver continuous current) and
  RMS output torque / gearbox continuous torque;
- winding temperature (motors with thermal data, :mod:`bipedlab.actuators.thermal`):
  the peak winding temperature rise over the requirement's samples repeated
  ``thermal.cycles`` times at ``thermal.ambient_c``, over the allowed rise. It comes on top
  of the RMS-current check (the issue's "peak, RMS and thermal limits"): the datasheet's
  continuous current is the steady state at the datasheet's ambient, while a run of
  ``thermal.cycles`` cycles may end before the housing warms up (600 one-step cycles are a
  quarter of an RE motor's housing time constant), and the winding check is what a hot
  ambient or a hard cycle adds. A motor **without** thermal data is marked "no thermal
  data" (``DriveCheck.thermal_data`` False) and keeps the continuous-current check alone;
  it is not an error.

A BLDC motor (FOC driver) with inductance and pole pairs given also pays the reactive
voltage: :math:`|V| = \sqrt{(R i + k_e\omega_m)^2 + (p\,\omega_m L i)^2}` (DC-equivalent,
phase-to-phase quantities, no field weakening). The voltage need, and the reachable speed of the
reasons and the envelope, are :mod:`bipedlab.actuators.voltage_limit`'s, the law the joint loop's FOC
drive model (:class:`bipedlab.joints.foc_drive.FocDrive`) holds its current to.

The *margin* of a drive is :math:`1/u_{max} - 1` for the largest utilization: the
requirement could grow by that fraction and still fit. Feasible = margin >= the
requested margin.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from bipedlab.actuators.dc_motor import DCMotor, Gearbox, TorqueSpeedLine
from bipedlab.actuators.requirements import JointRequirement
from bipedlab.actuators.thermal import ThermalParams, winding_temperature
from bipedlab.actuators.voltage_limit import speed_limit_rad_s, voltage_need_v
from bipedlab.exceptions import ConfigError
from bipedlab.units import RPM_PER_RAD_S



def applied_voltage_v(supply_voltage_v: float, nominal_voltage_v: float, max_overvoltage: float = 1.0) -> float:
    """The voltage a motor is driven at [V]: :math:`\\min(V_{supply}, f_{ov} V_{nom})`.

    PWM can only lower the supply, and the motor is not driven above ``max_overvoltage`` times its rated voltage
    ``nominal_voltage_v``. The selection sizes every drive at it (:attr:`Drive.applied_voltage_v`), and a walk on a
    design's drives runs each at it (``bus_voltage_v`` in ``metrics.json``'s ``selected``,
    :func:`bipedlab.joints.design_drives.drives_from_design`).
    """
    return min(float(supply_voltage_v), float(max_overvoltage) * float(nominal_voltage_v))


class Limit(enum.Enum):
    """The limit a requirement runs into."""

    VOLTAGE = "voltage (torque-speed line)"
    PEAK_CURRENT = "peak current"
    GEAR_TORQUE = "gearbox intermittent torque"
    GEAR_SPEED = "gearbox input speed"
    THERMAL_CURRENT = "continuous (RMS) current"
    GEAR_RMS_TORQUE = "gearbox continuous torque"
    WINDING_TEMPERATURE = "winding temperature"


@dataclass(frozen=True, kw_only=True)
class Electronics:
    """The motor driver.

    Attributes:
        supply_voltage_v: battery / bus voltage [V], > 0.
        peak_current_a: H-bridge peak current [A] (LMD18200: 4 A as used in the thesis).
        continuous_current_a: H-bridge continuous current [A] (LMD18200: 3 A).
        max_overvoltage: the motor is driven at most at this factor times its rated voltage.
        thermal: ambient temperature and cycles of the winding-temperature check.
    """

    supply_voltage_v: float
    peak_current_a: float = 4.0
    continuous_current_a: float = 3.0
    max_overvoltage: float = 1.0
    thermal: ThermalParams = ThermalParams()

    def __post_init__(self) -> None:
        for name in ("supply_voltage_v", "peak_current_a", "continuous_current_a", "max_overvoltage"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
                raise ConfigError(f"electronics: {name} must be a positive number, got {v!r}", field=name)
        if self.peak_current_a < self.continuous_current_a:
            raise ConfigError("electronics: peak_current_a must be >= continuous_current_a", field="peak_current_a")


@dataclass(frozen=True)
class Drive:
    """Motor + gearbox driven from a given electronics."""

    motor: DCMotor
    gear: Gearbox
    electronics: Electronics

    @property
    def mass_kg(self) -> float:
        return self.motor.mass_kg + self.gear.mass_kg

    @property
    def peak_current_a(self) -> float:
        """min(driver peak, motor peak when the datasheet gives one) [A]."""
        p = self.motor.peak_current_a
        return min(self.electronics.peak_current_a, p) if p > 0 else self.electronics.peak_current_a

    @property
    def applied_voltage_v(self) -> float:
        """The motor's voltage at this supply [V] (:func:`applied_voltage_v`)."""
        e = self.electronics
        return applied_voltage_v(e.supply_voltage_v, self.motor.nominal_voltage_v, e.max_overvoltage)

    @property
    def label(self) -> str:
        return f"{self.motor.name} + {self.gear.name} @ {self.electronics.supply_voltage_v:g} V"

    def output_line(self) -> TorqueSpeedLine:
        """The torque-speed line at the output (N eta tau_stall, omega_0 / N) at the applied voltage."""
        return self.gear.output_line(self.motor.line(self.applied_voltage_v))

    def peak_output_torque_nm(self) -> float:
        """Largest output torque: current limit through the gear, cut by the gear's intermittent rating [N m]."""
        tau_m = float(self.motor.torque_nm(self.peak_current_a, 1.0))
        return min(tau_m * self.gear.ratio * self.gear.full_load_efficiency, self.gear.max_intermittent_torque_nm)

    def envelope(self, n: int = 50) -> tuple[np.ndarray, np.ndarray]:
        """Boundary of the first-quadrant achievable workspace at the output.

        Returns:
            (speed_rad_s, torque_nm), each shape (n + 1,): torque from 0 to the peak output
            torque along the speed limit, then back to zero speed at the peak torque.
        """
        tau = np.linspace(0.0, self.peak_output_torque_nm(), n)
        speed = np.minimum(self._voltage_speed_rad_s(tau), self.gear.max_input_speed_rad_s / self.gear.ratio)
        return np.append(np.maximum(speed, 0.0), 0.0), np.append(tau, tau[-1])

    def continuous_output_torque_nm(self) -> float:
        """Thermal output torque limit: min(motor/H-bridge continuous current, gear rating) [N m]."""
        i = min(self.motor.max_continuous_current_a, self.electronics.continuous_current_a)
        tau = float(self.motor.torque_nm(i, 1.0)) * self.gear.ratio * self.gear.full_load_efficiency
        return min(tau, self.gear.max_continuous_torque_nm)

    def reachable_speed_rad_s(self, torque_nm: float) -> float:
        """Output speed reachable at output torque ``torque_nm`` (motoring) [rad/s]: where the voltage need of that
        torque's current reaches the applied voltage (:func:`~bipedlab.actuators.voltage_limit.speed_limit_rad_s`;
        the output line's speed for a drive without reactance)."""
        return max(float(self._voltage_speed_rad_s(abs(torque_nm))), 0.0)

    def _voltage_speed_rad_s(self, torque_nm):
        """Output speed [rad/s] at which motoring output torque ``torque_nm`` >= 0 meets the voltage limit, the gear at
        its full-load efficiency as in :meth:`output_line` (negative: not reachable at standstill)."""
        m, g = self.motor, self.gear
        i = (np.asarray(torque_nm, float) / (g.ratio * g.full_load_efficiency) + m.friction_torque_nm) / m.torque_constant_nm_a
        return speed_limit_rad_s(i, self.applied_voltage_v, **_voltage_terms(m)) / g.ratio


@dataclass(frozen=True)
class DriveCheck:
    """A drive against one joint's requirement.

    Attributes:
        joint: the joint.
        utilization: needed / available for each limit (> 1 breaks it).
        margin: 1 / max utilization - 1.
        worst: the binding limit.
        reason: why it fails (or the tightest limit if it passes), in words with numbers.
        rms_current_a: time-weighted RMS motor current [A].
        joule_loss_w: mean copper loss i^2 R (at 25 °C resistance, or at the winding
            temperature when the thermal model ran) [W].
        peak_winding_c: peak winding temperature [°C]; nan without thermal data.
        thermal_data: the motor has thermal data (False: "no thermal data", the
            winding-temperature check was skipped).
    """

    joint: str
    utilization: dict[Limit, float]
    margin: float
    worst: Limit
    reason: str
    rms_current_a: float = float("nan")
    joule_loss_w: float = float("nan")
    peak_winding_c: float = float("nan")
    thermal_data: bool = False

    def feasible(self, required_margin: float) -> bool:
        return self.margin >= required_margin - 1e-12


def _reason(drive: Drive, req: JointRequirement, limit: Limit, k: int, scale: float, util: float) -> str:
    j, g, m = req.joint, drive.gear, drive.motor
    w, tau = abs(req.speed_rad_s[k]) * scale, abs(req.torque_nm[k]) * scale
    if limit is Limit.VOLTAGE:
        reach = drive.reachable_speed_rad_s(tau) * RPM_PER_RAD_S
        return f"{j}: {w * RPM_PER_RAD_S:.0f} rpm needed at {tau:.2f} N·m, {reach:.0f} rpm reachable"
    if limit is Limit.PEAK_CURRENT:
        return f"{j}: {tau:.2f} N·m needed, {drive.peak_output_torque_nm():.2f} N·m reachable at the {drive.peak_current_a:g} A current limit"
    if limit is Limit.WINDING_TEMPERATURE:
        t_a = drive.electronics.thermal.ambient_c
        return (f"{j}: winding reaches {t_a + util * (m.max_winding_temperature_c - t_a):.0f} °C after {drive.electronics.thermal.cycles} "
                f"cycles at {t_a:g} °C ambient, limit {m.max_winding_temperature_c:g} °C")
    if limit is Limit.GEAR_TORQUE:
        return f"{j}: {tau:.2f} N·m needed, gearbox intermittent limit {g.max_intermittent_torque_nm:.2f} N·m"
    if limit is Limit.GEAR_SPEED:
        return f"{j}: {w * RPM_PER_RAD_S:.0f} rpm needed, gearbox input limit allows {g.max_input_speed_rad_s / g.ratio * RPM_PER_RAD_S:.0f} rpm"
    rms = req.rms_torque_nm * scale
    if limit is Limit.THERMAL_CURRENT:
        i = _continuous_current(drive)
        return f"{j}: RMS current {util * i * scale:.2f} A needed (RMS torque {rms:.2f} N·m), thermal limit {i:.2f} A"
    return f"{j}: RMS {rms:.2f} N·m needed, gearbox continuous limit {g.max_continuous_torque_nm:.2f} N·m"


def _continuous_current(drive: Drive) -> float:
    """The RMS-current limit: the motor's datasheet continuous current and the driver's, whichever is lower."""
    return min(drive.motor.max_continuous_current_a, drive.electronics.continuous_current_a)


def _voltage_terms(m: DCMotor) -> dict[str, float]:
    """The motor's terms of the voltage law: R, k_e, and L and p for a BLDC motor on its FOC driver (a brushed motor on
    the H-bridge has no reactive voltage)."""
    bldc = m.technology == "bldc"
    return {"resistance_ohm": m.resistance_ohm, "back_emf_v_s_rad": m.back_emf_constant_v_s_rad,
            "inductance_h": m.inductance_h if bldc else 0.0, "pole_pairs": m.pole_pairs if bldc else 0.0}


def check_drive(drive: Drive, req: JointRequirement, *, margin: float = 0.0) -> DriveCheck:
    """Check a drive against a joint requirement (see the module docstring).

    Args:
        drive: the drive train.
        req: the joint's required workspace.
        margin: headroom the messages quote the needs with (fraction, >= 0).
    """
    m, g = drive.motor, drive.gear
    w_m = g.motor_speed_rad_s(req.speed_rad_s)
    tau_m = g.motor_torque_nm(req.torque_nm, req.speed_rad_s)
    i = m.current_a(tau_m, w_m)
    v = voltage_need_v(i, w_m, **_voltage_terms(m))
    per_sample = {
        Limit.VOLTAGE: np.abs(v) / drive.applied_voltage_v,
        Limit.PEAK_CURRENT: np.abs(i) / drive.peak_current_a,
        Limit.GEAR_TORQUE: np.abs(req.torque_nm) / g.max_intermittent_torque_nm,
        Limit.GEAR_SPEED: np.abs(w_m) / g.max_input_speed_rad_s,
    }
    util = {lim: float(np.max(x)) for lim, x in per_sample.items()}
    i_rms = req.rms(i)
    util[Limit.THERMAL_CURRENT] = i_rms / _continuous_current(drive)
    util[Limit.GEAR_RMS_TORQUE] = req.rms_torque_nm / g.max_continuous_torque_nm
    loss, peak_c = i_rms**2 * m.resistance_ohm, float("nan")
    if m.has_thermal_data and max(util.values()) <= 1.0 + margin + 1.0:  # the thermal model only for candidates still in the race
        th = drive.electronics.thermal
        res = winding_temperature(m, i, req.weight_s, th)
        loss, peak_c = res.mean_loss_w, res.peak_winding_c
        allowed = m.max_winding_temperature_c - th.ambient_c
        util[Limit.WINDING_TEMPERATURE] = (peak_c - th.ambient_c) / allowed if allowed > 0 else np.inf
    worst = max(util, key=util.__getitem__)
    k = int(np.argmax(per_sample[worst])) if worst in per_sample else 0
    u_max = util[worst]
    return DriveCheck(req.joint, util, (1.0 / u_max - 1.0) if u_max > 0 else np.inf, worst, _reason(drive, req, worst, k, 1.0 + margin, u_max),
                      rms_current_a=i_rms, joule_loss_w=float(loss), peak_winding_c=peak_c, thermal_data=m.has_thermal_data)
