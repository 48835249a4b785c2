"""Gait optimization: build time, cold/warm solve, iterations, memory, convergence rate.

    python -m benchmarks.gait            # full (N = 40 and 80, 30-point sweep)
    python -m benchmarks.gait --quick    # N = 40 only, 3 repeats, 8-point sweep

For Model 2 (planar5-12kg, 0.555 m/s, P_W = 20 W, free step) and Kelly's
five-link problem (rabbit5, 0.5 m / 0.7 s): symbolic build time (fresh
process cache each time), cold solve from the automatic guess, warm re-solve of
a neighbouring problem (Model 2: speed 3 % higher; Kelly: step time 3 % longer)
from the previous primal-dual solution, IPOPT iterations, and the peak RSS of
a fresh process that builds and solves the case. Then the convergence rate over
a (speed, mass, P_W) sweep from the automatic guess. Medians are quoted.
"""

from __future__ import annotations

import datetime
import multiprocessing as mp
import platform
import resource
import statistics
import sys
import time
from pathlib import Path

OUT = Path(__file__).resolve().parent / "results" / "gait.md"


def _case_options(case: str, nodes: int, neighbour: bool = False):
    from bipedlab.experiments.kelly_five_link import kelly_options
    from bipedlab.gait import GaitOptions
    import dataclasses

    if case == "model2":
        return GaitOptions(robot="planar5-12kg", speed_m_s=0.555 * (1.03 if neighbour else 1.0), power_w=20.0, nodes=nodes)
    o = kelly_options(nodes)
    if neighbour:
        o = dataclasses.replace(o, step_time_s=0.7 * 1.03, speed_m_s=0.5 / (0.7 * 1.03))
    return o


