"""Second co-design mode: size motors continuously with the gait, then snap to the catalog.

Each iteration solves the gait with the current drive masses and lines, sizes the
lightest scaled drive per joint (:func:`bipedlab.actuators.scaling.size_drive`) at
every supply voltage, and keeps the voltage with the lightest total. The loop stops
when no motor mass changes by more than ``tolerance`` (relative), or the sizing fails
(diverged). Snapping then takes, per joint, the feasible catalog drive (on the final
trajectory, at the chosen voltage) nearest to the continuous one in
``|ln(m/m_c)| + |ln(N/N_c)|`` (drive mass and ratio).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from bipedlab.actuators.catalog import Catalog
from bipedlab.actuators.codesign import CodesignParams, CodesignStatus, drive_loads, requirements_of
from bipedlab.actuators.requirements import JointRequirement
from bipedlab.actuators.scaling import SizedDrive, catalog_continuous_fraction, size_drive
from bipedlab.actuators.selection import Ranked, SelectionMode, select_drives
from bipedlab.actuators.trajectory import GaitSource, Trajectory


@dataclass(frozen=True)
class ContinuousIteration:
    """Sizes of one pass: joint -> SizedDrive (None: nothing on the grid fits), and the voltage."""

    index: int
    voltage_v: float
    sizes: dict[str, SizedDrive | None]
    drive_mass_kg: float


@dataclass(frozen=True)
class ContinuousResult:
    """The iterations, the status, and the snapped catalog drive per joint (None: none feasible)."""

    iterations: tuple[ContinuousIteration, ...]
    status: CodesignStatus
    trajectory: Trajectory
    requirements: tuple[JointRequirement, ...]
    snapped: dict[str, Ranked | None]


def _size_all(reqs, params: CodesignParams, fraction: float) -> tuple[float, dict[str, SizedDrive | None], float]:
    best = None
    for v in params.selection.voltages_v:
        e = params.selection.electronics(v)
        sizes = {r.joint: size_drive(r, e, margin=params.selection.margin, continuous_fraction=fraction) for r in reqs}
        mass = sum(s.drive.mass_kg * r.count for r, s in zip(reqs, sizes.values()) if s) if all(sizes.values()) else math.inf
        if best is None or mass < best[2]:
            best = (v, sizes, mass)
    return best


def _snap(reqs, catalog: Catalog, params: CodesignParams, voltage: float, sizes) -> dict[str, Ranked | None]:
    """The feasible catalog drive nearest to each continuous size (mass and ratio, log scale); in
    same-drive mode one drive for every joint, the candidate nearest to all of their sizes."""
    sel = select_drives(reqs, catalog, params.selection)

    def distance(c: Ranked, s: SizedDrive) -> float:
        return abs(math.log(c.drive.mass_kg / s.drive.mass_kg)) + abs(math.log(c.drive.gear.ratio / s.ratio))

    def feasible(joint: str) -> list[Ranked]:
        return [c for c in sel.candidates(joint) if c.feasible and c.drive.electronics.supply_voltage_v == voltage]

    if sel.mode is SelectionMode.SAME_DRIVE:
        ok = feasible(reqs[0].joint)  # the shared ranking
        if not ok or any(sizes.get(r.joint) is None for r in reqs):
            return {r.joint: None for r in reqs}
        one = min(ok, key=lambda c: sum(distance(c, sizes[r.joint]) for r in reqs))
        return {r.joint: one for r in reqs}
    out: dict[str, Ranked | None] = {}
    for r in reqs:
        s, ok = sizes.get(r.joint), feasible(r.joint)
        out[r.joint] = min(ok, key=lambda c: distance(c, s)) if s is not None and ok else None
    return out


def run_continuous_codesign(source: GaitSource, catalog: Catalog, params: CodesignParams = CodesignParams(), *, tolerance: float = 0.02) -> ContinuousResult:
    """Iterate gait and continuous sizing, then snap to the nearest feasible catalog drives."""
    fraction = catalog_continuous_fraction(catalog)
    lines: dict = {}
    masses: dict = {}
    its: list[ContinuousIteration] = []
    warm = None
    status = CodesignStatus.MAX_ITERATIONS
    for k in range(params.max_iterations):
        traj, warm = source.trajectory(motor_lines=lines, link_mass_add_kg=masses, warm=warm)
        reqs = requirements_of(traj, params)
        voltage, sizes, total = _size_all(reqs, params, fraction)
        its.append(ContinuousIteration(k, voltage, sizes, total))
        if not math.isfinite(total):
            status = CodesignStatus.INFEASIBLE if k == 0 else CodesignStatus.DIVERGED
            break
        if not source.responsive:
            status = CodesignStatus.SINGLE_PASS
            break
        if k > 0 and all(abs(sizes[j].motor_mass_kg / its[-2].sizes[j].motor_mass_kg - 1) <= tolerance for j in sizes):
            status = CodesignStatus.CONVERGED
            break
        lines, masses = drive_loads(traj, {k: s.drive if s else None for k, s in sizes.items()}, params)
    return ContinuousResult(tuple(its), status, traj, reqs, _snap(reqs, catalog, params, its[-1].voltage_v, its[-1].sizes))


def continuous_metrics(res: ContinuousResult) -> dict:
    """``metrics.json`` keys of the continuous mode (prefix ``continuous_``)."""
    last = res.iterations[-1]
    return {
        "continuous_status": res.status.value,
        "continuous_iterations": len(res.iterations),
        "continuous_voltage_v": last.voltage_v,
        "continuous_drive_mass_kg": last.drive_mass_kg,
        "continuous_sizes": {j: None if s is None else {"motor_mass_kg": s.motor_mass_kg, "ratio": s.ratio, "margin": s.margin}
                             for j, s in last.sizes.items()},
        "continuous_snapped": {j: None if c is None else {"motor": c.drive.motor.name, "gear": c.drive.gear.name, "mass_kg": c.drive.mass_kg,
                                                          "margin": c.margin} for j, c in res.snapped.items()},
    }


def write_continuous_md(res: ContinuousResult, path) -> None:
    """``continuous.md``: sizes per iteration and the snapped catalog drives."""
    lines = [f"# Continuous sizing (scaling laws), {res.status.value}", "", "| iteration | voltage [V] | drive mass [kg] | sizes (motor g, ratio, margin) |", "|---|---|---|---|"]
    for it in res.iterations:
        sizes = "; ".join(f"{j}: {1e3 * s.motor_mass_kg:.0f} g, {s.ratio:.0f}:1, {s.margin:+.2f}" if s else f"{j}: none" for j, s in it.sizes.items())
        lines.append(f"| {it.index} | {it.voltage_v:g} | {it.drive_mass_kg:.3f} | {sizes} |")
    lines += ["", "| joint | snapped catalog drive | mass [kg] | margin |", "|---|---|---|---|"]
    for j, c in res.snapped.items():
        lines.append(f"| {j} | {c.drive.label if c else 'none feasible'} | {c.drive.mass_kg if c else float('nan'):.3f} | {c.margin if c else float('nan'):+.3f} |")
    from pathlib import Path

    Path(path).write_text("\n".join(lines) + "\n")
