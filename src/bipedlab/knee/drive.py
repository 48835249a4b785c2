r"""The knee drive: DC motor + gearbox + current-limited H-bridge, seen at the joint.

The controller commands a joint torque; the amplifier turns it into a motor
current :math:`i = \tau_{cmd} / (k_t N)`, clipped to the permissible current and
to what the supply voltage allows against the back-EMF,
:math:`(\pm U - k_e N \omega) / R`. The joint then receives

.. math::

    \tau = N\eta\,\tau_m\ \text{(motoring)},\qquad \tau = N\tau_m/\eta\ \text{(back-driven)},
    \qquad \tau_m = k_t i - \tau_f\,\mathrm{sign}(\omega),

plus the gear's Coulomb friction at the joint (MuJoCo ``frictionloss``). Friction
and gear losses oppose the motion, and the back-EMF only limits accelerating, so
braking is stronger than accelerating: :math:`a_{max,brake} > a_{max,accel}`
(thesis sec. 5.3.1). The motor and gear are :mod:`bipedlab.actuators.dc_motor`
datasheet models.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from bipedlab.actuators.dc_motor import DCMotor, Gearbox
from bipedlab.exceptions import ConfigError
from bipedlab.models.spec import RobotSpec

# The thesis's knee drive, as datasheet values (no robot module is read here: a robot's own knee
# is taken with KneeDrive.for_joint). Maxon RE 30 (60 W, 24 V) class motor; rotor inertia 30 g cm^2,
# so that N^2 J_rotor = 0.03 kg m^2 at 100:1 (theta's knee armature).
ROTOR_INERTIA_KGM2 = 3.0e-6
DISK_INERTIA_KGM2 = 0.5 * 0.3 * 0.04**2  # the driven disk with the tappets: 0.3 kg, radius 0.04 m, about its axis
KNEE_MOTOR = DCMotor(
    name="RE30-24V (knee, approx.)",
    nominal_voltage_v=24.0,
    resistance_ohm=0.611,
    torque_constant_nm_a=0.0259,
    speed_constant_rad_s_v=38.6,
    no_load_speed_rad_s=922.0,
    no_load_current_a=0.1,
    stall_torque_nm=1.01,
    max_continuous_current_a=4.0,
    rotor_inertia_kgm2=ROTOR_INERTIA_KGM2,
    mass_kg=0.24,
    source="approximate Maxon RE 30 60 W 24 V datasheet values; rotor inertia matched to theta's knee armature",
)
KNEE_GEAR = Gearbox(
    name="planetary 100:1 (knee, approx.)",
    ratio=100.0,
    efficiency=0.72,
    max_continuous_torque_nm=15.0,
    max_intermittent_torque_nm=30.0,
    max_input_speed_rad_s=840.0,
    mass_kg=0.36,
    source="approximate Maxon GP 42 C class values, ratio chosen to match theta's knee armature",
)


@dataclass(frozen=True, kw_only=True)
class KneeDrive:
    """Motor, gear and amplifier of the knee, and the driven part's inertia.

    Attributes:
        motor, gearbox: datasheet models.
        supply_voltage_v: H-bridge supply U [V].
        max_current_a: maximum permissible motor current [A].
        joint_friction_nm: Coulomb friction of the gear at the joint [N m].
        disk_inertia_kgm2: driven part's inertia about the knee axis [kg m^2]
            (the reflected rotor inertia N^2 J_rotor is added).
    """

    motor: DCMotor = KNEE_MOTOR
    gearbox: Gearbox = KNEE_GEAR
    supply_voltage_v: float = 24.0
    max_current_a: float = 10.0
    joint_friction_nm: float = 0.5
    disk_inertia_kgm2: float = DISK_INERTIA_KGM2

    def __post_init__(self) -> None:
        for name in ("supply_voltage_v", "max_current_a", "disk_inertia_kgm2"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"{name} must be > 0, got {v!r}", field=name)
        if not (math.isfinite(self.joint_friction_nm) and self.joint_friction_nm >= 0):
            raise ConfigError(f"joint_friction_nm must be >= 0, got {self.joint_friction_nm!r}", field="joint_friction_nm")

    @classmethod
    def for_joint(cls, spec: RobotSpec, joint: str, **overrides) -> KneeDrive:
        """The drive of a robot's knee ``joint``: the driven part's inertia about the joint axis from the
        child link's inertia, the rotor's from the joint's armature through this gear (the rest as given).

        Raises:
            ConfigError: ``joint`` is not a joint of ``spec`` or has no armature.
        """
        names = [j.name for j in spec.joints]
        if joint not in names:
            raise ConfigError(f"robot {spec.name!r} has no joint {joint!r}; joints: {', '.join(names)}", field="joint")
        j = spec.joint(joint)
        if not j.armature > 0:
            raise ConfigError(f"knee joint {joint!r} of robot {spec.name!r} has no armature (rotor inertia) to take the drive from", field="joint")
        inertia = spec.link(j.child).inertial.matrix()
        axis = np.asarray(j.axis, float) / np.linalg.norm(j.axis)
        kw = {k: v for k, v in overrides.items() if k not in ("motor", "disk_inertia_kgm2")}
        gear = overrides.get("gearbox", cls.__dataclass_fields__["gearbox"].default)
        motor = replace(overrides.get("motor", KNEE_MOTOR), rotor_inertia_kgm2=float(j.armature) / gear.ratio**2)
        return cls(motor=motor, disk_inertia_kgm2=float(axis @ inertia @ axis), **kw)

    @property
    def armature_kgm2(self) -> float:
        """Reflected rotor inertia N^2 J_rotor [kg m^2]."""
        return self.gearbox.ratio**2 * self.motor.rotor_inertia_kgm2

    @property
    def inertia_kgm2(self) -> float:
        """Driven part + reflected rotor [kg m^2] (what the transition mode accelerates)."""
        return self.armature_kgm2 + self.disk_inertia_kgm2

    @property
    def torque_limit_nm(self) -> float:
        """Joint torque command that asks for the maximum current: k_t I_max N [N m]."""
        return self.motor.torque_constant_nm_a * self.max_current_a * self.gearbox.ratio

    @property
    def friction_decel_rad_s2(self) -> float:
        """Deceleration of the driven part by friction alone: (tau_c + N tau_f) / J [rad/s^2]."""
        return (self.joint_friction_nm + self.gearbox.ratio * self.motor.friction_torque_nm) / self.inertia_kgm2

    def max_accelerations(self) -> tuple[float, float]:
        """(a_max,accel, a_max,brake) of the driven part alone at low speed [rad/s^2]."""
        n, eta = self.gearbox.ratio, self.gearbox.efficiency
        ki, tf = self.motor.torque_constant_nm_a * self.max_current_a, self.motor.friction_torque_nm
        accel = n * eta * (ki - tf) - self.joint_friction_nm
        brake = n * (ki + tf) / eta + self.joint_friction_nm
        return accel / self.inertia_kgm2, brake / self.inertia_kgm2

    def joint_torque(self, torque_cmd_nm: float, speed_rad_s: float) -> float:
        """Torque the motor and gear put on the joint for a command, at joint speed (no Coulomb gear friction).

        Args:
            torque_cmd_nm: commanded joint torque [N m].
            speed_rad_s: joint speed [rad/s].
        """
        m, n = self.motor, self.gearbox.ratio
        w_m = n * speed_rad_s
        i = torque_cmd_nm / (m.torque_constant_nm_a * n)
        i = min(max(i, -self.max_current_a), self.max_current_a)
        emf = w_m / m.speed_constant_rad_s_v
        i = min(max(i, (-self.supply_voltage_v - emf) / m.resistance_ohm), (self.supply_voltage_v - emf) / m.resistance_ohm)
        tau_m = m.torque_constant_nm_a * i - m.friction_torque_nm * math.copysign(1.0, w_m) * (w_m != 0.0)
        eta = self.gearbox.efficiency
        return n * eta * tau_m if tau_m * speed_rad_s >= 0.0 else n * tau_m / eta
