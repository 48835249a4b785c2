"""The 17-DoF prototype of thesis appendix A (Fig. A.1, A.4, A.5).

6 DoF per leg (hip yaw/roll/pitch, knee, ankle pitch/roll), 2 DoF per shoulder
(pitch, roll), 1 waist yaw: 17 DoF, 0.75 m tall, 15 kg, batteries on the arms,
soles with a 6-axis force/torque sensor each. The thesis gives height, total
mass and the joint layout; the individual link masses and lengths below are
our choice (human proportions after Winter's anthropometric tables, scaled to
0.75 m and 15 kg, with the motor modules of Fig. A.2 lumped into the links).
"""

from __future__ import annotations

from bipedlab.models.robots._build import BLUE, GREY, RED, box_link, on_ground, revolute, small_link
from bipedlab.models.robots._humanoid import LEG_ORDER, LegParams, leg
from bipedlab.models.spec import Frame, RobotSpec, RootType
from bipedlab.models.thesis_drives import APP_A_JOINT

DRIVE = APP_A_JOINT  # every joint's motor + gear + bridge (App. A): the limits and armature below come from this record
LIMITS = dict(effort_limit=DRIVE.peak_torque_nm, velocity_limit=DRIVE.no_load_speed_rad_s, armature=DRIVE.reflected_inertia_kgm2)

LEG = LegParams(
    hip_xyz=(0.0, 0.05, -0.05),
    knee_offset_y=0.0,
    thigh=0.17,
    shank=0.17,
    ankle_height=0.045,
    sole=(0.14, 0.08, 0.01),
    sole_x=0.01,
    m_hip_yaw=0.35,
    m_hip_roll=0.35,
    m_thigh=0.8,
    m_shank=0.7,
    m_ankle=0.3,
    m_foot=0.25,
    m_sole=0.15,
    section=0.05,
    effort=LIMITS["effort_limit"],  # N m: at the bridge's current limit through the gear
    velocity=LIMITS["velocity_limit"],  # rad/s: the bus voltage all back-EMF
    armature=LIMITS["armature"],  # kg m^2: N^2 J_rotor
)


def prototype17() -> RobotSpec:
    pelvis = box_link("pelvis", 2.5, (0.1, 0.16, 0.08), (0, 0, 0), GREY)
    torso = box_link("torso", 4.3, (0.12, 0.2, 0.25), (0, 0, 0.125), GREY)
    links = [pelvis, torso]
    joints = [revolute("waist_yaw", "pelvis", "torso", (0, 0, 1), (0, 0, 0.04), lower=-0.8, upper=0.8, **LIMITS)]
    legs = {}
    feet = []
    for side, rgba in (("l", BLUE), ("r", RED)):
        ls, js, ft = leg(side, LEG, rgba)
        links += ls
        joints += js
        feet.append(ft)
        legs["left" if side == "l" else "right"] = tuple(f"{side}_{n}" for n in LEG_ORDER)
        s = 1.0 if side == "l" else -1.0
        shoulder = small_link(f"{side}_shoulder_link", 0.3, 0.03)
        arm = box_link(f"{side}_arm", 0.9, (0.05, 0.05, 0.22), (0, 0, -0.11), rgba)  # arm + battery
        links += [shoulder, arm]
        joints += [
            revolute(f"{side}_shoulder_pitch", "torso", shoulder.name, (0, 1, 0), (0, s * 0.13, 0.22), lower=-2.5, upper=2.5, **LIMITS),
            revolute(f"{side}_shoulder_roll", shoulder.name, arm.name, (1, 0, 0), lower=-0.2 if s > 0 else -1.5, upper=1.5 if s > 0 else 0.2, **LIMITS),
        ]
    knee = 0.3
    pose = {}
    for side in ("l", "r"):
        pose.update({f"{side}_hip_pitch": -knee / 2, f"{side}_knee": knee, f"{side}_ankle_pitch": -knee / 2})
    spec = RobotSpec(
        name="prototype17",
        description="17-DoF humanoid prototype of Wollherr (2005) appendix A (70-80 cm; this model 0.72 m), 15 kg, 6-DoF legs, 2-DoF shoulders, waist yaw, batteries on the arms, 6-axis F/T sensors under the soles.",
        root=RootType.FLOATING,
        root_link="pelvis",
        links=tuple(links),
        joints=tuple(joints),
        frames=(Frame(name="imu", link="pelvis"), Frame(name="head", link="torso", pos=(0, 0, 0.25))),
        feet=tuple(feet),
        nominal_pose=pose,
        nominal_base=(0.0, 0.0, 0.4, 0.0, 0.0, 0.0),
        trunk="torso",
        imu="imu",
        legs=legs,
        notes={
            "height, mass, DoF": "thesis appendix A.2: 70-80 cm, about 15 kg, 17 DoF",
            "link masses, lengths": "chosen: human proportions (Winter, Biomechanics of Human Movement) scaled to 0.75 m / 15 kg",
            "effort, velocity limit, armature": f"App. A's drive on every joint ({DRIVE.name}): {DRIVE.peak_torque_nm:.2f} N m at "
                                                f"the bridge's limit, {DRIVE.no_load_speed_rad_s:.2f} rad/s no-load, "
                                                f"{DRIVE.reflected_inertia_kgm2:.4f} kg m^2 reflected rotor (was typed 12 N m / 8 rad/s / 0.01)",
        },
    )
    return on_ground(spec)


ROBOTS = {"prototype17": prototype17}
DRIVES = {j.name: DRIVE for j in prototype17().joints if j.actuated}  # the joints whose limits are their drive's (tests/models/test_drive_limits.py)
