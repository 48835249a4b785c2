"""Where the library walk's swing soles land, against where the controller aimed them, step by step.

    python -m benchmarks.library_walk_landing --library DIR --speed 0.7 --step-time 0.3 [--drive rig] [--steps 20]
                                              [--set key=value ...]

The walk is :func:`~bipedlab.sim.library_walk.run_library_walk`'s, read by its observer after each controller tick (a
diagnostic: it reads the controller's private swing target to know its aim). Per step, along the walk (x), each point from its own frame's stance sole (the controller's
points from its stance footprint, the plant's from the stance sole's true position at the step's start):

- ``gait``: the gait's own step (its landing point from the step's anchor);
- ``aim``: the landing point the swing sole is aimed at (the gait's plus the DCM step adjustment ``adj``) at the tick
  the sole touches down (F/T above 15 % of the weight; ``-``: not before the step's end);
- ``land``: where the sole is (truth) at that tick, ``end``: at the step's end;
- ``lag 80 %``: the swing sole's tracking error (truth - target) at 80 % of the step; ``td``: the touch-down's share of
  the step; ``pelvis``: the pelvis's lead over the gait's at touch-down; ``CoM``: the estimated CoM's lead over the gait's
  there;
- ``creep``: how far the stance sole's toe moved over the step (the estimate takes it at rest);
- the step's walked speed (the landing's step length over the step time) and the CoM's speed over the step.
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np


def probe(lib, *, speed: float, step_time: float, steps: int, drive: str, sets: dict | None = None) -> list[dict]:
    """Walk ``steps`` steps and return one record per step up to the stop (see the module doc), by ``run_library_walk``'s
    observer."""
    from bipedlab.cli.commands.walk_mpc import drive_setup
    from bipedlab.sim.library_walk import LibraryWalkSetup, build_library_walk, run_library_walk
    from bipedlab.walking.library_walk import CONTACT_FRACTION, LibraryPhase, LibraryWalkParams
    from bipedlab.walking.overrides import with_overrides

    params = with_overrides(LibraryWalkParams(speed_profile=(speed,), step_time_s=step_time, steps=steps), sets or {})
    setup = LibraryWalkSetup(lookup=lambda v, T, s: lib.lookup(speed=v, step_time=T, slope=s), params=params, **drive_setup("ideal" if drive == "spec" else drive))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        plant = build_library_walk(setup)[0]  # the model's site and body ids (the walk builds its own plant, the same model)
    sites, trunk = plant.sole_sites, plant.model.body(plant.spec.trunk or plant.spec.root_link).id
    recs: list[dict] = []
    state: dict = {"cur": None, "done": False}

    def toe(ctrl, data, side):
        return (data.site_xpos[sites[side]] + data.site_xmat[sites[side]].reshape(3, 3) @ np.array([ctrl.half[side][0], 0.0, 0.0]))[0]

    def observe(t, ctrl, cmd, sensors, data):
        cur = state["cur"]
        if state["done"] or ctrl.phase is LibraryPhase.STOP or (cur is not None and cur["k"] != ctrl.k and ctrl.k >= steps):
            if not state["done"] and cur is not None:
                recs.append(cur)
            state["done"] = True
            return
        r = ctrl.ref
        st, sw, n = r.stance, 1 - r.stance, len(r.com) - 1
        if cur is None or cur["k"] != ctrl.k:
            if cur is not None:
                recs.append(cur)
            cur = state["cur"] = {"k": ctrl.k, "t0": t, "stance_true": data.site_xpos[sites[st]][0], "stance_fp": ctrl.footprint[st][0][0],
                                  "gait": r.soles[-1, sw, 0], "com0": data.subtree_com[1][0], "toe0": toe(ctrl, data, st)}
        i = int(np.clip(round((t - r.t0) / ctrl.dt), 0, n))
        sole = data.site_xpos[sites[sw]]
        if not ctrl.loaded[sw] and "lag" not in cur and i >= 0.8 * n:
            cur["lag"] = (sole[0] - cur["stance_true"]) - (ctrl._swing_target(r, i, sw, cmd.com, cmd.com_v).pos[0] - cur["stance_fp"])
        fz = -sensors.foot_force[sw, 2]
        if "td" not in cur and i > 0.3 * n and np.isfinite(fz) and fz > CONTACT_FRACTION * ctrl.mass * 9.81:
            cur.update(td=i / n, aim=ctrl._swing_target(r, n, sw, cmd.com, cmd.com_v).pos[0], land=sole[0],
                       pelvis=(data.xpos[trunk][0] - cur["stance_true"]) - (r.base[i, 0] - cur["stance_fp"]), com=cmd.com[0] - r.com[i, 0])
        cur.update(end=sole[0], toe1=toe(ctrl, data, st), com1=data.subtree_com[1][0], t1=t)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = run_library_walk(setup, observer=observe)
    if not state["done"]:
        recs += [state["cur"], {"fell": out.fall_time_s}] if out.fell and state["cur"] is not None else [state["cur"]]
    return recs


def report(recs: list[dict], step_time: float) -> list[str]:
    """The per-step table (markdown) and a line of medians over the steps from the third on."""
    rows = ["| step | gait [m] | aim (adj) [m] | land [m] | end [m] | land - aim [m] | lag 80 % [m] | td | pelvis [m] | CoM [m] | creep [m] | step / CoM speed [m/s] |",
            "|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    past, creep = [], []
    for c in recs:
        if "fell" in c:
            rows.append(f"fell at {c['fell']:.2f} s")
            continue
        x = lambda p: p - c["stance_true"]  # noqa: E731
        xc = lambda p: p - c["stance_fp"]  # noqa: E731
        gait, end = xc(c["gait"]), x(c["end"])
        com_v = (c["com1"] - c["com0"]) / max(c["t1"] - c["t0"], 1e-9)
        if "td" in c:
            aim, land = xc(c["aim"]), x(c["land"])
            td = f"{aim:.3f} ({aim - gait:+.3f}) | {land:.3f} | {end:.3f} | {land - aim:+.3f} | {c.get('lag', np.nan):+.3f} | {c['td']:.2f} | {c['pelvis']:+.3f} | {c['com']:+.3f}"
            if c["k"] >= 2:
                past.append(land - aim)
        else:
            td = f"- | - | {end:.3f} | - | {c.get('lag', np.nan):+.3f} | - | - | -"
        if c["k"] >= 2:
            creep.append(c["toe1"] - c["toe0"])
        rows.append(f"| {c['k']} | {gait:.3f} | {td} | {c['toe1'] - c['toe0']:+.4f} | {end / step_time:.3f} / {com_v:.3f} |")
    if past or creep:
        rows.append("")
        rows.append(f"Median from the third step: landing past the aim {np.median(past) if past else float('nan'):+.3f} m, stance toe creep {np.median(creep):+.4f} m.")
    return rows


def main(argv: list[str] | None = None) -> None:
    from bipedlab.exceptions import BipedlabError
    from bipedlab.library import GaitLibrary

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--library", required=True)
    ap.add_argument("--speed", type=float, default=0.7)
    ap.add_argument("--step-time", type=float, default=0.3)
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--drive", default="rig", help="rig, spec, free or a `bipedlab design` folder")
    ap.add_argument("--set", action="append", default=[], help="a LibraryWalkParams field, as `bipedlab walk --set`")
    a = ap.parse_args(argv)
    bad = [s for s in a.set if "=" not in s]
    if bad:
        ap.error(f"--set {bad[0]!r}: expected key=value")
    sets = dict(s.split("=", 1) for s in a.set)  # parsed by with_overrides, as the CLI's --set
    try:
        recs = probe(GaitLibrary.open(a.library), speed=a.speed, step_time=a.step_time, steps=a.steps, drive=a.drive, sets=sets)
    except BipedlabError as exc:  # a missing or corrupt library, an unknown --set key, a bad drive: one line, exit 2
        ap.error(str(exc))
    print("\n".join(report(recs, a.step_time)))


if __name__ == "__main__":
    main()
