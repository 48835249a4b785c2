"""Gait library: build rate, interpolation error at off-grid points against direct solves, lookup time.

    python -m benchmarks.gait_library                     # builds a 4 x 4 x 3 library (48 gaits), 50 check points
    python -m benchmarks.gait_library --library DIR       # measures an existing library (e.g. the 1000-gait build)

The 1000-gait build itself is the command

    bipedlab library build --robot prototype17 --speeds 0.1:0.55:10 --step-times 0.15:0.3:10 \\
        --slopes -10:10:10 --workers 2 --check-points 50 --out DIR

whose metrics.json this script quotes when given ``--library DIR``.
"""

from __future__ import annotations

import datetime
import json
import os
import platform
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
OUT = HERE / "results" / "gait_library.md"
CHECK_POINTS = 50


def _build_small(folder: Path) -> None:
    from bipedlab.library import STORE_FILE, LibrarySpec, LibraryStore, build_library

    spec = LibrarySpec(robot="prototype17", speeds_m_s=(0.2, 0.3, 0.4, 0.5), step_times_s=(0.167, 0.2, 0.233, 0.267), slopes_deg=(-5.0, 0.0, 5.0))
    with LibraryStore(folder / STORE_FILE) as store:
        build_library(spec, store, workers=1)


def _lookup_time_us(lib, rng) -> float:
    from benchmarks._timing import interleaved_medians_us

    axes = lib.spec.axes
    qs = [(rng.uniform(axes[0][0], axes[0][-1]), rng.uniform(axes[1][0], axes[1][-1]), rng.uniform(axes[2][0], axes[2][-1])) for _ in range(64)]
    it = iter(range(10**9))

    def one():
        s, t, a = qs[next(it) % len(qs)]
        lib.lookup(speed=s, step_time=t, slope=a)

    return interleaved_medians_us({"lookup": one}, rounds=7, batch=64)["lookup"]


def main(argv: list[str] | None = None) -> None:
    from bipedlab.library import GaitLibrary
    from bipedlab.library.check import check_interpolation, off_grid_points
    from bipedlab.library.show import library_metrics
    from bipedlab.library.store import STORE_FILE, LibraryStore

    argv = sys.argv[1:] if argv is None else argv
    if "--library" in argv:
        folder = Path(argv[argv.index("--library") + 1])
        label = f"the library in `--library` ({folder.name})"
    else:
        folder = Path(tempfile.mkdtemp(prefix="gait_library_"))
        _build_small(folder)
        label = "a 4 x 4 x 3 library built by this script (speeds 0.2-0.5 m/s, step times 0.167-0.267 s, slopes -5/0/5 deg, one worker)"
    with LibraryStore(folder / STORE_FILE, readonly=True) as store:
        spec, rows = store.spec(), store.rows()
    built = library_metrics(spec, rows)
    build_json = folder / "metrics.json"
    build = json.loads(build_json.read_text()) if build_json.is_file() else {}
    lib = GaitLibrary.open(folder)
    rng = np.random.default_rng(0)
    chk = check_interpolation(lib, off_grid_points(lib, CHECK_POINTS, rng))
    lookup_us = _lookup_time_us(lib, rng)
    lines = [
        "# gait_library", "",
        f"Command: `python -m benchmarks.gait_library{' --library DIR' if '--library' in argv else ''}` on {label}; "
        f"machine: {platform.machine()}, {os.cpu_count()} cores (shared with other jobs); {datetime.date.today()}.", "",
        "| figure | value |", "|---|---:|",
        f"| gaits / failed / grid points | {built['gaits']} / {built['failed']} / {built['grid_points']} |",
        f"| median time per point [s] (wall, warm from a neighbour) | {built['median_point_time_s']:.2f} |",
        f"| median IPOPT iterations per point | {built['median_iterations']:.0f} |",
    ]
    if build.get("build_time_s") is not None:
        lines.append(f"| build wall time [s] ({build.get('points_this_run')} points this run) | {build['build_time_s']:.0f} |")
    n = len(chk.joint_rms_rad)
    lines += [
        f"| off-grid check points solved directly / failed | {n} / {chk.failed} |",
        f"| interpolation joint error, RMS over points [rad] (median, max) | {np.sqrt(np.mean(chk.joint_rms_rad**2)):.4f} ({np.median(chk.joint_rms_rad):.4f}, {chk.joint_rms_rad.max():.4f}) |",
        f"| interpolation torque error, RMS over points [N m] (median, max) | {np.sqrt(np.mean(chk.torque_rms_nm**2)):.3f} ({np.median(chk.torque_rms_nm):.3f}, {chk.torque_rms_nm.max():.3f}) |",
        f"| constraint violation of the interpolated gait (median, max; group of the max) | {np.median(chk.violation):.3g}, {chk.violation.max():.3g} ({chk.worst_group[int(np.argmax(chk.violation))]}) |",
        f"| groups of the largest violation per point | {', '.join(f'{g} {chk.worst_group.count(g)}' for g in sorted(set(chk.worst_group)))} |",
        f"| lookup time per call [µs] (median) | {lookup_us:.0f} |",
    ]
    OUT.parent.mkdir(exist_ok=True)
    OUT.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
