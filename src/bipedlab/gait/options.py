"""Options of the gait optimal-control problem (thesis sec. 3.3, appendix B)."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Mapping

from bipedlab.bounds import check_number, interval
from bipedlab.exceptions import ConfigError


class Cost(enum.Enum):
    """Cost terms; combine them with weights in :attr:`GaitOptions.cost`.

    ``TORQUE_SQUARED``: integral of u^T u (3.1) [N^2 m^2 s].
    ``JOULE``: Joule loss J_e1 (B.11), (1/s) * integral of sum_i c_i u_i^2 with
    c_i = R_i / (G_i K_i)^2 from :attr:`GaitOptions.joule_coefficients` (1 by default).
    ``SPECIFIC_RESISTANCE``: J_e2 (B.12), integral of sum_i |u_i qd_i| / (m g v)
    (|.| smoothed).
    ``BALANCE``: J_s1 (B.10), (1/d) * integral of |GCoM - FRI|^2; with point feet
    and no ankle torque the FRI is the stance contact point.
    """

    TORQUE_SQUARED = "torque"
    JOULE = "joule"
    SPECIFIC_RESISTANCE = "specific-resistance"
    BALANCE = "balance"


class Collocation(enum.Enum):
    """Transcription of the dynamics between nodes."""

    TRAPEZOIDAL = "trapezoidal"
    HERMITE_SIMPSON = "hermite-simpson"


@dataclass(frozen=True, kw_only=True)
class GaitBounds:
    """Magnitude bounds (B.8); ``None`` takes the robot spec's joint limits.

    Attributes:
        joint_velocity_rad_s: |qd_i| bound of every actuated joint [rad/s].
        torque_nm: |u_i| bound [N m].
        torque_rate_nm_s: |du_i/dt| bound [N m/s] (None: free).
        torso_pitch_rad: (lower, upper) torso pitch [rad].
        step_time_s: (lower, upper) step duration when it is free [s].
        joint_position_rad: per joint name (lower, upper) overriding the spec [rad].
        absolute_angle_rad: |angle of every link w.r.t. the vertical| bound [rad]
            (None: free), as in Kelly's five-link problem.
    """

    joint_velocity_rad_s: float | None = None
    torque_nm: float | None = None
    torque_rate_nm_s: float | None = None
    torso_pitch_rad: tuple[float, float] = (-0.6, 0.6)
    step_time_s: tuple[float, float] = (0.15, 1.5)
    joint_position_rad: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    absolute_angle_rad: float | None = None

    def __post_init__(self) -> None:
        for name in ("joint_velocity_rad_s", "torque_nm", "torque_rate_nm_s", "absolute_angle_rad"):
            val = getattr(self, name)
            if val is not None and not (math.isfinite(val) and val > 0):
                raise ConfigError(f"bounds.{name} must be > 0, got {val!r}", field=f"bounds.{name}")
        for name in ("torso_pitch_rad", "step_time_s"):
            lo, hi = getattr(self, name)
            if not lo < hi:
                raise ConfigError(f"bounds.{name} must be (lower, upper) with lower < upper, got {(lo, hi)!r}", field=f"bounds.{name}")
        if self.step_time_s[0] <= 0:
            raise ConfigError("bounds.step_time_s lower bound must be > 0", field="bounds.step_time_s")
        object.__setattr__(self, "joint_position_rad", dict({k: (float(a), float(b)) for k, (a, b) in dict(self.joint_position_rad).items()}))


CostSpec = Cost | Mapping[Cost, float]


@dataclass(frozen=True, kw_only=True)
class GaitOptions:
    """One periodic walking step of a planar point-foot biped.

    Attributes:
        robot: built-in robot name (a planar biped, e.g. ``"planar5-12kg"``) or the path
            of a .urdf / .xml file whose mapping makes it one (``root = "planar"``,
            two point feet, mirrored legs; see :mod:`bipedlab.models.importers`).
        speed_m_s: average forward speed [m/s], > 0.
        power_w: per-joint power bound max |qd_i u_i| <= P_W (3.1) [W]; None: free.
        cost: one :class:`Cost` or {Cost: weight}; strings (enum values) accepted.
        nodes: number of collocation nodes N (>= 5).
        collocation: trapezoidal or Hermite-Simpson.
        step_length_m: fixed step length [m] (None: step_time_s * speed_m_s or free).
        step_time_s: fixed step duration [s] (None: step_length_m / speed_m_s or free).
        clearance_m: swing-foot height at mid-step >= this [m].
        mu: friction coefficient of the stance contact (B.5).
        bounds: :class:`GaitBounds`.
        motor_lines: per joint name (stall_torque_nm, no_load_speed_rad_s) of the
            torque-speed line (B.9): |u| <= stall * (1 - |qd| / no_load).
        joule_coefficients: per joint name R / (G K)^2 [1/(N m^2) W...] for J_e1;
            1 when missing.
        link_mass_add_kg: extra mass per link name [kg] (the link's inertia scales
            with its mass: uniform density, as the thesis assumes).
        periodic_contact_force: also require f_c(0) = f_c(t_f^-) (B.3).
        impact_lift_off: require the old stance foot to leave the ground upwards
            after impact and the impact impulse to push (unilateral).
    """

    robot: str = "planar5-12kg"
    speed_m_s: float = 0.555
    power_w: float | None = 20.0
    cost: CostSpec = Cost.TORQUE_SQUARED
    nodes: int = 40
    collocation: Collocation = Collocation.TRAPEZOIDAL
    step_length_m: float | None = None
    step_time_s: float | None = None
    clearance_m: float = 0.02
    mu: float = 0.7
    bounds: GaitBounds = field(default_factory=GaitBounds)
    motor_lines: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    joule_coefficients: Mapping[str, float] = field(default_factory=dict)
    link_mass_add_kg: Mapping[str, float] = field(default_factory=dict)
    periodic_contact_force: bool = False
    impact_lift_off: bool = True

    def __post_init__(self) -> None:
        _check_positive("speed_m_s", self.speed_m_s)
        if self.power_w is not None:
            _check_positive("power_w", self.power_w)
        if not isinstance(self.nodes, int) or isinstance(self.nodes, bool) or self.nodes < 5:
            raise ConfigError(f"nodes must be an integer >= 5, got {self.nodes!r}", field="nodes")
        object.__setattr__(self, "collocation", _enum(Collocation, self.collocation, "collocation"))
        object.__setattr__(self, "cost", _cost_weights(self.cost))
        for name in ("step_length_m", "step_time_s"):
            if getattr(self, name) is not None:
                _check_positive(name, getattr(self, name))
        if self.step_length_m is not None and self.step_time_s is not None:
            if abs(self.step_length_m - self.speed_m_s * self.step_time_s) > 1e-6 * max(1.0, self.step_length_m):
                raise ConfigError(
                    f"step_length_m ({self.step_length_m}) must equal speed_m_s * step_time_s ({self.speed_m_s * self.step_time_s:.6g}) when both are fixed",
                    field="step_time_s",
                )
        if not (math.isfinite(self.clearance_m) and self.clearance_m >= 0):
            raise ConfigError(f"clearance_m must be >= 0, got {self.clearance_m!r}", field="clearance_m")
        _check_positive("mu", self.mu)
        for joint, line in dict(self.motor_lines).items():
            if len(line) != 2 or not all(math.isfinite(x) and x > 0 for x in line):
                raise ConfigError(f"motor_lines[{joint!r}] must be (stall_torque_nm > 0, no_load_speed_rad_s > 0), got {line!r}", field="motor_lines")
        for link, dm in dict(self.link_mass_add_kg).items():
            if not math.isfinite(dm):
                raise ConfigError(f"link_mass_add_kg[{link!r}] must be finite", field="link_mass_add_kg")
        for joint, c in dict(self.joule_coefficients).items():
            if not (math.isfinite(c) and c > 0):
                raise ConfigError(f"joule_coefficients[{joint!r}] must be > 0", field="joule_coefficients")
        for name in ("motor_lines", "joule_coefficients", "link_mass_add_kg"):
            object.__setattr__(self, name, dict(getattr(self, name)))
        for name, bound in RANGES.items():
            if getattr(self, name) is not None:
                check_number(getattr(self, name), name, bound)

    @property
    def cost_weights(self) -> Mapping[Cost, float]:
        """The cost as {Cost: weight}."""
        return self.cost  # type: ignore[return-value]


MAX_NODES = 1000
"""Most collocation nodes of one step (the thesis uses 40; 1000 nodes of the 5-link model is ~30k NLP variables)."""

RANGES = {
    "speed_m_s": interval(gt=0.0, le=10.0, unit="m/s"),
    "power_w": interval(gt=0.0, le=1e5, unit="W"),
    "nodes": interval(ge=5, le=MAX_NODES, integer=True),
    "step_length_m": interval(ge=1e-3, le=5.0, unit="m"),
    "step_time_s": interval(ge=1e-2, le=10.0, unit="s"),
    "clearance_m": interval(ge=0.0, le=1.0, unit="m"),
    "mu": interval(gt=0.0, le=10.0),
}
"""Valid ranges of the GaitOptions numbers (checked after the positivity checks; docs/cli.md)."""


def _check_positive(name: str, value: float) -> None:
    if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise ConfigError(f"{name} must be a finite number > 0, got {value!r}", field=name)


def _enum(cls: type[enum.Enum], value, name: str):
    if isinstance(value, cls):
        return value
    try:
        return cls(value)
    except ValueError:
        raise ConfigError(f"unknown {name} {value!r}; choices: {', '.join(m.value for m in cls)}", field=name) from None


def _cost_weights(cost) -> Mapping[Cost, float]:
    items = cost.items() if isinstance(cost, Mapping) else [(cost, 1.0)]
    out: dict[Cost, float] = {}
    for key, weight in items:
        c = _enum(Cost, key, "cost")
        if not (math.isfinite(weight) and weight >= 0):
            raise ConfigError(f"cost weight of {c.value!r} must be >= 0, got {weight!r}", field="cost")
        out[c] = float(weight)
    if not out or not any(out.values()):
        raise ConfigError("cost needs at least one term with a positive weight", field="cost")
    return out
