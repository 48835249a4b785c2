"""Writing a design run: ``selection.md``, ``selection.csv``, figures and the metrics dict."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

from bipedlab.actuators.codesign import CodesignResult
from bipedlab.actuators.drive import RPM_PER_RAD_S
from bipedlab.actuators.plots import plot_motor_lines, plot_required_workspaces, plot_selection
from bipedlab.actuators.selection import Ranked, Selection, SelectionParams
from bipedlab.outputs import file_stem


def selected_dict(sel: Selection) -> dict[str, Any]:
    """Per joint: motor, gear, ratio, supply ``voltage_v``, ``bus_voltage_v`` (the voltage the drive was sized at,
    :func:`~bipedlab.actuators.drive.applied_voltage_v`: a walk on the design runs it there), driver peak current,
    mass, margin (None where infeasible)."""
    out: dict[str, Any] = {}
    for joint, c in sel.chosen.items():
        out[joint] = None if c is None else {
            "motor": c.drive.motor.name, "gear": c.drive.gear.name, "ratio": c.drive.gear.ratio,
            "voltage_v": c.drive.electronics.supply_voltage_v, "bus_voltage_v": c.drive.applied_voltage_v, "peak_current_a": c.drive.electronics.peak_current_a, "mass_kg": c.drive.mass_kg,
            "margin": c.margin,
        }
    return out


def closest(sel: Selection, n: int = 3) -> dict[str, list[str]]:
    """The ``n`` best candidates of each joint without a feasible drive (all joints if every one
    has some, just not at a common voltage), with the limit each breaks."""
    failing = {k: v for k, v in sel.ranking.items() if not v[0].feasible} or sel.ranking
    return {k: [f"{r.drive.label}: margin {r.margin:+.2f}; {r.reason}" for r in v[:n]] for k, v in failing.items()}


def design_metrics(result: CodesignResult, elapsed_s: float) -> dict[str, Any]:
    """The ``metrics.json`` keys of a design run."""
    sel = result.final.selection
    return {
        "feasible": bool(sel.feasible),
        "selected": selected_dict(sel),
        "selection_mode": sel.mode.value,
        "voltage_v": sel.voltage_v,
        "drive_mass_kg": sel.drive_mass_kg,
        "min_margin": sel.min_margin,
        "codesign_iterations": len(result.iterations),
        "codesign_converged": result.converged,
        "codesign_status": result.status.value,
        "codesign_message": result.message,
        "codesign_drive_mass_kg": [it.selection.drive_mass_kg for it in result.iterations],
        "elapsed_s": elapsed_s,
        "closest": {} if sel.feasible else closest(sel),
    }


def _row(key: str, rank: int, r: Ranked) -> list[Any]:
    d = r.drive
    return [key, rank, d.motor.name, d.gear.name, d.gear.ratio, d.electronics.supply_voltage_v, d.applied_voltage_v, round(d.mass_kg, 4),
            round(r.margin, 4), r.feasible, r.reason]


def write_selection_csv(sel: Selection, path: str | Path) -> Path:
    """Every candidate of every joint, ranked, with its binding limit; ``voltage_v`` the supply, ``bus_voltage_v`` the
    voltage the motor is driven at (sized at, and run at in a walk on the design)."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["joint", "rank", "motor", "gear", "ratio", "voltage_v", "bus_voltage_v", "mass_kg", "margin", "feasible", "reason"])
        for key, items in sel.ranking.items():
            for k, r in enumerate(items, 1):
                w.writerow(_row(key, k, r))
    return Path(path)


def write_selection_md(result: CodesignResult, path: str | Path, *, top: int = 8) -> Path:
    """The human-readable report: chosen drives, iterations, top of each ranking."""
    sel = result.final.selection
    lines = [f"# Drive selection ({sel.mode.value})", ""]
    lines.append(f"feasible: **{sel.feasible}**, supply {sel.voltage_v:g} V, total drive mass {sel.drive_mass_kg:.3f} kg, "
                 f"min margin {sel.min_margin:+.3f}; co-design: {result.status.value} ({result.message})")
    lines += ["", "| joint | motor | gear | ratio | bus [V] | mass [kg] | margin | peak rpm | peak N·m | RMS N·m |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in result.final.requirements:
        c = sel.chosen.get(r.joint)
        cells = [c.drive.motor.name, c.drive.gear.name, f"{c.drive.gear.ratio:g}", f"{c.drive.applied_voltage_v:g}", f"{c.drive.mass_kg:.3f}",
                 f"{c.margin:+.3f}"] if c else ["none feasible"] + [""] * 5
        lines.append(f"| {r.joint} | " + " | ".join(cells) + f" | {r.peak_speed_rad_s * RPM_PER_RAD_S:.0f} | {r.peak_torque_nm:.2f} | {r.rms_torque_nm:.2f} |")
    lines += ["", "## Co-design iterations", "", "| iteration | drive mass [kg] | feasible | drives |", "|---|---|---|---|"]
    for it in result.iterations:
        drives = "; ".join(f"{j}: {m} + {g}" for j, m, g, _ in it.signature)
        lines.append(f"| {it.index} | {it.selection.drive_mass_kg:.3f} | {it.selection.feasible} | {drives} |")
    for key, items in sel.ranking.items():
        lines += ["", f"## Ranking: {key} (top {top} of {len(items)})", "", "| # | drive | mass [kg] | margin | feasible | binding limit |", "|---|---|---|---|---|---|"]
        for k, r in enumerate(items[:top], 1):
            lines.append(f"| {k} | {r.drive.label} | {r.drive.mass_kg:.3f} | {r.margin:+.3f} | {r.feasible} | {r.reason} |")
    Path(path).write_text("\n".join(lines) + "\n")
    return Path(path)


def write_design(result: CodesignResult, params: SelectionParams, out: Path) -> list[Path]:
    """All files of a design run into ``out``; returns their paths."""
    it = result.final
    sel = it.selection
    files = [write_selection_md(result, out / "selection.md"), write_selection_csv(sel, out / "selection.csv"),
             it.trajectory.save(out / "trajectory.npz"),
             plot_required_workspaces(it.requirements, out / "required_workspace.png"),
             plot_selection(it.requirements, sel, out / "selection.png")]
    for r in it.requirements:
        c = sel.best(r.joint)
        same_motor = sorted({x.drive.gear for x in sel.candidates(r.joint) if x.drive.motor == c.drive.motor}, key=lambda g: g.ratio)
        others = [g for g in same_motor if g.ratio >= 10 and g != c.drive.gear] or [g for g in same_motor if g != c.drive.gear]
        gears = sorted([c.drive.gear, *others[:2]], key=lambda g: g.ratio)  # the chosen gear is always shown
        files.append(plot_motor_lines(r, c.drive.motor, gears, params, out / f"motor_lines_{file_stem(r.joint)}.png"))
    return files
