"""Experiment ``walk-push``: trunk pushes while walking with the DCM controller, in 8 directions at 4 phases.

For each robot and each setting of step adjustment, a walk at ``speed_m_s`` is pushed once on the
trunk for 0.1 s during step ``push_step``, in one of 8 world directions (0, 45, ..., 315 deg from
forward, counter-clockwise) and at one of 4 phases of that step (early, middle and late single
support, double support). The impulse grows through ``dv_levels_m_s`` x mass until the walk falls;
the largest impulse survived **in every phase** is the direction's figure, reported as N s and as
the change of the robot's velocity it causes, Delta v = impulse / mass.
"""

from __future__ import annotations

import math
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bipedlab.bounds import bounded
from bipedlab.exceptions import ConfigError
from bipedlab.experiments.base import Experiment, ExperimentResult, progress
from bipedlab.outputs import write_json

PUSH_S = 0.1  # s, duration of a push
DIRECTIONS_DEG = (0, 45, 90, 135, 180, 225, 270, 315)
PHASES = ("early_single", "mid_single", "late_single", "double")


@dataclass(frozen=True, kw_only=True)
class WalkPushConfig:
    """Config of ``walk-push``.

    Attributes:
        robots: robot names or files.
        speed_m_s: forward speed of the walk [m/s]. steps: steps of each walk. push_step: the step pushed.
        dv_levels_m_s: the pushes tried, as Delta v = impulse / mass [m/s], increasing.
        directions_deg: push directions (world, 0 = forward, counter-clockwise) [deg].
        phases: phases of the pushed step (early_single, mid_single, late_single, double).
        adjustment: step adjustment settings compared (True / False).
        walk: walk parameter overrides of every walk, ``name=value`` (:class:`~bipedlab.walking.dcm_params.DcmWalkParams`;
            ``step_adjustment`` is the ``adjustment`` setting's).
        stand_s: how long each walk must stand after its plan's end to count as survived [s] (a slow topple after the
            last step is a fall then).
        workers: parallel processes.
    """

    robots: tuple[str, ...] = ("prototype17",)
    speed_m_s: float = bounded(0.3, ge=0.0, le=2.0, unit="m/s")
    steps: int = bounded(8, ge=3, le=100, integer=True)
    push_step: int = bounded(3, ge=1, le=99, integer=True)
    dv_levels_m_s: tuple[float, ...] = (0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6)
    directions_deg: tuple[float, ...] = DIRECTIONS_DEG
    phases: tuple[str, ...] = PHASES
    adjustment: tuple[bool, ...] = (True, False)
    walk: tuple[str, ...] = ()
    stand_s: float = bounded(0.5, ge=0.0, le=10.0, unit="s")
    workers: int = bounded(2, ge=1, le=64, integer=True)

    def __post_init__(self) -> None:
        if not self.robots:
            raise ConfigError("`robots` must name at least one robot", field="robots")
        if self.push_step >= self.steps - 1:
            raise ConfigError(f"`push_step` = {self.push_step} must be before the last two steps of the walk (steps = {self.steps})", field="push_step")
        lv = self.dv_levels_m_s
        if not lv or not all(math.isfinite(x) and 0 < x <= 5 for x in lv) or list(lv) != sorted(lv):
            raise ConfigError(f"`dv_levels_m_s` must be increasing numbers in (0, 5] m/s, got {lv!r}", field="dv_levels_m_s")
        if not self.directions_deg or not all(math.isfinite(d) for d in self.directions_deg):
            raise ConfigError(f"`directions_deg` must be finite angles, got {self.directions_deg!r}", field="directions_deg")
        bad = [p for p in self.phases if p not in PHASES]
        if bad or not self.phases:
            raise ConfigError(f"`phases` must be among {', '.join(PHASES)}, got {self.phases!r}", field="phases")
        if not self.adjustment:
            raise ConfigError("`adjustment` must list at least one setting", field="adjustment")
        bad = [w for w in self.walk if "=" not in w or w.partition("=")[0].strip() == "step_adjustment"]
        if bad:
            raise ConfigError(f"`walk` takes walk parameters as name=value (step_adjustment is set by `adjustment`), got {bad!r}", field="walk")

    def walk_overrides(self, adjust: bool) -> dict:
        """The walk parameters of one walk: ``walk``'s, and step adjustment on or off."""
        out = {k.strip(): v.strip() for k, _, v in (w.partition("=") for w in self.walk)}
        out["step_adjustment"] = adjust
        return out


