"""Choosing the lightest feasible drive train (thesis sec. 3.4).

Every motor x gearbox x supply voltage is checked against every joint's
requirement (:func:`bipedlab.actuators.drive.check_drive`). The robot has one
battery, so one supply voltage serves all joints: for each voltage the lightest
feasible drive is taken per joint (``SelectionMode.PER_JOINT``) or the lightest
drive feasible for all joints (``SelectionMode.SAME_DRIVE``, the thesis's choice:
identical motors for maintenance), and the voltage with the lightest total wins
(ties: larger minimum margin, then lower voltage).

Across technologies (issue 17): ``technology`` restricts the motors (brushed ``dc``
with the H-bridge, ``bldc`` with a FOC driver, ``all``); every motor is paired with
every free gearbox (planetary, strain-wave, cycloidal) and the complete modules of the
catalog come as fixed pairs. ``objective`` says what "best" means: ``mass`` (the
thesis), ``losses`` (mean Joule loss of all drives) or ``cost`` (sum of ``price_eur``;
entries without a price cannot be chosen under it).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from bipedlab.actuators.catalog import Catalog
from bipedlab.actuators.drive import Drive, DriveCheck, Electronics, check_drive
from bipedlab.actuators.requirements import JointRequirement
from bipedlab.actuators.thermal import ThermalParams
from bipedlab.exceptions import ConfigError


class SelectionMode(enum.Enum):
    PER_JOINT = "per-joint"
    SAME_DRIVE = "same-drive"


class Technology(enum.Enum):
    """Which motors take part."""

    DC = "dc"
    BLDC = "bldc"
    ALL = "all"


class Objective(enum.Enum):
    """What the lightest/best set minimises."""

    MASS = "mass"
    LOSSES = "losses"
    COST = "cost"


@dataclass(frozen=True, kw_only=True)
class SelectionParams:
    """Options of the selection.

    Attributes:
        voltages_v: supply voltages to compare [V], non-empty, each > 0.
        margin: required headroom (fraction): 0.1 = the requirement may grow 10 %.
        mode: per joint or the same drive for all joints.
        peak_current_a: H-bridge peak current [A].
        continuous_current_a: H-bridge continuous current [A].
        max_overvoltage: a motor runs at most at this factor times its rated voltage.
        technology: which motors take part (dc: the thesis's catalog).
        objective: mass, losses or cost.
        foc_peak_current_a: FOC driver peak phase current for BLDC motors [A] (a module's
            own driver limit, its ``peak_current_a``, applies when lower).
        foc_continuous_current_a: FOC driver continuous current [A].
        thermal: ambient temperature and gait cycles of the winding-temperature check.
    """

    voltages_v: tuple[float, ...] = (30.0, 42.0, 48.0)
    margin: float = 0.1
    mode: SelectionMode = SelectionMode.PER_JOINT
    peak_current_a: float = 4.0
    continuous_current_a: float = 3.0
    max_overvoltage: float = 1.0
    technology: Technology = Technology.DC
    objective: Objective = Objective.MASS
    foc_peak_current_a: float = 40.0
    foc_continuous_current_a: float = 20.0
    thermal: ThermalParams = ThermalParams()

    def __post_init__(self) -> None:
        if not self.voltages_v or any(not (np.isfinite(v) and v > 0) for v in self.voltages_v):
            raise ConfigError(f"voltages_v must be a non-empty list of positive voltages, got {self.voltages_v!r}", field="voltages_v")
        if not (np.isfinite(self.margin) and 0 <= self.margin < 10):
            raise ConfigError(f"margin must be in [0, 10), got {self.margin!r}", field="margin")
        if not isinstance(self.mode, SelectionMode):
            raise ConfigError(f"mode must be one of {[m.value for m in SelectionMode]}, got {self.mode!r}", field="mode")
        for name, enum_type in (("technology", Technology), ("objective", Objective)):
            if not isinstance(getattr(self, name), enum_type):
                raise ConfigError(f"{name} must be one of {[m.value for m in enum_type]}, got {getattr(self, name)!r}", field=name)
        self.electronics(self.voltages_v[0])  # validates the current limits
        self.electronics(self.voltages_v[0], "bldc")

    def electronics(self, voltage_v: float, technology: str = "dc") -> Electronics:
        """The driver of a motor of ``technology``: the H-bridge (dc) or the FOC driver (bldc)."""
        peak, cont = (self.foc_peak_current_a, self.foc_continuous_current_a) if technology == "bldc" else (self.peak_current_a, self.continuous_current_a)
        return Electronics(supply_voltage_v=float(voltage_v), peak_current_a=peak, continuous_current_a=cont,
                           max_overvoltage=self.max_overvoltage, thermal=self.thermal)


@dataclass(frozen=True)
class Ranked:
    """One candidate drive against one joint (or all joints, same-drive mode).

    Attributes:
        drive: the candidate.
        checks: one check per joint it was tested on.
        margin: smallest margin over those joints.
        feasible: margin >= the required margin.
    """

    drive: Drive
    checks: tuple[DriveCheck, ...]
    margin: float
    feasible: bool

    @property
    def reason(self) -> str:
        """The binding limit in words (the tightest joint)."""
        return min(self.checks, key=lambda c: c.margin).reason


@dataclass(frozen=True)
class Selection:
    """The outcome.

    Attributes:
        mode: how it was chosen.
        feasible: every joint has a feasible drive.
        voltage_v: the chosen supply voltage [V] (the best one if infeasible).
        chosen: joint -> the chosen candidate (None when none is feasible).
        ranking: joint (or ``"all"`` in same-drive mode) -> every candidate at every
            voltage, feasible ones lightest first, then the others by margin.
        drive_mass_kg: total mass of all drives of the robot [kg] (a merged requirement
            counts its joints, e.g. 2 knees); nan if infeasible.
        min_margin: smallest margin over the chosen drives (best candidates if infeasible).
    """

    mode: SelectionMode
    feasible: bool
    voltage_v: float
    chosen: dict[str, Ranked | None]
    ranking: dict[str, tuple[Ranked, ...]]
    drive_mass_kg: float
    min_margin: float

    def candidates(self, joint: str) -> tuple[Ranked, ...]:
        """The ranking that applies to ``joint``: its own, or the shared one (``"all"``) in same-drive mode."""
        return self.ranking.get(joint) or self.ranking.get("all", ())

    def best(self, joint: str) -> Ranked:
        """The chosen candidate of ``joint``, else the closest one of its ranking."""
        return self.chosen.get(joint) or self.candidates(joint)[0]


def objective_value(r: Ranked, objective: Objective) -> float:
    """The candidate's figure under ``objective``: mass [kg], mean Joule loss over its joints [W], or price [EUR] (inf if unpriced)."""
    if objective is Objective.MASS:
        return r.drive.mass_kg
    if objective is Objective.LOSSES:
        return float(max(c.joule_loss_w for c in r.checks))
    price = r.drive.motor.price_eur + r.drive.gear.price_eur
    built_in = r.drive.gear.mass_kg < 1e-6  # a module's gear: priced with its motor
    return price if r.drive.motor.price_eur > 0 and (r.drive.gear.price_eur > 0 or built_in) else float("inf")


def _rank(items: list[Ranked], objective: Objective = Objective.MASS) -> tuple[Ranked, ...]:
    return tuple(sorted(items, key=lambda r: (not r.feasible, objective_value(r, objective) if r.feasible else -r.margin, -r.margin)))


def _candidates(catalog: Catalog, params: SelectionParams) -> list[Drive]:
    want = {Technology.DC: ("dc",), Technology.BLDC: ("bldc",), Technology.ALL: ("dc", "bldc")}[params.technology]
    pairs = [(m, g) for m in catalog.motors if m.technology in want for g in catalog.gears]
    pairs += [(m, g) for m, g in catalog.modules if m.technology in want]
    return [Drive(m, g, params.electronics(v, m.technology)) for v in params.voltages_v for m, g in pairs]


def _pick(reqs: Sequence[JointRequirement], groups: dict[str, list[Ranked]], params: SelectionParams):
    best = None
    for v in params.voltages_v:
        chosen = {}
        for key, items in groups.items():
            ok = [r for r in items if r.feasible and r.drive.electronics.supply_voltage_v == v and np.isfinite(objective_value(r, params.objective))]
            chosen[key] = min(ok, key=lambda r: (objective_value(r, params.objective), r.drive.mass_kg, -r.margin)) if ok else None
        if any(c is None for c in chosen.values()):
            continue
        counts = {r.joint: r.count for r in reqs}
        total = sum(counts.values())
        mass = sum(c.drive.mass_kg * (total if key == "all" else counts[key]) for key, c in chosen.items())
        value = sum(objective_value(c, params.objective) * (total if key == "all" else counts[key]) for key, c in chosen.items())
        score = (value, mass, -min(c.margin for c in chosen.values()), v)
        if best is None or score < best[0]:
            best = (score, v, chosen)
    return best


def select_drives(reqs: Sequence[JointRequirement], catalog: Catalog, params: SelectionParams = SelectionParams()) -> Selection:
    """Rank every catalog combination and choose the lightest feasible drives.

    Args:
        reqs: one requirement per joint (:func:`~bipedlab.actuators.requirements.joint_requirements`).
        catalog: motors and gears.
        params: voltages, margin, mode, electronics.

    Returns:
        The selection; ``feasible`` False when some joint has no feasible drive (the
        ranking then leads with the closest candidates and the limit each breaks).
    """
    if not reqs:
        raise ConfigError("no joint requirements given", field="requirements")
    groups: dict[str, list[Ranked]] = {}
    same = params.mode is SelectionMode.SAME_DRIVE
    for drive in _candidates(catalog, params):
        checks = [check_drive(drive, r, margin=params.margin) for r in reqs]
        per = [checks] if same else [[c] for c in checks]
        for key, cs in zip(["all"] if same else [r.joint for r in reqs], per):
            margin = min(c.margin for c in cs)
            groups.setdefault(key, []).append(Ranked(drive, tuple(cs), margin, margin >= params.margin - 1e-12))
    if not groups:
        raise ConfigError(f"no {params.technology.value} motor in the catalog", field="technology")
    ranking = {k: _rank(v, params.objective) for k, v in groups.items()}
    best = _pick(reqs, groups, params)
    joints = [r.joint for r in reqs]
    if best is None:
        top = {k: v[0] for k, v in ranking.items()}
        v_best = top[next(iter(top))].drive.electronics.supply_voltage_v
        return Selection(params.mode, False, v_best, {j: None for j in joints}, ranking, float("nan"), min(r.margin for r in top.values()))
    (_, mass, neg_margin, _), v, chosen = best
    per_joint = {j: chosen["all"] for j in joints} if same else chosen
    return Selection(params.mode, True, v, per_joint, ranking, float(mass), float(-neg_margin))
