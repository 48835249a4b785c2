"""What a sweep's rows add up to: metrics, a CSV and a figure."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from bipedlab.sweep.grid import SweepSpec
from bipedlab.sweep.store import NAMES


def sweep_metrics(spec: SweepSpec, rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Counts, the lightest feasible point and the fastest feasible speed per mass and voltage."""
    feasible = [r for r in rows if r["feasible"]]
    fastest: dict[str, float | None] = {}
    for m in spec.masses_kg:
        for v in spec.voltages_v:
            ok = [r["speed_m_s"] for r in feasible if r["mass_kg"] == m and r["voltage_v"] == v]
            fastest[f"{m:g}kg_{v:g}V"] = max(ok) if ok else None
    lightest = min(feasible, key=lambda r: r["drive_mass_kg"], default=None)
    return {
        "points_total": len(spec.points()),
        "points_done": len(rows),
        "points_feasible": len(feasible),
        "points_failed": sum(r["status"] in ("error", "gait-infeasible") for r in rows),
        "codesign_converged_points": sum(bool(r["converged"]) for r in rows),
        "feasible": bool(feasible),
        "lightest": None if lightest is None else {k: lightest[k] for k in ("mass_kg", "speed_m_s", "voltage_v", "drive_mass_kg", "min_margin")},
        "fastest_feasible_speed_m_s": fastest,
        "evaluator": spec.evaluator.value,
    }


def closest_rows(rows: Sequence[dict[str, Any]], n: int = 3) -> list[dict[str, Any]]:
    """The ``n`` infeasible points with the largest margin (nothing feasible: what came closest)."""
    cands = [r for r in rows if not r["feasible"] and r["min_margin"] is not None]
    return sorted(cands, key=lambda r: -r["min_margin"])[:n]


def write_csv(rows: Sequence[dict[str, Any]], path: str | Path) -> Path:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(NAMES)
        for r in rows:
            w.writerow([json.dumps(r[c]) if c.endswith("_json") else r[c] for c in NAMES])
    return Path(path)


def plot_sweep(spec: SweepSpec, rows: Sequence[dict[str, Any]], path: str | Path) -> Path:
    """Drive mass over speed, one line per robot mass, one panel per voltage (gaps: infeasible)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(spec.voltages_v), figsize=(4.5 * len(spec.voltages_v), 3.8), squeeze=False, sharey=True)
    index = {(r["mass_kg"], r["speed_m_s"], r["voltage_v"]): r for r in rows}
    for ax, v in zip(axes[0], spec.voltages_v):
        for m in spec.masses_kg:
            y = [index.get((m, s, v), {}).get("drive_mass_kg") if index.get((m, s, v), {}).get("feasible") else np.nan for s in spec.speeds_m_s]
            ax.plot(spec.speeds_m_s, np.asarray(y, float), marker="o", ms=3, label=f"{m:g} kg")
        ax.set_title(f"{v:g} V supply")
        ax.set_xlabel("speed [m/s]")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("total drive mass [kg]")
    axes[0][-1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