def _push_time(plan, k: int, phase: str) -> float:
    a, b = plan.ss_start[k], plan.ss_end[k]
    return {"early_single": a + 0.15 * (b - a), "mid_single": a + 0.45 * (b - a), "late_single": a + 0.75 * (b - a),
            "double": b + 0.2 * plan.double_support_s}[phase]


GROUNDED_M = 0.005  # a sole site this close to its starting height counts as on the ground (for the spin) [m]


class _EstimateProbe:
    """The DCM estimate's error, read by the experiment after each controller tick (``run_dcm_walk``'s observer; never by
    the controller): the
    estimated DCM relative to the estimate's reference sole (:attr:`~bipedlab.walking.dcm_controller.DcmWalkingController.estimate_reference`)
    minus the true DCM (MuJoCo's CoM and its velocity) relative to that sole's true centre, horizontal [m]; and the
    fastest spin about the vertical of a sole on the ground (its site within ``GROUNDED_M`` of its height at the start)
    [rad/s]."""

    def __init__(self, sim) -> None:
        import mujoco

        self._mj = mujoco
        self.sim, self.ctrl = sim, sim.controller
        self._sites = sim.plant.sole_sites
        self._z0 = [float(sim.data.site_xpos[i][2]) for i in self._sites]
        self._vel = np.zeros(6)
        self.t: list[float] = []
        self.err: list[float] = []
        self.spin: list[float] = []

    def __call__(self, t: float, ctrl, cmd) -> None:
        m, d = self.sim.plant.model, self.sim.data
        self._mj.mj_subtreeVel(m, d)  # fills only the subtree velocities (outputs the plant does not use)
        side, foot = self.ctrl.estimate_reference
        xi_true = d.subtree_com[1][:2] + d.subtree_linvel[1][:2] / self.ctrl.params.omega
        est = np.asarray(cmd.dcm) - foot
        self.t.append(t)
        self.err.append(float(np.linalg.norm(est - (xi_true - d.site_xpos[self._sites[side]][:2]))))
        spin = 0.0
        for i, z0 in zip(self._sites, self._z0):
            if d.site_xpos[i][2] - z0 < GROUNDED_M:
                self._mj.mj_objectVelocity(m, d, self._mj.mjtObj.mjOBJ_SITE, i, self._vel, 0)  # world frame: (angular, linear)
                spin = max(spin, abs(float(self._vel[2])))
        self.spin.append(spin)

    def summary(self, t0: float, t1: float) -> tuple[float, float, float]:
        """The error's 95th percentile and maximum [m] and the grounded soles' fastest spin [rad/s] over ticks in [t0, t1)
        (NaN without any)."""
        t, e = np.array(self.t), np.array(self.err)
        at = (t >= t0) & (t < t1)
        sel = e[at]
        if not len(sel):
            return math.nan, math.nan, math.nan
        return float(np.percentile(sel, 95)), float(sel.max()), float(np.array(self.spin)[at].max())


FALL_MARGIN_S = 0.2  # the estimate's error is summarized up to this long before a fall (a falling robot's sole is no footing)


