"""A quasi-static "one step" joint trajectory for a 6-DoF-leg humanoid (thesis Fig. A.7).

Phases (minimum-jerk blends between poses): stand; shift the pelvis over the
support foot (hip and ankle roll of both legs, soles kept flat); lift the
swing foot (knee flexion, hip and ankle pitch sharing it so the sole stays
level); put it down again a little forward; shift back; stand. Made by hand,
not optimized: it is statically balanced by construction (CoM over the support
sole) but not dynamically optimal.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Callable

from bipedlab.blends import min_jerk
from bipedlab.exceptions import ConfigError
from bipedlab.models.spec import RobotSpec


class Leg(enum.Enum):
    LEFT = "left"
    RIGHT = "right"

    @property
    def other(self) -> "Leg":
        return Leg.RIGHT if self is Leg.LEFT else Leg.LEFT


@dataclass(frozen=True, kw_only=True)
class OneStepParams:
    """Attributes:
    support: the leg that carries the weight (a :class:`Leg` or its value).
    roll_rad: hip/ankle roll of the weight shift [rad].
    lift_knee_rad: extra knee flexion of the swing leg [rad].
    forward_rad: hip pitch that places the swing foot forward [rad].
    stand_s, shift_s, lift_s: phase durations [s].
    """

    support: Leg = Leg.LEFT
    roll_rad: float = 0.15
    lift_knee_rad: float = 0.4
    forward_rad: float = 0.04
    stand_s: float = 0.4
    shift_s: float = 1.0
    lift_s: float = 0.6

    def __post_init__(self) -> None:
        object.__setattr__(self, "support", parse_leg(self.support))
        if min(self.stand_s, self.shift_s, self.lift_s) <= 0:
            raise ConfigError("phase durations must be > 0", field="shift_s")

    @property
    def duration_s(self) -> float:
        return 2 * self.stand_s + 2 * self.shift_s + 2 * self.lift_s


def parse_leg(value: "Leg | str") -> Leg:
    """A :class:`Leg` from itself or its value.

    Raises:
        ConfigError: neither "left" nor "right".
    """
    try:
        return value if isinstance(value, Leg) else Leg(value)
    except ValueError:
        raise ConfigError(f"support must be 'left' or 'right', got {value!r}", field="support") from None


def require_six_joint_legs(spec: RobotSpec) -> None:
    """Raise :class:`ConfigError` unless ``spec.legs`` has a left and a right leg of 6 joints each."""
    if set(spec.legs) != {"left", "right"} or any(len(v) != 6 for v in spec.legs.values()):
        raise ConfigError(f"robot {spec.name!r} needs 6-joint left/right legs in spec.legs", field="legs")


def one_step_reference(spec: RobotSpec, params: OneStepParams) -> Callable[[float], dict[str, float]]:
    """``ref(t) -> {joint: angle [rad]}`` for every moving joint of ``spec``.

    Raises:
        ConfigError: the robot has no two 6-joint legs in ``spec.legs``.
    """
    require_six_joint_legs(spec)
    legs = spec.legs
    nominal = spec.nominal_q()
    sup, swg = legs[params.support.value], legs[params.support.other.value]
    sign = -1.0 if params.support is Leg.LEFT else 1.0  # hip roll < 0 moves the pelvis to +y
    shift = {}
    for leg in (sup, swg):
        shift[leg[1]] = sign * params.roll_rad  # hip roll
        shift[leg[5]] = -sign * params.roll_rad  # ankle roll keeps the sole flat
    lift = {swg[3]: params.lift_knee_rad, swg[2]: -params.lift_knee_rad / 2, swg[4]: -params.lift_knee_rad / 2}
    place = {swg[2]: -params.forward_rad, swg[4]: params.forward_rad}
    p = params
    t1 = p.stand_s
    t2 = t1 + p.shift_s
    t3 = t2 + p.lift_s
    t4 = t3 + p.lift_s

    def ref(t: float) -> dict[str, float]:
        s_shift = min_jerk((t - t1) / p.shift_s) - min_jerk((t - t4) / p.shift_s)
        up = (t - t2) / (p.lift_s / 2)
        s_lift = min_jerk(up) - min_jerk(up - 1.0)
        s_place = min_jerk((t - t2) / p.lift_s)
        out = dict(nominal)
        for group, s in ((shift, s_shift), (lift, s_lift), (place, s_place)):
            for j, dq in group.items():
                out[j] += s * dq
        return out

    ref.duration_s = p.duration_s  # type: ignore[attr-defined]
    return ref
