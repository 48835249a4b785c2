"""Walking parameters (thesis sec. 5.4.2, Fig. 5.13) and their validation."""

from __future__ import annotations

from dataclasses import dataclass

from bipedlab.exceptions import ConfigError, is_finite_number

MAX_STEPS = 1000  # steps of one walk (bounded work: 1000 LIPM steps are about 50 min of simulated time)

MAX_STEP_M = 0.20  # longest step theta's legs reach at the walking CoM height (IK-checked, see docs/walking.md)


@dataclass(frozen=True, kw_only=True)
class WalkParams:
    """Parameters of the LIPM walking pattern.

    Attributes:
        n_steps: number of steps (each lands ``d_step`` ahead of the other foot).
        d_step: sagittal distance between consecutive footprints [m].
        d_feet: lateral distance between the foot lines a and d [m].
        d_double: width of the double-support region between lines b and c [m].
        k: lift-off lateral velocity as a fraction of the critical one (5.17), in ]0, 1[.
        absorption_s: absorption phase after each touch-down [s] (thesis: 3 s).
        com_height: constant CoM height of the pendulum [m].
        step_height: swing-foot clearance [m].
        stand_s: standing before the first and after the last step [s].
        zmp_gain: gain on the ZMP error in the landing correction (5.22) (thesis: 1).
        zmp_correction_max: clip of the landing correction [m].
        swing_lift: fraction of the swing at each end in which the foot moves only vertically.
    """

    n_steps: int = 12
    d_step: float = 0.12
    d_feet: float = 0.10
    d_double: float = 0.06
    k: float = 0.85
    absorption_s: float = 0.3
    com_height: float = 0.86
    step_height: float = 0.04
    stand_s: float = 0.5
    zmp_gain: float = 1.0
    zmp_correction_max: float = 0.04
    swing_lift: float = 0.05

    def __post_init__(self) -> None:
        for name in ("d_step", "d_feet", "d_double", "k", "absorption_s", "com_height", "step_height", "stand_s", "zmp_gain", "zmp_correction_max", "swing_lift"):
            value = getattr(self, name)
            if not is_finite_number(value):
                raise ConfigError(f"`{name}` must be a finite number, got {value!r}", field=name)
        if not 1 <= self.n_steps <= MAX_STEPS:
            raise ConfigError(f"`steps` must be in [1, {MAX_STEPS}], got {self.n_steps}", field="steps")
        if not 0.0 < self.k < 1.0:
            raise ConfigError(f"`k` must be in the open range (0, 1), got {self.k}", field="k")
        if not self.d_double > 0.0:
            raise ConfigError(f"`d_double` must be in the range (0, d_feet) = (0, {self.d_feet}) m, got {self.d_double}", field="d_double")
        if not 0.06 <= self.d_feet <= 0.16:
            raise ConfigError(f"`d_feet` must be in the range [0.06, 0.16] m (theta's hips), got {self.d_feet}", field="d_feet")
        if not self.d_double < self.d_feet:
            raise ConfigError(f"`d_double` must be in the range (0, d_feet) = (0, {self.d_feet}) m, got {self.d_double}", field="d_double")
        if not 0.0 <= self.d_step <= MAX_STEP_M:
            raise ConfigError(f"`d_step` must be in the range [0, {MAX_STEP_M}] m (leg reach), got {self.d_step}", field="d_step")
        if self.absorption_s < 0.0:
            raise ConfigError(f"`absorption_s` must be >= 0 s, got {self.absorption_s}", field="absorption_s")
        if not 0.70 <= self.com_height <= 0.90:
            raise ConfigError(f"`com_height` must be in the range [0.70, 0.90] m, got {self.com_height}", field="com_height")
        if not 0.0 < self.step_height <= 0.12:
            raise ConfigError(f"`step_height` must be in the range (0, 0.12] m, got {self.step_height}", field="step_height")
        if not 0.0 <= self.swing_lift < 0.5:
            raise ConfigError(f"`swing_lift` must be in the range [0, 0.5), got {self.swing_lift}", field="swing_lift")
        if self.stand_s < 0.0 or self.zmp_correction_max < 0.0:
            raise ConfigError("`stand_s` and `zmp_correction_max` must be >= 0", field="stand_s")
        if self.zmp_gain < 0.0:
            raise ConfigError(f"`zmp_gain` must be >= 0, got {self.zmp_gain}", field="zmp_gain")
