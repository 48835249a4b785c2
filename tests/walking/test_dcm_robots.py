"""The DCM walk on real humanoid models nobody here wrote (MuJoCo Menagerie's OP3, example-robot-data's Talos), no per-robot code.

Fast variants in the default suite; the issue's full walks (10 steps forward, a 90 deg turn in place,
5 side steps) under ``-m slow``.
"""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab.sim.dcm_walk import DcmWalkSetup, run_dcm_walk
from bipedlab.walking.footsteps import VelocityCommand
from models.corpus import corpus

FILES = corpus()


def _walk(robot, steps, **command):
    out = run_dcm_walk(DcmWalkSetup(robot=str(robot), command=VelocityCommand(**command), steps=steps))
    assert not out.fell, out.cause
    assert out.steps_completed == steps
    R = out.log["trunk_R"].reshape(-1, 3, 3)
    return out, out.log["com_true"][-1, :2] - out.log["com_true"][0, :2], float(np.arctan2(R[-1, 1, 0], R[-1, 0, 0]))


@pytest.mark.parametrize("name", ["op3", "talos"])
def test_real_humanoids_walk_forward(name):
    out, disp, _ = _walk(FILES[name], 4, vx=0.1)
    assert disp[0] > 0.02  # forward (a half step, two steps, a closing step; OP3's land short of the plan)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["op3", "talos"])
def test_real_humanoids_full_walks(name):
    _, disp, _ = _walk(FILES[name], 10, vx=0.1)
    assert disp[0] > 0.08  # forward; OP3's steps land short of the plan (0.12 m of 0.27 planned, docs/walking.md)
    _, disp, _ = _walk(FILES[name], 5, vy=0.05)
    assert disp[1] > 0.03


@pytest.mark.slow
@pytest.mark.parametrize("name", ["op3", "talos"])
def test_real_humanoids_turn_90_deg_in_place(name):
    _, _, yaw = _walk(FILES[name], 8, yaw_rate=0.8 if name == "op3" else 0.5)  # about 1.55 (OP3) and 1.77 rad (Talos) planned
    assert yaw > 1.4


@pytest.mark.slow
def test_prototype17_walks_20_steps_at_the_demo_speed():
    out, disp, _ = _walk("prototype17", 20, vx=0.3)
    assert disp[0] > 1.8
