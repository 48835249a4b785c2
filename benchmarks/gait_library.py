"""Gait library: build rate, interpolation error at off-grid points against direct solves, lookup time.

    python -m benchmarks.gait_library                     # builds a 4 x 4 x 3 library (48 gaits), 50 check points
    python -m benchmarks.gait_library --library DIR       # measures an existing library (e.g. the 1000-gait build)

The 1000-gait build itself is the command

    bipedlab library build --robot prototype17 --speeds 0.1:0.55:10 --step-times 0.15:0.3:10 \\
        --slopes -10:10:10 --workers 2 --check-points 50 --out DIR

whose metrics.json this script quotes when given ``--library DIR``.

    python -m benchmarks.gait_library --resolve [SPEEDS/STEP_TIMES[/SLOPES] ...]   # IPOPT warm against the parametric re-solve

builds each grid (default ``0.3:0.5:5/0.25:0.35:5`` and ``0.3:0.5:9/0.25:0.35:9``) twice in
this process, one worker, first with IPOPT's warm start alone, then with the parametric
re-solve, and prints their build wall and CPU time, how many points the parametric step
solved and how the stored gaits of both agree (cost, constraint violation, joint RMS). The
structure's compiled C (the KKT residual and the per-node kernel) is made or loaded first and
waited for, and that time is printed apart.
"""

from __future__ import annotations

import datetime
import json
import os
import platform
import sys
import tempfile
import time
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


def _cpu_s() -> float:
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system  # children: the C compiler's background processes


def _prime(spec) -> tuple[float, float, bool]:
    """Make (or load from the disk cache) the structure's compiled KKT residual and per-node kernels and wait for them:
    (wall s, CPU s, all were cached already)."""
    from bipedlab.gait.whole_body import build_whole_body_gait
    from bipedlab.gait.whole_body.kkt import kkt_pattern

    t0, c0 = time.perf_counter(), _cpu_s()
    kp = kkt_pattern(build_whole_body_gait(spec.options(spec.points()[0])).compiled)
    funcs = [kp.residual, *(kp.node.kernels if kp.node is not None else ())]
    cached = all(f.compiled for f in funcs)
    for f in funcs:
        f.wait()
    return time.perf_counter() - t0, _cpu_s() - c0, cached


