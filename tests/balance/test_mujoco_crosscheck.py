"""MuJoCo cross-check (issue 2): theta stands and sways its hips sideways; the CoP of MuJoCo's
contact forces and the ZMP computed by Pinocchio from the motion (q, v, a of MuJoCo's state)
agree within 5 mm."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from bipedlab import balance
from bipedlab.sim import contacts

SWAY_M = 0.03  # lateral pelvis amplitude [m]
SWAY_HZ = 0.5
SETTLE_S, RAMP_S, DURATION_S = 0.5, 1.0, 5.0
SAMPLE_EVERY = 5  # steps (5 ms)
TOL_M = 5e-3


def _sway_table(robot, spec, q_stand, leg_ik, n=21):
    """Leg joint angles for pelvis shifts in [-SWAY_M, SWAY_M] with the feet fixed."""
    data = robot.data()
    pin.framesForwardKinematics(robot.model, data, q_stand)
    feet = [f.name for f in spec.feet]
    targets = {f: data.oMf[robot.frame_id(f)].copy() for f in feet}
    joints = [j for side in ("left", "right") for j in spec.legs[side] if not j.endswith("_gap")]
    shifts = np.linspace(-SWAY_M, SWAY_M, n)
    table = []
    for dy in shifts:
        q = q_stand.copy()
        q[1] += dy
        table.append(leg_ik(robot, q, targets, joints))
    return joints, shifts, np.array(table)


def _run_sway(theta, plant, robot, smap, joint_hold, leg_ik):
    m = plant.model
    d = plant.make_data()
    hold = joint_hold(theta, plant, d)  # the knee clutch rests on its stop
    mujoco.mj_forward(m, d)
    q_stand = smap.q_from_mujoco(d.qpos)
    joints, shifts, table = _sway_table(robot, theta, q_stand, leg_ik)
    col = [hold.names.index(j) for j in joints]
    base = table[len(shifts) // 2]
    log = {"t": [], "zmp": [], "cop": [], "cop_points": [], "cop_ft": [], "gcom": []}
    pdata = robot.data()
    for k in range(int(DURATION_S / m.opt.timestep)):
        t = d.time
        s = np.clip((t - SETTLE_S) / RAMP_S, 0.0, 1.0)
        dy = SWAY_M * s * s * (3 - 2 * s) * np.sin(2 * np.pi * SWAY_HZ * max(t - SETTLE_S, 0.0))
        qref = hold.q0.copy()
        qref[col] += np.array([np.interp(dy, shifts, table[:, c]) for c in range(len(joints))]) - base
        hold.apply(d, qref)
        if k % SAMPLE_EVERY == 0 and t >= SETTLE_S:
            mujoco.mj_forward(m, d)  # qacc and contact forces of this very state
            q = smap.q_from_mujoco(d.qpos)
            v = smap.v_from_mujoco(d.qpos, d.qvel)
            a = contacts.acceleration_from_mujoco(smap, d.qpos, d.qvel, d.qacc)
            log["t"].append(t)
            log["zmp"].append(balance.zmp(robot, q, v, a, data=pdata))
            log["gcom"].append(balance.gcom(robot, q, data=pdata))
            log["cop"].append(contacts.contact_cop(plant, d))
            log["cop_points"].append(contacts.contact_cop_points(plant, d))
            ft = [contacts.foot_ground_wrench(plant, d, f.name) for f in theta.feet]
            log["cop_ft"].append(balance.cop_from_wrenches([w[2] for w in ft], [w[0] for w in ft], [w[1] for w in ft]))
        mujoco.mj_step(m, d)
    return {k: np.array(v) for k, v in log.items()}


@pytest.fixture(scope="module")
def sway(theta, theta_plant, theta_robot, theta_map, joint_hold, leg_ik):
    return _run_sway(theta, theta_plant, theta_robot, theta_map, joint_hold, leg_ik)


def _stats(a, b):
    e = np.linalg.norm(a[:, :2] - b[:, :2], axis=1)
    return float(np.max(e)), float(np.median(e))


def test_sway_moves_the_com_sideways_by_centimetres(sway):
    y = sway["gcom"][:, 1]
    assert np.ptp(y) > 0.02, f"CoM sway {np.ptp(y) * 1e3:.1f} mm peak-to-peak"


def test_cop_of_contact_forces_equals_zmp_of_the_motion(sway):
    worst, med = _stats(sway["zmp"], sway["cop"])
    worst_p, med_p = _stats(sway["zmp"], sway["cop_points"])
    worst_ft, med_ft = _stats(sway["zmp"], sway["cop_ft"])
    print(
        f"\nZMP (Pinocchio) vs CoP (MuJoCo contacts), {len(sway['t'])} samples: max {worst * 1e3:.2e} mm, median {med * 1e3:.2e} mm;"
        f" vs (2.7) point CoP: max {worst_p * 1e3:.2e} mm, median {med_p * 1e3:.2e} mm;"
        f" vs foot F/T CoP: max {worst_ft * 1e3:.2e} mm, median {med_ft * 1e3:.2e} mm;"
        f" ZMP y range {np.ptp(sway['zmp'][:, 1]) * 1e3:.1f} mm, GCoM y range {np.ptp(sway['gcom'][:, 1]) * 1e3:.1f} mm"
    )
    assert worst < TOL_M and worst_p < TOL_M and worst_ft < TOL_M
    # The ZMP leaves the GCoM during the sway: the check is not one of statics.
    assert np.max(np.abs(sway["zmp"][:, 1] - sway["gcom"][:, 1])) > 10 * worst


def test_the_sway_is_statically_balanced(sway, theta_robot, theta_plant, theta_map):
    q = theta_map.q_from_mujoco(theta_plant.make_data().qpos)
    polygon = balance.feet_support_polygon(theta_robot, q)
    result = balance.classify_motion(sway["zmp"], sway["gcom"], polygon)
    assert result.kind is balance.BalanceClass.STATICALLY_BALANCED
    assert result.zmp_margin_m > 0.0 and result.gcom_margin_m > 0.0
