"""What a library holds: coverage per axis, failures with their status, a heat map."""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from bipedlab.library.spec import AXES, LibrarySpec


def library_metrics(spec: LibrarySpec, rows: list[dict]) -> dict[str, Any]:
    """Flat counts: gaits, failed, pending, coverage, solve times, warm starts, parametric steps.

    ``parametric_steps``: gaits solved by the parametric re-solve's step (status ``Parametric_Step``);
    ``median_iterations``: IPOPT's, over the other gaits (a parametric row's iterations are KKT solves)."""
    from bipedlab.gait.whole_body.resolve import STATUS

    ok = [r for r in rows if r["converged"]]
    ipopt = [r for r in ok if r["status"] != STATUS]
    times = [r["solve_time_s"] for r in ok if r.get("solve_time_s") is not None]
    total = len(spec.points())
    out: dict[str, Any] = {
        "robot": spec.robot, "grid_points": total, "gaits": len(ok), "failed": len(rows) - len(ok), "pending": total - len(rows),
        "coverage": len(ok) / total if total else 0.0,
        "warm_started_fraction": (sum(1 for r in ok if r["warm_started"]) / len(ok)) if ok else 0.0,
        "median_point_time_s": float(np.median(times)) if times else None,
        "parametric_steps": len(ok) - len(ipopt),
        "median_iterations": float(np.median([r["iterations"] for r in ipopt])) if ipopt else None,
    }
    for status, n in Counter(r["status"] for r in rows if not r["converged"]).items():
        out[f"failed_{status}"] = n
    return out


def coverage_markdown(spec: LibrarySpec, rows: list[dict]) -> str:
    """Per value of each axis: converged / stored / grid points; then the failures."""
    lines = ["| axis | value | gaits | failed | pending |", "|---|---:|---:|---:|---:|"]
    per_value = len(spec.points())
    for a, (name, axis) in enumerate(zip(AXES, spec.axes)):
        if len(axis) == 1:
            continue
        for v in axis:
            sel = [r for r in rows if r[name] == v]
            ok = sum(1 for r in sel if r["converged"])
            lines.append(f"| {name} | {v:g} | {ok} | {len(sel) - ok} | {per_value // len(axis) - len(sel)} |")
    fails = [r for r in rows if not r["converged"]]
    if fails:
        lines += ["", "Failed points:", "", "| speed [m/s] | step time [s] | slope [deg] | status | tried |", "|---:|---:|---:|---|---|"]
        lines += [f"| {r['speed_m_s']:g} | {r['step_time_s']:g} | {r['slope_deg']:g} | {r['status']} | {r.get('message') or ''} |" for r in fails]
    return "\n".join(lines) + "\n"


def plot_heatmap(spec: LibrarySpec, rows: list[dict], path: str | Path) -> Path:
    """Cost per (speed, step time), one panel per slope; failures marked x, pending blank."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    slopes = spec.slopes_deg
    cols = min(len(slopes), 4)
    nrows = int(np.ceil(len(slopes) / cols))
    fig, axs = plt.subplots(nrows, cols, figsize=(4.2 * cols, 3.6 * nrows), squeeze=False)
    by_key = {(r["speed_m_s"], r["step_time_s"], r["slope_deg"]): r for r in rows}
    sp, st = np.array(spec.speeds_m_s), np.array(spec.step_times_s)
    for k, slope in enumerate(slopes):
        ax = axs[k // cols][k % cols]
        grid = np.full((len(st), len(sp)), np.nan)
        for i, t in enumerate(st):
            for j, v in enumerate(sp):
                r = by_key.get((v, t, slope))
                if r is None:
                    continue
                if r["converged"]:
                    grid[i, j] = r["cost"]
                else:
                    ax.plot(j, i, "rx")
        im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
        ax.set_xticks(range(len(sp)), [f"{v:.2g}" for v in sp], fontsize=6, rotation=90)
        ax.set_yticks(range(len(st)), [f"{t:.3g}" for t in st], fontsize=6)
        ax.set_xlabel("speed [m/s]")
        ax.set_ylabel("step time [s]")
        ax.set_title(f"slope {slope:g} deg", fontsize=9)
        fig.colorbar(im, ax=ax, label="cost")
    for k in range(len(slopes), nrows * cols):
        axs[k // cols][k % cols].axis("off")
    fig.suptitle(f"{spec.robot} gait library: cost (x = failed)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return Path(path)
