"""A joint PD control loop on the MuJoCo plant at a control rate (thesis eq. 4.6, App. A).

Every ``ctrl_dt`` the loop reads the joint encoders (``<joint>_pos``/``<joint>_vel``
sensors) and the foot force/torque sensors, asks a reference callback for
``q_d`` (and optionally ``qdot_d``), computes

    tau = K_P dz(q_d - q, b) + K_D (qdot_d - qdot),

clips it to the actuator range and holds it for ``ctrl_dt / sim_dt`` physics
steps (a zero-order hold, like the robot's 250 Hz joint board). ``dz`` is a
dead zone of half-width ``b`` [rad] between the commanded motor angle and the
joint: the emulated gear backlash (``b = 0`` gives plain PD). The callback sees
only :class:`Sensors`, never MuJoCo's state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import mujoco
import numpy as np

from bipedlab.exceptions import ConfigError, ModelError
from bipedlab.sim.plant import Plant


@dataclass(frozen=True, kw_only=True)
class PDLoopParams:
    """Parameters of :class:`PDLoop`.

    Attributes:
        joints: controlled joints (actuators of the same names).
        kp: K_P [N m/rad], scalar or per joint, > 0.
        kd: K_D [N m s/rad], scalar or per joint, >= 0.
        ctrl_dt: control period [s], a multiple of the plant's timestep.
        backlash_rad: dead-zone half-width per joint [rad], >= 0.
    """

    joints: tuple[str, ...]
    kp: float | tuple[float, ...] = 100.0
    kd: float | tuple[float, ...] = 1.0
    ctrl_dt: float = 0.004
    backlash_rad: float | tuple[float, ...] = 0.0

    def __post_init__(self) -> None:
        if not self.joints:
            raise ConfigError("PDLoopParams.joints is empty", field="joints")
        for name, strict in (("kp", True), ("kd", False), ("backlash_rad", False)):
            v = np.atleast_1d(np.asarray(getattr(self, name), dtype=float))
            if v.size not in (1, len(self.joints)) or not np.all(np.isfinite(v)) or np.any(v < 0) or (strict and np.any(v == 0)):
                raise ConfigError(f"PDLoopParams.{name} must be finite, {'> 0' if strict else '>= 0'}, scalar or one per joint, got {getattr(self, name)!r}", field=name)
        if not math.isfinite(self.ctrl_dt) or self.ctrl_dt <= 0:
            raise ConfigError(f"PDLoopParams.ctrl_dt must be > 0 [s], got {self.ctrl_dt}", field="ctrl_dt")


@dataclass(frozen=True)
class Sensors:
    """What a controller may read at one tick.

    Attributes:
        t: time [s].
        q, qdot: joint encoder angles [rad] and velocities [rad/s] in the loop's joint order.
        wrenches: foot force/torque sensors by foot name, (fx, fy, fz, tx, ty, tz) [N, N m]
            in the foot frame.
    """

    t: float
    q: np.ndarray
    qdot: np.ndarray
    wrenches: dict[str, np.ndarray] = field(default_factory=dict)


Reference = Callable[[Sensors], "np.ndarray | tuple[np.ndarray, np.ndarray]"]


@dataclass
class LoopLog:
    """Per-tick log (time along axis 0); ``qpos`` is the plant's ground truth, for evaluation only."""

    t: list = field(default_factory=list)
    q: list = field(default_factory=list)
    qdot: list = field(default_factory=list)
    q_d: list = field(default_factory=list)
    tau: list = field(default_factory=list)
    qpos: list = field(default_factory=list)
    wrenches: dict = field(default_factory=dict)

    def arrays(self) -> dict[str, np.ndarray]:
        out = {k: np.array(getattr(self, k)) for k in ("t", "q", "qdot", "q_d", "tau", "qpos")}
        out.update({f"wrench_{k}": np.array(v) for k, v in self.wrenches.items()})
        return out


def _per_joint(value, n: int) -> np.ndarray:
    v = np.atleast_1d(np.asarray(value, dtype=float))
    return np.full(n, v[0]) if v.size == 1 else v.copy()


def dead_zone(x: np.ndarray, b: np.ndarray) -> np.ndarray:
    """sign(x) max(|x| - b, 0): zero inside the gap of half-width b."""
    return np.sign(x) * np.maximum(np.abs(x) - b, 0.0)


