"""Pushed DCM walks shared by several tests (one definition of each walk)."""

from __future__ import annotations

from bipedlab.sim.dcm_walk import DcmWalkOutcome, DcmWalkSetup, build_dcm_walk, run_dcm_walk
from bipedlab.sim.sensors import Push
from bipedlab.walking.footsteps import VelocityCommand


def lateral_push_walk(**overrides) -> tuple[DcmWalkOutcome, float]:
    """prototype17, 6 steps at 0.3 m/s, pushed sideways (15 N for 0.1 s, 1.5 N s, to the left) late in step 3's single
    support (at 75 % of it): (the outcome, the push's time [s])."""
    base = DcmWalkSetup(robot="prototype17", command=VelocityCommand(vx=0.3), steps=6, overrides=overrides)
    sim = build_dcm_walk(base)
    plan = sim.controller.plan
    t = plan.ss_start[3] + 0.75 * (plan.ss_end[3] - plan.ss_start[3])
    push = Push(t_s=t, duration_s=0.1, force=(0.0, 15.0, 0.0), body=sim.plant.spec.trunk)
    return run_dcm_walk(DcmWalkSetup(robot="prototype17", command=base.command, steps=6, pushes=(push,), overrides=overrides), sim=sim), t