def _compare_resolve(grids: list[str]) -> list[str]:
    from bipedlab.library import STORE_FILE, GaitLibrary, LibrarySpec, LibraryStore, build_library, parse_axis

    lines = []
    for grid in grids:
        speeds, step_times, *slopes = grid.split("/")
        slopes = slopes[0] if slopes else "0"
        spec = LibrarySpec(robot="prototype17", speeds_m_s=parse_axis(speeds, "speeds"), step_times_s=parse_axis(step_times, "step-times"),
                           slopes_deg=parse_axis(slopes, "slopes"))
        wall, cpu, cached = _prime(spec)
        lines.append(f"compiled C of the structure ({'loaded from the disk cache' if cached else 'compiled'}): {wall:.1f} s wall, {cpu:.1f} s CPU")
        runs = {}
        for mode in (False, True):
            folder = Path(tempfile.mkdtemp(prefix="gait_library_resolve_"))
            load0 = os.getloadavg()[0]
            t0, c0 = time.perf_counter(), _cpu_s()
            with LibraryStore(folder / STORE_FILE) as store:
                build_library(spec, store, workers=1, resolve=mode)
                rows = {tuple(r[k] for k in ("speed_m_s", "step_time_s", "slope_deg", "turn_rate_rad_s")): r for r in store.rows()}
            runs[mode] = dict(wall=time.perf_counter() - t0, cpu=_cpu_s() - c0, rows=rows, lib=GaitLibrary.open(folder), load=(load0, os.getloadavg()[0]))
        a, b = runs[False], runs[True]
        both = [k for k in a["rows"] if a["rows"][k]["converged"] and b["rows"].get(k, {}).get("converged")]
        dcost = np.array([b["rows"][k]["cost"] - a["rows"][k]["cost"] for k in both])
        rel = np.array([abs(b["rows"][k]["cost"] - a["rows"][k]["cost"]) / abs(a["rows"][k]["cost"]) for k in both])
        q_rms = np.array([np.sqrt(np.mean((a["lib"].lookup(speed=k[0], step_time=k[1], slope=k[2]).q - b["lib"].lookup(speed=k[0], step_time=k[1], slope=k[2]).q) ** 2)) for k in both])
        u_rms = np.array([np.sqrt(np.mean((a["lib"].lookup(speed=k[0], step_time=k[1], slope=k[2]).u - b["lib"].lookup(speed=k[0], step_time=k[1], slope=k[2]).u) ** 2)) for k in both])
        statuses = [r["status"] for r in b["rows"].values()]
        step = sum(s == "Parametric_Step" for s in statuses)
        warm = sum(1 for r in b["rows"].values() if r["warm_started"])
        pt = {m: np.median([r["solve_time_s"] for r in runs[m]["rows"].values() if r["warm_started"] and r["converged"]]) for m in (False, True)}
        pt_step = np.median([r["solve_time_s"] for r in b["rows"].values() if r["status"] == "Parametric_Step"]) if step else float("nan")
        pt_fb = [r["solve_time_s"] for r in b["rows"].values() if r["warm_started"] and r["status"] != "Parametric_Step"]
        lines += [
            "", f"grid `--speeds {speeds} --step-times {step_times} --slopes {slopes}` ({len(spec.points())} points; load average {a['load'][0]:.1f} -> {b['load'][1]:.1f})", "",
            "| figure | IPOPT warm | parametric re-solve |", "|---|---:|---:|",
            f"| build wall / CPU [s] | {a['wall']:.1f} / {a['cpu']:.1f} | {b['wall']:.1f} / {b['cpu']:.1f} |",
            f"| converged / failed | {sum(r['converged'] for r in a['rows'].values())} / {sum(not r['converged'] for r in a['rows'].values())} | {sum(r['converged'] for r in b['rows'].values())} / {sum(not r['converged'] for r in b['rows'].values())} |",
            f"| median time per warm point [s] | {pt[False]:.3f} | {pt[True]:.3f} |",
            f"| warm points: parametric step accepted / fell back to IPOPT | - | {step} / {warm - step} |",
            f"| median time per point, accepted step / fallback [s] | - | {pt_step:.3f} / {np.median(pt_fb) if pt_fb else float('nan'):.3f} |",
            f"| max violation, max over the gaits | {max(a['rows'][k]['max_violation'] for k in both):.2g} | {max(b['rows'][k]['max_violation'] for k in both):.2g} |",
            f"| cost re-solve - IPOPT: median, max abs; max relative | | {np.median(dcost):+.2g}, {np.abs(dcost).max():.2g}; {rel.max():.2g} |",
            f"| joint RMS, re-solve against IPOPT [rad] (median, max) | | {np.median(q_rms):.2g}, {q_rms.max():.2g} |",
            f"| torque RMS, re-solve against IPOPT [N m] (median, max) | | {np.median(u_rms):.2g}, {u_rms.max():.2g} |",
        ]
        reasons = sorted({r["message"].split(";")[0] for r in b["rows"].values() if r["message"]})
        if reasons:
            lines.append(f"\nwhy steps fell back (first reason per point, distinct): {'; '.join(reasons)[:600]}")
    return lines


def main(argv: list[str] | None = None) -> None:
    from bipedlab.library import GaitLibrary
    from bipedlab.library.check import check_interpolation, off_grid_points
    from bipedlab.library.show import library_metrics
    from bipedlab.library.store import STORE_FILE, LibraryStore

    argv = sys.argv[1:] if argv is None else argv
    if "--resolve" in argv:
        rest = argv[argv.index("--resolve") + 1 :]
        grids = rest or ["0.3:0.5:5/0.25:0.35:5", "0.3:0.5:9/0.25:0.35:9"]
        lines = _compare_resolve(grids)
        print("\n".join(lines))
        return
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