class PDLoop:
    """Independent joint PD controllers (4.6) on a plant, run at ``ctrl_dt``.

    Args:
        plant: the MuJoCo plant.
        params: joints, gains, rate and backlash.

    Raises:
        ConfigError: unknown joint/actuator, or ``ctrl_dt`` not a multiple of the timestep.
    """

    def __init__(self, plant: Plant, params: PDLoopParams) -> None:
        unknown = [j for j in params.joints if j not in plant.actuator_index]
        if unknown:
            raise ConfigError(f"no actuator for joint(s) {unknown}; actuators: {', '.join(plant.actuator_index)}", field="joints")
        sim_dt = float(plant.model.opt.timestep)
        ratio = params.ctrl_dt / sim_dt
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ConfigError(f"ctrl_dt = {params.ctrl_dt} s is not a multiple of the plant timestep {sim_dt} s", field="ctrl_dt")
        n = len(params.joints)
        self.plant, self.params, self.substeps = plant, params, int(round(ratio))
        self.kp, self.kd, self.backlash = (_per_joint(getattr(params, a), n) for a in ("kp", "kd", "backlash_rad"))
        self._act = np.array([plant.actuator_index[j] for j in params.joints])
        self._lim = plant.model.actuator_ctrlrange[self._act]
        self._feet = [f.name for f in plant.spec.feet if f.ft_sensor]
        # sensor addresses resolved once, by name (a missing sensor raises ModelError here)
        self._pos = np.array([self._address(f"{j}_pos") for j in params.joints])
        self._vel = np.array([self._address(f"{j}_vel") for j in params.joints])
        self._wrench = {f: np.concatenate([self._address(f"{f}_force", 3), self._address(f"{f}_torque", 3)]) for f in self._feet}

    def _address(self, name: str, dim: int = 1) -> np.ndarray | int:
        try:
            adr = int(self.plant.model.sensor(name).adr[0])
        except KeyError:
            raise ModelError(f"plant {self.plant.spec.name!r} has no sensor {name!r}", element=name) from None
        return adr if dim == 1 else np.arange(adr, adr + dim)

    def read(self, data: mujoco.MjData) -> Sensors:
        """Sensor readings at the current state."""
        sd = data.sensordata
        wr = {f: sd[idx] for f, idx in self._wrench.items()}
        return Sensors(t=float(data.time), q=sd[self._pos], qdot=sd[self._vel], wrenches=wr)

    def torque(self, sensors: Sensors, q_d: np.ndarray, qdot_d: np.ndarray | None = None) -> np.ndarray:
        """PD torque with dead zone, clipped to the actuator limits [N m]."""
        v_d = np.zeros_like(sensors.qdot) if qdot_d is None else qdot_d
        tau = self.kp * dead_zone(np.asarray(q_d) - sensors.q, self.backlash) + self.kd * (v_d - sensors.qdot)
        return np.clip(tau, self._lim[:, 0], self._lim[:, 1])

    def run(self, data: mujoco.MjData, duration_s: float, reference: Reference, log: LoopLog | None = None) -> LoopLog:
        """Run ``duration_s`` seconds; ``reference(sensors)`` returns q_d or (q_d, qdot_d).

        Raises:
            ConfigError: the reference gives a non-finite q_d or qdot_d (the ticks done so far stay in ``log``).
        """
        log = log if log is not None else LoopLog()
        m = self.plant.model
        for _ in range(int(round(duration_s / self.params.ctrl_dt))):
            sensors = self.read(data)
            ref = reference(sensors)
            q_d, qdot_d = ref if isinstance(ref, tuple) else (ref, None)
            tau = self.torque(sensors, q_d, qdot_d)
            if not np.all(np.isfinite(tau)):  # never send NaN to a joint
                bad = [j for j, ok in zip(self.params.joints, np.isfinite(tau)) if not ok]
                raise ConfigError(f"the reference at t = {sensors.t:.3f} s is not finite for joint(s) {bad}; nothing was sent to the joints", field="reference")
            data.ctrl[self._act] = tau
            self._record(log, data, sensors, q_d, tau)
            for _ in range(self.substeps):
                mujoco.mj_step(m, data)
        return log

    @staticmethod
    def _record(log: LoopLog, data, sensors: Sensors, q_d, tau) -> None:
        log.t.append(sensors.t)
        log.q.append(sensors.q)
        log.qdot.append(sensors.qdot)
        log.q_d.append(np.array(q_d, dtype=float))
        log.tau.append(tau)
        log.qpos.append(data.qpos.copy())
        for k, w in sensors.wrenches.items():
            log.wrenches.setdefault(k, []).append(w)