def _walk(args: tuple) -> dict:
    """One pushed walk: (robot, adjust, direction, phase, dv, cfg) -> row."""
    from bipedlab.sim.dcm_walk import DcmWalkSetup, build_dcm_walk, run_dcm_walk
    from bipedlab.sim.sensors import Push
    from bipedlab.walking.footsteps import VelocityCommand

    robot, adjust, direction, phase, dv, cfg = args
    base = DcmWalkSetup(robot=robot, command=VelocityCommand(vx=cfg.speed_m_s), steps=cfg.steps, overrides=cfg.walk_overrides(adjust))
    sim = build_dcm_walk(base)
    mass = float(sim.plant.model.body_mass.sum())
    t_push = _push_time(sim.controller.plan, cfg.push_step, phase)
    impulse = dv * mass
    f = impulse / PUSH_S
    ang = math.radians(direction)
    trunk = sim.plant.spec.trunk or sim.plant.spec.root_link
    push = Push(t_s=t_push, duration_s=PUSH_S, force=(f * math.cos(ang), f * math.sin(ang), 0.0), body=trunk)
    probe = _EstimateProbe(sim)
    out = run_dcm_walk(DcmWalkSetup(robot=robot, command=base.command, steps=cfg.steps, overrides=base.overrides, pushes=(push,)), sim=sim,
                       stand_s=cfg.stand_s, observer=probe)
    err_p95, err_max, spin = probe.summary(t_push, out.fall_time_s - FALL_MARGIN_S if out.fell and out.fall_time_s is not None else math.inf)
    if out.interrupted:
        raise KeyboardInterrupt
    ok = not out.fell and out.steps_completed >= cfg.steps  # recovery steps come on top of the planned ones
    return {"robot": robot, "adjustment": adjust, "direction_deg": direction, "phase": phase, "dv_m_s": dv, "impulse_ns": impulse,
            "mass_kg": mass, "push_t_s": t_push, "survived": ok, "steps": out.steps_completed, "recovery_steps": out.recovery_steps,
            "fall_time_s": out.fall_time_s, "fall_cause": out.cause, "dcm_error_p95_m": err_p95, "dcm_error_max_m": err_max,
            "sole_spin_max_rad_s": spin}


def _largest(rows: list[dict], levels: tuple[float, ...]) -> tuple[float, float]:
    """Largest Delta v survived at every phase (levels tried in order; a level counts when all its phases survived)."""
    best_dv, best_ns = 0.0, 0.0
    for dv in levels:
        at = [r for r in rows if r["dv_m_s"] == dv]
        if not at or not all(r["survived"] for r in at):
            break
        best_dv, best_ns = dv, at[0]["impulse_ns"]
    return best_ns, best_dv