def _measure(case: str, nodes: int, repeats: int) -> dict:
    """Runs in a fresh process: build, cold and warm solves, peak RSS."""
    from bipedlab.gait import build_gait, solve_gait
    from bipedlab.gait import problem as gp

    builds, build_cpu = [], []
    for _ in range(max(1, repeats // 2)):
        gp._CACHE.clear()
        t0, c0 = time.perf_counter(), time.process_time()
        problem = build_gait(_case_options(case, nodes))
        builds.append(time.perf_counter() - t0)
        build_cpu.append(time.process_time() - c0)
    first = solve_gait(problem)
    cold, cold_cpu = [], []
    for _ in range(repeats):
        c0 = time.process_time()
        cold.append(solve_gait(problem))
        cold_cpu.append(time.process_time() - c0)
    neighbour = build_gait(_case_options(case, nodes, neighbour=True))
    warm, warm_cpu = [], []
    for _ in range(repeats):
        c0 = time.process_time()
        warm.append(solve_gait(neighbour, warm_start=first))
        warm_cpu.append(time.process_time() - c0)
    return {
        "build_cpu_s": statistics.median(build_cpu),
        "cold_cpu_s": statistics.median(cold_cpu),
        "warm_cpu_s": statistics.median(warm_cpu),
        "build_s": statistics.median(builds),
        "build_plus_first_solve_s": statistics.median(builds) + first.solve_time_s,
        "cold_s": statistics.median(r.solve_time_s for r in cold),
        "cold_iter": cold[0].iterations,
        "warm_s": statistics.median(r.solve_time_s for r in warm),
        "warm_iter": warm[0].iterations,
        "cost": first.cost,
        "dynamics_residual": first.dynamics_residual,
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
    }


def _sweep_points(quick: bool):
    speeds = (0.417, 0.555) if quick else (0.3, 0.417, 0.5, 0.555, 0.65)
    masses = (12.0, 18.0) if quick else (12.0, 15.0, 18.0)
    powers = (20.0, 40.0) if quick else (20.0, 40.0)
    return [(v, m, p) for v in speeds for m in masses for p in powers]


def _sweep(quick: bool) -> tuple[int, int, list, float]:
    from bipedlab.exceptions import InfeasibleProblem
    from bipedlab.gait import GaitOptions, solve_gait
    from bipedlab.models import get_robot

    base = get_robot("planar5-12kg")
    ok, failures, times = 0, [], []
    points = _sweep_points(quick)
    for v, mass, pw in points:
        k = mass / 12.0 - 1.0  # uniform scaling of every link (as Table 3.1 does from 12 to 18 kg)
        extra = {link.name: link.inertial.mass * k for link in base.links} if k else {}
        try:
            r = solve_gait(GaitOptions(robot="planar5-12kg", speed_m_s=v, power_w=pw, nodes=40, link_mass_add_kg=extra))
            ok += 1
            times.append(r.solve_time_s)
        except InfeasibleProblem as exc:
            failures.append((v, mass, pw, exc.status))
    return ok, len(points), failures, statistics.median(times) if times else float("nan")


def main(argv: list[str] | None = None) -> None:
    args = sys.argv[1:] if argv is None else argv
    quick = "--quick" in args
    repeats = 3 if quick else 5
    nodes_list = (40,) if quick else (40, 80)
    ctx = mp.get_context("spawn")
    rows = []
    for case in ("model2", "kelly"):
        for nodes in nodes_list:
            with ctx.Pool(1) as pool:
                res = pool.apply(_measure, (case, nodes, repeats))
            rows.append((case, nodes, res))
            print(case, nodes, res, flush=True)
    ok, total, failures, sweep_median = _sweep(quick)
    print("sweep", ok, total, failures, flush=True)
    _write(rows, ok, total, failures, sweep_median, quick, repeats)


def _write(rows, ok, total, failures, sweep_median, quick, repeats) -> None:
    import casadi
    import numpy

    lines = [
        "## gait",
        "",
        "Direct-collocation gait optimization (CasADi SX + IPOPT/MUMPS, exact Hessian), one process per case.",
        "",
        f"- command: `python -m benchmarks.gait{' --quick' if quick else ''}`",
        f"- machine: {platform.machine()}, 2 cores shared with ~8 other jobs (timings noisy); python {platform.python_version()}, casadi {casadi.__version__}, numpy {numpy.__version__}",
        f"- date: {datetime.date.today().isoformat()}",
        f"- medians of {repeats} solves; build = symbolic build + IPOPT setup (derivatives) with an empty process cache",
        "",
        "Wall times are IPOPT's call; CPU times (in parentheses) are the process CPU time of the whole",
        "`build_gait` / `solve_gait` call (result extraction and the fine-grid residual included), less",
        "sensitive to the other jobs on the machine.",
        "",
        "| problem | N | build [s] (CPU) | build + 1st solve [s] | cold solve [s] (CPU) | cold iter | warm solve [s] (CPU) | warm iter | cost | dyn. residual [N m] | peak RSS [MB] |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    names = {"model2": "Model 2 (12 kg, 0.555 m/s, 20 W)", "kelly": "kelly-five-link (rabbit5)"}
    for case, nodes, r in rows:
        lines.append(
            f"| {names[case]} | {nodes} | {r['build_s']:.2f} ({r['build_cpu_s']:.2f}) | {r['build_plus_first_solve_s']:.2f} | {r['cold_s']:.3f} ({r['cold_cpu_s']:.3f}) | {r['cold_iter']} | "
            f"{r['warm_s']:.3f} ({r['warm_cpu_s']:.3f}) | {r['warm_iter']} | {r['cost']:.4g} | {r['dynamics_residual']:.3g} | {r['peak_rss_mb']:.0f} |"
        )
    lines += [
        "",
        f"Convergence from the automatic guess over {total} (speed, mass, P_W) points of planar5 at N = 40 "
        f"(speeds {sorted({p[0] for p in _sweep_points(quick)})} m/s, masses {sorted({p[1] for p in _sweep_points(quick)})} kg by uniform link scaling, "
        f"P_W {sorted({p[2] for p in _sweep_points(quick)})} W): **{ok}/{total}** converged, median solve {sweep_median:.3f} s.",
    ]
    if failures:
        lines.append("Not converged: " + ", ".join(f"({v} m/s, {m} kg, {p} W): {s}" for v, m, p, s in failures) + ".")
    lines += [
        "",
        "Goals (issue 3, N = 40, one core): cold < 0.35 s, warm < 0.05 s, build + first solve < 1 s. "
        "IPOPT's time is mostly the exact Hessian of the Lagrangian. Common-subexpression elimination (`casadi.cse`) of the "
        "per-point dynamics cut it from 330k to 206k instructions at N = 40 (build 0.45 -> 0.30 s CPU, cold solve 0.147 -> 0.123 s). "
        "IPOPT options (adaptive mu, scaling variants, mu-based multiplier init) gave no consistent gain. Code generation with gcc "
        "was tried and dropped: compiling the 15 MB C file took ~90 s on this machine for a < 1.5x faster solve. A lifted formulation (root motion and contact force as variables) cuts the Hessian cost ~2x per call but needs more iterations and a larger KKT system; it measured slower (Model 2 N = 40: 0.20 vs 0.14 s, N = 80: 2.0 vs 0.41 s) and is off by default (`Structure.lifted`). Serializing the built solver (`Function.save`) loads in ~0.47 s against ~0.6 s to build it (50 MB per structure), so there is no disk cache; the in-process cache makes every further `build_gait` of the same structure ~0.04 s.",
        "",
    ]
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text("\n".join(lines))


if __name__ == "__main__":
    main()
