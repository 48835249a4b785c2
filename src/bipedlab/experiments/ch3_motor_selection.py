"""ch3-motor-selection: thesis sec. 3.4, Fig. 3.4/3.5 -- drives for Models 1-4 at 30/42/48 V.

For each model of Table 3.2 (12/18 kg at 0.417/0.555 m/s, P_W as in the thesis)
the step is optimized (:mod:`bipedlab.gait`), its required workspace extracted
(impact spikes excluded, left/right merged) and the bundled catalog searched
for the lightest drive, once per supply voltage. The thesis's claims checked:
Model 2's workspace is covered by its motors, Model 4's "not nearly as well",
and the 18 kg robot can still walk at 0.417 m/s (Model 3). Fig. 3.4 / 3.5:
the knee requirement of Models 2 and 4 seen by one motor through three gear
ratios, with that motor's lines at each supply voltage (the same motor in both
figures, the one chosen for Model 2). One selection pass, no co-design loop
(that is ``bipedlab design``).
"""

from __future__ import annotations

from bipedlab.exceptions import ConfigError

from dataclasses import dataclass
from pathlib import Path

from bipedlab.actuators.catalog import load_catalog
from bipedlab.actuators.codesign import CodesignParams, requirements_of
from bipedlab.actuators.optimized_gait import OptimizedGait
from bipedlab.actuators.plots import plot_motor_lines
from bipedlab.actuators.selection import Selection, SelectionMode, SelectionParams, select_drives
from bipedlab.exceptions import InfeasibleProblem
from bipedlab.experiments.base import Experiment, ExperimentResult
from bipedlab.experiments.ch3_models import RUNS

MODELS = RUNS[:4]  # label, robot, speed [m/s], P_W [W]: the four models of Table 3.2 and sec. 3.3


@dataclass(frozen=True)
class MotorSelectionConfig:
    """Config of ch3-motor-selection.

    Attributes:
        nodes: collocation nodes of each gait.
        voltages_v: supply voltages compared [V] (the thesis: 30, 42, 48).
        margin: required headroom of the selection (0.1 = 10 %).
        same_drive: one drive type for all joints (the thesis's choice).
    """

    nodes: int = 30
    voltages_v: tuple[float, ...] = (30.0, 42.0, 48.0)
    margin: float = 0.1
    same_drive: bool = True

    def __post_init__(self) -> None:
        if not self.voltages_v:
            raise ConfigError("voltages_v must list at least one supply voltage [V]", field="voltages_v")


def _select(reqs, catalog, cfg: MotorSelectionConfig, voltage_v: float) -> Selection:
    mode = SelectionMode.SAME_DRIVE if cfg.same_drive else SelectionMode.PER_JOINT
    return select_drives(reqs, catalog, SelectionParams(voltages_v=(voltage_v,), margin=cfg.margin, mode=mode))


def _record(metrics: dict, key: str, sel: Selection) -> None:
    best = {k: sel.chosen.get(k) or ranked[0] for k, ranked in sel.ranking.items()}  # chosen, else closest
    metrics[f"{key}_feasible"] = bool(sel.feasible)
    metrics[f"{key}_drive_mass_kg"] = float(sel.drive_mass_kg) if sel.feasible else None
    metrics[f"{key}_min_margin"] = float(sel.min_margin)
    metrics[f"{key}_feasible_candidates"] = min(sum(r.feasible for r in v) for v in sel.ranking.values())
    metrics[f"{key}_drive"] = "; ".join(f"{k}: {r.drive.label}" for k, r in best.items())
    if not sel.feasible:
        metrics[f"{key}_binding"] = "; ".join(f"{k}: {r.reason}" for k, r in best.items())


def run(config: MotorSelectionConfig, out_dir: Path) -> ExperimentResult:
    catalog = load_catalog()
    params = CodesignParams()
    metrics: dict = {"catalog_motors": len(catalog.motors), "catalog_gears": len(catalog.gears)}
    reqs_of: dict[str, tuple] = {}
    selections: dict[tuple[str, float], Selection] = {}
    for label, robot, speed, power in MODELS:
        try:
            traj, _ = OptimizedGait(robot=robot, speed_m_s=speed, power_w=power, nodes=config.nodes).trajectory()
        except InfeasibleProblem as exc:
            metrics[f"{label}_gait_feasible"] = False
            metrics[f"{label}_gait_status"] = exc.status
            continue
        metrics[f"{label}_gait_feasible"] = True
        reqs_of[label] = requirements_of(traj, params)
        for v in config.voltages_v:
            sel = selections[label, v] = _select(reqs_of[label], catalog, config, v)
            _record(metrics, f"{label}_{v:g}v", sel)
        metrics[f"{label}_feasible_voltages"] = [v for v in config.voltages_v if selections[label, v].feasible]
    files, figure_note = _figures(reqs_of, selections, catalog, config, out_dir)
    comparison, notes = _compare(metrics, config)
    return ExperimentResult(metrics=metrics, files=files, comparison=comparison, notes=f"{notes} {figure_note}".strip())


