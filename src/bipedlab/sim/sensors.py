"""Sensor models of the plant: what a controller may read, with noise and quantization.

:class:`SensorReader` turns MuJoCo's ``sensordata`` into :class:`Sensors`
(joint encoders, foot force/torque sensors, IMU) through index arrays built
once, and adds the errors of :class:`SensorNoise`: Gaussian F/T noise and
encoder quantization. :class:`Push` is a disturbance force on a body.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import mujoco
import numpy as np

from bipedlab.exceptions import ConfigError
from bipedlab.sim.plant import Plant


@dataclass(frozen=True, kw_only=True)
class SensorNoise:
    """Sensor errors.

    Attributes:
        force_std: std of the F/T force noise [N] (each axis).
        torque_std: std of the F/T torque noise [N m] (each axis).
        encoder_counts: encoder resolution [counts per revolution] (0: ideal).
    """

    force_std: float = 0.0
    torque_std: float = 0.0
    encoder_counts: int = 0

    def __post_init__(self) -> None:
        for name in ("force_std", "torque_std", "encoder_counts"):
            value = getattr(self, name)
            if not (value >= 0 and np.isfinite(value)):  # NaN fails too
                raise ConfigError(f"sensor noise `{name}` must be a finite number >= 0, got {value!r}", field=name)


class Sensors(NamedTuple):
    """One sample of the robot's sensors (immutable; a NamedTuple because one is read every 1 kHz tick).

    Attributes:
        joint_pos: encoder angles [rad], in :attr:`SensorReader.joint_names` order.
        joint_vel: joint velocities [rad/s], same order.
        foot_force: (2, 3) force the sole's parent exerts on the sole, site frame, left then right [N].
        foot_torque: (2, 3) the matching torques about the sole site [N m].
        imu_quat: trunk IMU orientation (w, x, y, z), NaN when the robot has no IMU (the walking
            controller does not use it: its posture comes from the encoders, sec. 5.4.3).
    """

    joint_pos: np.ndarray
    joint_vel: np.ndarray
    foot_force: np.ndarray
    foot_torque: np.ndarray
    imu_quat: np.ndarray


_NO_IMU = np.full(4, np.nan)
_NO_IMU.flags.writeable = False
_NO_FT = np.full((2, 3), np.nan)
_NO_FT.flags.writeable = False


class SensorReader:
    """Reads :class:`Sensors` from MuJoCo data with the errors of ``noise``.

    Args:
        plant: the compiled plant.
        noise: sensor errors (default: ideal).
        rng: random generator for the noise.
    """

    def __init__(self, plant: Plant, noise: SensorNoise | None = None, rng: np.random.Generator | None = None, *, foot_sensors_required: bool = True) -> None:
        m = plant.model
        self.joint_names = tuple(plant.spec.joint_names())

        def adr(name: str) -> int:
            i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, name)
            if i < 0:
                raise ConfigError(f"robot {plant.spec.name!r} has no sensor {name!r} (needs joint encoders and foot force/torque sensors)", field="robot")
            return int(m.sensor_adr[i])

        if {f.side for f in plant.spec.feet} != {"left", "right"}:
            raise ConfigError(f"robot {plant.spec.name!r} needs a left and a right foot, has {sorted(f.side for f in plant.spec.feet)}", field="robot")
        self._pos = np.array([adr(f"{n}_pos") for n in self.joint_names])
        self._vel = np.array([adr(f"{n}_vel") for n in self.joint_names])
        feet = {f.side: f.name for f in plant.spec.feet}
        has_ft = all(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, f"{feet[s]}_{k}") >= 0 for s in ("left", "right") for k in ("force", "torque"))
        if has_ft or foot_sensors_required:
            self._force = np.array([adr(f"{feet[s]}_force") + i for s in ("left", "right") for i in range(3)])
            self._torque = np.array([adr(f"{feet[s]}_torque") + i for s in ("left", "right") for i in range(3)])
        else:  # a robot without foot force/torque sensors reads NaN there (a controller that needs them must say so)
            self._force = self._torque = None
        imu = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, "imu_quat")  # optional: no IMU is needed to walk
        self._quat = int(m.sensor_adr[imu]) + np.arange(4) if imu >= 0 else None
        self.noise = noise or SensorNoise()
        self.rng = rng or np.random.default_rng(0)

    @property
    def pos_adr(self) -> tuple[int, ...]:
        """``sensordata`` addresses of the joint position sensors, in ``joint_names`` order."""
        return tuple(int(i) for i in self._pos)

    @property
    def vel_adr(self) -> tuple[int, ...]:
        """``sensordata`` addresses of the joint velocity sensors, in ``joint_names`` order."""
        return tuple(int(i) for i in self._vel)

    @property
    def force_adr(self) -> tuple[int, ...]:
        """``sensordata`` addresses of the feet's force sensors (left xyz, right xyz); () without them."""
        return () if self._force is None else tuple(int(i) for i in self._force)

    @property
    def torque_adr(self) -> tuple[int, ...]:
        """``sensordata`` addresses of the feet's torque sensors (left xyz, right xyz); () without them."""
        return () if self._torque is None else tuple(int(i) for i in self._torque)

    def read(self, data: mujoco.MjData) -> Sensors:
        sd = data.sensordata
        q, v = sd[self._pos], sd[self._vel]
        if self._force is None:
            f, tq = _NO_FT, _NO_FT
        else:
            f, tq = sd[self._force].reshape(2, 3), sd[self._torque].reshape(2, 3)
        n = self.noise
        if n.encoder_counts:
            res = 2 * np.pi / n.encoder_counts
            q = np.round(q / res) * res
        if n.force_std:
            f = f + self.rng.normal(0.0, n.force_std, f.shape)
        if n.torque_std:
            tq = tq + self.rng.normal(0.0, n.torque_std, tq.shape)
        return Sensors(q, v, f, tq, sd[self._quat] if self._quat is not None else _NO_IMU)


@dataclass(frozen=True, kw_only=True)
class Push:
    """A constant force on a body for a short time (an impulse ``force * duration_s``).

    Attributes:
        t_s: start time [s].
        duration_s: duration [s].
        force: world-frame force (x, y, z) [N].
        body: body name (default the trunk).
    """

    t_s: float
    duration_s: float
    force: tuple[float, float, float]
    body: str = "torso"

    @property
    def impulse_ns(self) -> float:
        return float(np.linalg.norm(self.force)) * self.duration_s

    def apply(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Add the force to ``xfrc_applied`` of the body while the push lasts (the loop clears it each step)."""
        if self.t_s <= data.time < self.t_s + self.duration_s:
            data.xfrc_applied[model.body(self.body).id, :3] += self.force
