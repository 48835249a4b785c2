"""Single support in MuJoCo: theta shifts its weight onto the left foot and lifts the right one.
Standing on one sole, the CoP of MuJoCo's contact forces, the ZMP and the FRI of the stance foot
agree and lie in the single-support polygon."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from bipedlab import balance
from bipedlab.sim import contacts

LIFT_M = 0.03
# (time [s], weight shift toward the left foot [fraction of the way], right-foot lift [m])
KEYS = [(0.3, 0.0, 0.0), (2.3, 1.0, 0.0), (2.8, 1.0, LIFT_M)]
DURATION_S, SAMPLE_FROM_S = 3.8, 3.2


def _pose_table(robot, spec, q_stand, leg_ik):
    data = robot.data()
    pin.framesForwardKinematics(robot.model, data, q_stand)
    targets = {f.name: data.oMf[robot.frame_id(f.name)].copy() for f in spec.feet}
    joints = [j for side in ("left", "right") for j in spec.legs[side] if not j.endswith("_gap")]
    lifted = dict(targets)
    lifted["r_foot"] = pin.SE3(targets["r_foot"].rotation, targets["r_foot"].translation + [0.0, 0.0, LIFT_M])

    def pose(shift, feet):
        q = q_stand.copy()
        q[1] += shift
        q[[robot.joint_q_index[j] for j in joints]] = leg_ik(robot, q, feet, joints)
        return q

    shift = 0.0  # pelvis shift that puts the CoM of the one-legged pose over the left sole's centre
    for _ in range(4):
        shift += targets["l_foot"].translation[1] - balance.com_position(robot, pose(shift, lifted))[1]
    idx = [robot.joint_q_index[j] for j in joints]
    table = [pose(frac * shift, lifted if lift else targets)[idx] for _, frac, lift in KEYS]
    return joints, np.array(table)


def _reference(t, table):
    times = [k[0] for k in KEYS]
    if t <= times[0]:
        return table[0]
    for k in range(len(times) - 1):
        if t < times[k + 1]:
            s = (t - times[k]) / (times[k + 1] - times[k])
            s = s * s * (3 - 2 * s)
            return (1 - s) * table[k] + s * table[k + 1]
    return table[-1]


@pytest.fixture(scope="module")
def one_foot(theta, theta_plant, theta_robot, theta_map, joint_hold, leg_ik):
    m, d = theta_plant.model, theta_plant.make_data()
    hold = joint_hold(theta, theta_plant, d)
    mujoco.mj_forward(m, d)
    q_stand = theta_map.q_from_mujoco(d.qpos)
    joints, table = _pose_table(theta_robot, theta, q_stand, leg_ik)
    col = [hold.names.index(j) for j in joints]
    pdata = theta_robot.data()
    log = {"cop": [], "zmp": [], "fri": [], "gcom": [], "geoms": []}
    for k in range(int(DURATION_S / m.opt.timestep)):
        qref = hold.q0.copy()
        qref[col] += _reference(d.time, table) - table[0]
        hold.apply(d, qref)
        if k % 10 == 0 and d.time >= SAMPLE_FROM_S:
            mujoco.mj_forward(m, d)
            q = theta_map.q_from_mujoco(d.qpos)
            v = theta_map.v_from_mujoco(d.qpos, d.qvel)
            a = contacts.acceleration_from_mujoco(theta_map, d.qpos, d.qvel, d.qacc)
            log["cop"].append(contacts.contact_cop(theta_plant, d))
            log["zmp"].append(balance.zmp(theta_robot, q, v, a, data=pdata))
            log["fri"].append(balance.fri(theta_robot, q, v, a, "l_foot", data=pdata))
            log["gcom"].append(balance.gcom(theta_robot, q, data=pdata))
            log["geoms"].append(set(contacts.contact_forces(theta_plant, d).geoms))
        mujoco.mj_step(m, d)
    out = {k: np.array(v) for k, v in log.items() if k != "geoms"}
    out["geoms"] = log["geoms"]
    out["polygon"] = balance.feet_support_polygon(theta_robot, q_stand, ["l_foot"])
    return out


def test_only_the_left_sole_touches(one_foot):
    assert all(g == {"l_sole_box"} for g in one_foot["geoms"])


def test_cop_zmp_and_fri_agree_in_single_support(one_foot):
    e_zmp = np.linalg.norm(one_foot["zmp"][:, :2] - one_foot["cop"][:, :2], axis=1)
    e_fri = np.linalg.norm(one_foot["fri"][:, :2] - one_foot["cop"][:, :2], axis=1)
    print(f"\nsingle support, {len(e_zmp)} samples: |ZMP - CoP| max {e_zmp.max() * 1e3:.2e} mm, |FRI - CoP| max {e_fri.max() * 1e3:.2e} mm")
    assert e_zmp.max() < 5e-3 and e_fri.max() < 5e-3


def test_single_support_is_statically_balanced_on_the_left_sole(one_foot):
    r = balance.classify_motion(one_foot["zmp"], one_foot["gcom"], one_foot["polygon"])
    assert r.kind is balance.BalanceClass.STATICALLY_BALANCED
    # the double-support polygon's far side is gone: the right sole's centre is not supported
    assert one_foot["polygon"].signed_distance([0.02, -0.09]) < -0.1