def run(cfg: WalkPushConfig, out_dir: Path) -> ExperimentResult:
    rows: list[dict] = []
    groups = [(r, a, d) for r in cfg.robots for a in cfg.adjustment for d in cfg.directions_deg]
    done = 0
    try:
        for robot, adjust, direction in groups:
            progress(done, len(groups), f"{robot} adjustment={adjust} {direction:g} deg")
            for dv in cfg.dv_levels_m_s:  # increase the push until one phase falls
                jobs = [(robot, adjust, direction, ph, dv, cfg) for ph in cfg.phases]
                if cfg.workers > 1:
                    with ProcessPoolExecutor(min(cfg.workers, len(jobs))) as pool:
                        got = list(pool.map(_walk, jobs))
                else:
                    got = [_walk(j) for j in jobs]
                rows += got
                if not all(r["survived"] for r in got):
                    break
            done += 1
    except KeyboardInterrupt:  # keep the finished walks
        write_json(out_dir / "pushes.json", rows)
        raise
    write_json(out_dir / "pushes.json", rows)
    metrics: dict = {"push_duration_s": PUSH_S, "speed_m_s": cfg.speed_m_s, "walks": len(rows), "walk_overrides": ",".join(cfg.walk)}
    first = True
    for robot in cfg.robots:
        name = Path(robot).stem if robot.endswith((".xml", ".urdf")) else robot
        for adjust in cfg.adjustment:
            prefix = f"{name}_mpc_{'adjust' if adjust else 'fixed'}"
            for d in cfg.directions_deg:
                sel = [r for r in rows if r["robot"] == robot and r["adjustment"] == adjust and r["direction_deg"] == d]
                ns, dv = _largest(sel, cfg.dv_levels_m_s)
                metrics[f"{prefix}_max_push_{d:g}_ns"] = ns
                metrics[f"{prefix}_max_push_{d:g}_dv_m_s"] = dv
                if first:
                    metrics[f"max_push_{d:g}_ns"], metrics[f"max_push_{d:g}_dv_m_s"] = ns, dv
            first = False
            dvs = [metrics[f"{prefix}_max_push_{d:g}_dv_m_s"] for d in cfg.directions_deg]
            metrics[f"{prefix}_min_dv_m_s"] = min(dvs)
            errs = [r["dcm_error_p95_m"] for r in rows if r["robot"] == robot and r["adjustment"] == adjust and math.isfinite(r["dcm_error_p95_m"])]
            metrics[f"{prefix}_dcm_error_p95_m"] = float(np.median(errs)) if errs else math.nan  # the walks' median
            spins = [r["sole_spin_max_rad_s"] for r in rows if r["robot"] == robot and r["adjustment"] == adjust and math.isfinite(r["sole_spin_max_rad_s"])]
            metrics[f"{prefix}_sole_spin_max_rad_s"] = float(np.median(spins)) if spins else math.nan  # the walks' median
    files = [out_dir / "pushes.json", _plot(cfg, metrics, out_dir)]
    goal = min(metrics[f"{(Path(r).stem if r.endswith(('.xml', '.urdf')) else r)}_mpc_{'adjust' if a else 'fixed'}_min_dv_m_s"] for r in cfg.robots for a in cfg.adjustment)
    comparison = [{"quantity": "smallest Delta v survived over the directions", "thesis": "not measured (issue goal >= 0.5 m/s; iCub DCM in simulation 0.23 m/s)",
                   "measured": f"{goal:.2f} m/s", "agrees": goal >= 0.5}]
    notes = (f"Walk at {cfg.speed_m_s} m/s, {cfg.steps} steps; one push of {PUSH_S} s on the trunk during step {cfg.push_step}, in the world frame; "
             "a Delta v level counts for a direction when the walk survived it at every phase; levels are tried in increasing order and the search "
             "stops at the first level that falls.")
    return ExperimentResult(metrics=metrics, files=files, comparison=comparison, notes=notes)


def _plot(cfg: WalkPushConfig, metrics: dict, out_dir: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(5, 5))
    ax = fig.add_subplot(projection="polar")
    ang = np.radians(list(cfg.directions_deg) + [cfg.directions_deg[0]])
    for robot in cfg.robots:
        name = Path(robot).stem if robot.endswith((".xml", ".urdf")) else robot
        for adjust in cfg.adjustment:
            prefix = f"{name}_mpc_{'adjust' if adjust else 'fixed'}"
            dv = [metrics[f"{prefix}_max_push_{d:g}_dv_m_s"] for d in cfg.directions_deg]
            ax.plot(ang, dv + dv[:1], marker="o", label=f"{name}, step adjustment {'on' if adjust else 'off'}")
    ax.set_title("largest push survived, Delta v [m/s]")
    ax.legend(fontsize=7, loc="lower left")
    path = out_dir / "pushes.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


EXPERIMENT = Experiment(
    name="walk-push",
    summary="DCM walk under trunk pushes in 8 directions at 4 phases, with and without step adjustment: largest impulse survived",
    config_type=WalkPushConfig,
    run=run,
    fast_overrides={"steps": 5, "push_step": 2, "dv_levels_m_s": (0.05, 0.1), "directions_deg": (0.0, 90.0), "phases": ("mid_single",), "adjustment": (True,), "workers": 1},
)
