"""The sweep grid: ranges, the swept options and the points."""

from __future__ import annotations

import enum
import json
import math
from dataclasses import asdict, dataclass

from bipedlab.bounds import check_number, interval
from bipedlab.exceptions import ConfigError


class Evaluator(enum.Enum):
    """How a point's gait is obtained.

    ``GAIT``: the optimal-control gait of :mod:`bipedlab.gait` (slow, the real thing).
    ``ANALYTIC``: the closed-form step of :mod:`bipedlab.actuators.analytic_gait`
    (milliseconds; for quick surveys, tests and benchmarks).
    """

    GAIT = "gait"
    ANALYTIC = "analytic"


MAX_POINTS = 10_000
"""Default bound on the grid points of one sweep (``--max-points`` lifts it)."""


def parse_range(text: str, field: str, *, max_points: int = MAX_POINTS) -> tuple[float, ...]:
    """``"10:20:2"`` -> 10, 12, ..., 20 (both ends included); ``"0.5"`` -> (0.5,); ``"30,42"`` -> a list.

    Raises:
        ConfigError: malformed text, step <= 0 or stop < start, or more than ``max_points``
            values (names ``field``; checked before the values are made).
    """
    if "," in text or ":" not in text:
        return parse_list(text, field)
    parts = text.split(":")
    try:
        start, stop, step = (float(p) for p in parts) if len(parts) == 3 else (float("nan"),) * 3
    except ValueError:
        start = stop = step = float("nan")
    if not all(math.isfinite(x) for x in (start, stop, step)) or step <= 0 or stop < start:
        raise ConfigError(f"--{field}: expected START:STOP:STEP with STEP > 0 and STOP >= START, got {text!r}", field=field)
    span = (stop - start) / step
    if not math.isfinite(span) or span + 1 > max_points:
        raise ConfigError(f"--{field}: {text!r} makes {span + 1:.3g} values, more than {max_points} (--max-points lifts the bound)", field=field)
    n = int(math.floor(span + 1e-9)) + 1
    return tuple(round(start + k * step, 10) for k in range(n))


def parse_list(text: str, field: str) -> tuple[float, ...]:
    """``"30,42,48"`` -> (30.0, 42.0, 48.0); every value finite and > 0."""
    try:
        values = tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise ConfigError(f"--{field}: expected numbers, got {text!r}", field=field) from None
    if not values or not all(math.isfinite(v) and v > 0 for v in values):
        raise ConfigError(f"--{field}: expected positive numbers, got {text!r}", field=field)
    return values


SPEC_RANGES = {
    "power_w": interval(gt=0.0, le=1e5, unit="W"),
    "nodes": interval(ge=5, le=1000, integer=True),
    "margin": interval(ge=0.0, le=10.0),
    "max_iterations": interval(ge=1, le=100, integer=True),
}
"""Valid ranges of the fixed options of a sweep (docs/cli.md)."""


@dataclass(frozen=True, order=True)
class SweepPoint:
    """One point: total robot mass before drives [kg], speed [m/s], supply voltage [V]."""

    mass_kg: float
    speed_m_s: float
    voltage_v: float

    @property
    def key(self) -> tuple[float, float, float]:
        return (self.mass_kg, self.speed_m_s, self.voltage_v)


@dataclass(frozen=True, kw_only=True)
class SweepSpec:
    """What is swept and with which fixed options (stored with the results).

    Attributes:
        masses_kg, speeds_m_s, voltages_v: the grid axes (each non-empty, > 0).
        evaluator: how the gait is obtained.
        robot: built-in planar biped (GAIT evaluator).
        power_w: per-joint power bound P_W [W].
        nodes: collocation nodes (GAIT).
        margin: required selection headroom (fraction).
        same_drive: one drive type for all joints.
        max_iterations: co-design iterations per point.
        catalog_files: extra catalog CSV paths.
    """

    masses_kg: tuple[float, ...]
    speeds_m_s: tuple[float, ...]
    voltages_v: tuple[float, ...] = (30.0, 42.0, 48.0)
    evaluator: Evaluator = Evaluator.GAIT
    robot: str = "planar5-12kg"
    power_w: float = 20.0
    nodes: int = 30
    margin: float = 0.1
    same_drive: bool = False
    max_iterations: int = 4
    catalog_files: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for name in ("masses_kg", "speeds_m_s", "voltages_v"):
            values = tuple(float(v) for v in getattr(self, name))
            if not values or not all(math.isfinite(v) and v > 0 for v in values):
                raise ConfigError(f"sweep {name} must be non-empty positive numbers, got {values!r}", field=name)
            object.__setattr__(self, name, values)
        if not isinstance(self.evaluator, Evaluator):
            raise ConfigError(f"evaluator must be one of {[e.value for e in Evaluator]}", field="evaluator")
        if not (isinstance(self.max_iterations, int) and self.max_iterations >= 1):
            raise ConfigError("max_iterations must be an integer >= 1", field="max_iterations")
        for name, bound in SPEC_RANGES.items():
            check_number(getattr(self, name), name, bound)

    def points(self) -> list[SweepPoint]:
        """Every grid point, masses outermost."""
        return [SweepPoint(m, s, v) for m in self.masses_kg for s in self.speeds_m_s for v in self.voltages_v]

    def to_json(self) -> str:
        d = asdict(self)
        d["evaluator"] = self.evaluator.value
        return json.dumps(d, sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> "SweepSpec":
        d = json.loads(text)
        d["evaluator"] = Evaluator(d["evaluator"])
        for k in ("masses_kg", "speeds_m_s", "voltages_v", "catalog_files"):
            d[k] = tuple(d[k])
        return cls(**d)