def _windings(motors, chosen, voltages_v) -> dict[float, object] | None:
    """{voltage: winding rated at it} of one motor frame (same mass, stall torque, no-load
    speed), the chosen motor's frame if it has all the windings, else the lightest such frame."""
    def frame(m):
        return (m.mass_kg, round(m.stall_torque_nm, 6), round(m.no_load_speed_rad_s, 3))

    groups: dict[tuple, dict[float, object]] = {}
    for m in motors:
        groups.setdefault(frame(m), {})[m.nominal_voltage_v] = m
    full = {k: g for k, g in groups.items() if all(v in g for v in voltages_v)}
    if not full:
        return None
    key = frame(chosen) if frame(chosen) in full else min(full, key=lambda k: k[0])
    return {v: full[key][v] for v in voltages_v}


def _figures(reqs_of: dict, selections: dict, catalog, cfg: MotorSelectionConfig, out: Path) -> tuple[list[Path], str]:
    """Fig. 3.4 (Model 2) and 3.5 (Model 4): one motor frame in windings rated at each
    supply voltage, the knee requirement through three gear ratios (the same drives in both)."""
    if "model2" not in reqs_of:
        return [], ""
    sel = next((selections["model2", v] for v in cfg.voltages_v if selections["model2", v].feasible), selections["model2", cfg.voltages_v[0]])
    chosen = next(iter(sel.chosen.values()), None) or next(iter(sel.ranking.values()))[0]
    motor = _windings(catalog.motors, chosen.drive.motor, cfg.voltages_v) or chosen.drive.motor
    others = sorted({g for g in catalog.gears if g != chosen.drive.gear and g.ratio >= 10}, key=lambda g: abs(g.ratio - chosen.drive.gear.ratio))[:2]
    gears = sorted([chosen.drive.gear, *others], key=lambda g: g.ratio)
    params = SelectionParams(voltages_v=cfg.voltages_v, margin=cfg.margin)
    files = []
    for label, fig in (("model2", "fig3_4"), ("model4", "fig3_5")):
        if label in reqs_of:
            knee = next(r for r in reqs_of[label] if "knee" in r.joint)
            files.append(plot_motor_lines(knee, motor, gears, params, out / f"{fig}_{label}_motor_lines.png"))
    if isinstance(motor, dict):
        names = ", ".join(m.name for m in motor.values())
        note = (f"Fig. 3.4/3.5 draw one motor frame in windings rated at each supply ({names}; the frame of the motor chosen for "
                f"Model 2, {chosen.drive.motor.name}, if it has all of them) with the gears {', '.join(g.name for g in gears)}. "
                "A winding run at its rated voltage has the frame's stall torque and no-load speed (the catalog derives windings at "
                "constant motor constant), so the three lines coincide and only the peak-current torque differs: here the supply "
                "voltage decides which current limit binds, not the line, unlike the thesis's figures, whose motors differ in more than the winding.")
    else:
        note = f"Fig. 3.4/3.5 draw {motor.name} at every supply (no frame in the catalog has windings at all of {list(cfg.voltages_v)} V)."
    return files, note


def _compare(m: dict, cfg: MotorSelectionConfig) -> tuple[list[dict], str]:
    def any_feasible(label: str) -> bool:
        return bool(m.get(f"{label}_feasible_voltages"))

    def candidates(label: str) -> int:
        return max((m.get(f"{label}_{v:g}v_feasible_candidates", 0) for v in cfg.voltages_v), default=0)

    def lightest(label: str) -> float | None:
        masses = [m.get(f"{label}_{v:g}v_drive_mass_kg") for v in cfg.voltages_v]
        masses = [x for x in masses if x is not None]
        return min(masses) if masses else None

    rows = [
        {"quantity": "Model 2 (12 kg, 0.555 m/s): a catalog drive covers the workspace", "thesis": "yes (Fig. 3.4)",
         "measured": f"at {m.get('model2_feasible_voltages')} V" if any_feasible("model2") else "no", "agrees": any_feasible("model2")},
        {"quantity": "Model 3 (18 kg, 0.417 m/s) still achievable", "thesis": "yes",
         "measured": f"at {m.get('model3_feasible_voltages')} V" if any_feasible("model3") else "no", "agrees": any_feasible("model3")},
        {"quantity": "Model 4 covered less well than Model 2 (feasible candidates, best voltage)", "thesis": "yes (Fig. 3.5)",
         "measured": f"{candidates('model4')} vs {candidates('model2')}", "agrees": candidates("model4") < candidates("model2")},
    ]
    l2, l4 = lightest("model2"), lightest("model4")
    notes = [
        f"Selection over the bundled catalog ({m['catalog_motors']} motors, {m['catalog_gears']} gearheads; several windings are derived, "
        "see docs/actuators.md), one drive type for all joints" if cfg.same_drive else "per-joint selection",
        f"Lightest drive set: Model 2 {l2 if l2 is None else round(l2, 3)} kg, Model 4 {l4 if l4 is None else round(l4, 3)} kg "
        "(all four joints). The thesis's own motors and gears are not known, so its figures are compared by trend only.",
    ]
    if any_feasible("model4"):
        notes.append("Model 4 (18 kg at 0.555 m/s, P_W = 40 W) finds a feasible drive here; the thesis says the heavier robot "
                     "'will not be able to be driven nearly as fast' -- with this catalog it can, at the price of heavier drives.")
    return rows, " ".join(notes)


EXPERIMENT = Experiment(
    name="ch3-motor-selection",
    summary="Thesis sec. 3.4 / Fig. 3.4-3.5: lightest catalog drives for Models 1-4 at 30/42/48 V supply",
    config_type=MotorSelectionConfig,
    run=run,
    fast_overrides={"nodes": 12},
)
