r"""The 6 s reference step of thesis sec. 4.4.1, by whole-body IK on Pinocchio.

3 s double support shifting the CoM over the support (left) foot, then 3 s
single support moving the swing (right) foot from ``-d`` behind to ``+d``
ahead with a lift of ``lift_m``; the end pose is the mirror (in x) of the pose
at t = 3 s. Each sample solves, warm-started from the previous one, the 18
equations: both foot placements (6 + 6), the CoM (3) and an upright pelvis (3),
over the floating base and the 12 leg joints, by the project's one whole-body IK
(:class:`bipedlab.walking.qp_ik.QpIk`, unit task weights, no posture task), with
the other joints at their nominal angles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from bipedlab.dynamics.pinocchio_model import RobotModel
from bipedlab.exceptions import ConfigError, InfeasibleProblem, ModelError
from bipedlab.walking.ik import LegModel
from bipedlab.walking.qp_ik import IkTasks, PoseTarget, QpIk


@dataclass(frozen=True, kw_only=True)
class StepParams:
    """Shape of the reference step.

    Attributes:
        support: support foot frame; swing: the other foot.
        double_support_s, single_support_s: phase durations [s].
        half_step_m: swing foot starts ``-d`` behind and ends ``+d`` ahead of its start line [m].
        lift_m: swing foot apex height [m].
        com_height_drop_m: CoM lowered by this from the nominal pose [m] (keeps knees bent).
        sample_dt: sample time T [s].
        damping: DLS damping of the IK.
        iterations: IK iterations per sample.
    """

    support: str = "l_foot"
    swing: str = "r_foot"
    double_support_s: float = 3.0
    single_support_s: float = 3.0
    half_step_m: float = 0.04
    lift_m: float = 0.03
    com_height_drop_m: float = 0.01
    sample_dt: float = 0.004
    damping: float = 1e-8
    iterations: int = 4

    def __post_init__(self) -> None:
        for name in ("double_support_s", "single_support_s", "sample_dt"):
            if getattr(self, name) <= 0:
                raise ConfigError(f"StepParams.{name} must be > 0, got {getattr(self, name)}", field=name)
        if self.half_step_m < 0 or self.lift_m < 0 or self.iterations < 1:
            raise ConfigError("StepParams: half_step_m, lift_m must be >= 0 and iterations >= 1", field="half_step_m")


@dataclass(frozen=True)
class ReferenceStep:
    """A sampled reference trajectory q_t(t).

    Attributes:
        t: sample times [s], shape (T,).
        q: full Pinocchio configurations (base pose included), shape (T, nq).
        com: planned CoM [m] (world), shape (T, 3).
        swing: planned swing-foot position [m] (world), shape (T, 3).
        support_phase: True in single support, shape (T,).
        double_support_s: length of the double support before the single support [s].
    """

    t: np.ndarray
    q: np.ndarray
    com: np.ndarray
    swing: np.ndarray
    support_phase: np.ndarray
    double_support_s: float


def _smooth(s: np.ndarray) -> np.ndarray:
    s = np.clip(s, 0.0, 1.0)
    return 0.5 - 0.5 * np.cos(np.pi * s)


def _targets(p: StepParams, t: np.ndarray, pl: np.ndarray, pr: np.ndarray, com0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    d = np.array([p.half_step_m, 0.0, 0.0])
    start, end = pr - d, pr + d
    c_start = np.array([(pl[0] + start[0]) / 2, (pl[1] + start[1]) / 2, com0[2] - p.com_height_drop_m])
    c_end = np.array([pl[0], pl[1], c_start[2]])
    a = _smooth(t / p.double_support_s)[:, None]
    com = c_start + a * (c_end - c_start)
    b = _smooth((t - p.double_support_s) / p.single_support_s)[:, None]
    swing = start + b * (end - start)
    s_raw = np.clip((t - p.double_support_s) / p.single_support_s, 0, 1)
    swing[:, 2] += p.lift_m * np.sin(np.pi * s_raw) ** 2  # zero vertical speed at lift-off and touch-down
    return com, swing


def _leg_ik(model: RobotModel, p: StepParams) -> tuple[QpIk, int]:
    """The IK of the step on the legs-only model and the index (0 left, 1 right) of the support foot."""
    spec = model.spec
    try:
        legs = LegModel.build(model)
    except ModelError as exc:
        raise ConfigError(f"robot {spec.name!r} needs a floating base and legs for the reference step ({exc})", field="robot") from None
    feet = [legs.model.frames[f].name for f in legs.foot_frames]
    if sorted(feet) != sorted([p.support, p.swing]):
        raise ConfigError(f"StepParams.support and swing must be the robot's two feet {feet}, got {p.support!r}, {p.swing!r}", field="support")
    ik = QpIk(legs, trunk_frame=spec.root_link, com_weight=1.0, trunk_weight=1.0, posture_weight=0.0, damping=p.damping)
    return ik, feet.index(p.support)


def _full_q(model: RobotModel, legs: LegModel, q_legs: np.ndarray, q_nominal: np.ndarray) -> np.ndarray:
    """The full configuration of a leg-model solution (a clutch knee's shank angle less its nominal gap)."""
    q = q_nominal.copy()
    q[:7] = q_legs[:7]
    for name, i in zip(legs.leg_joints, legs.q_index):
        gap = model.joint_q_index.get(name + "_gap")
        q[model.joint_q_index[name]] = q_legs[i] - (q_nominal[gap] if gap is not None else 0.0)
    return q


def build_reference_step(model: RobotModel, params: StepParams | None = None, *, tol: float = 1e-4) -> ReferenceStep:
    """Whole-body IK of the 6 s step (thesis sec. 4.4.1) for a floating biped.

    Raises:
        ConfigError: unknown foot frames or robot without legs.
        InfeasibleProblem: a sample's residual stays above ``tol`` (the IK did not converge).
    """
    p = params or StepParams()
    spec = model.spec
    if not spec.legs or model.model.joints[1].nq != 7:
        raise ConfigError(f"robot {spec.name!r} needs a floating base and legs for the reference step", field="robot")
    model.frame_id(p.support), model.frame_id(p.swing)  # unknown frames: ConfigError
    ik, sup = _leg_ik(model, p)
    legs = ik.legs
    m, data = model.model, model.data()
    q_nominal = model.nominal_q()
    pin.framesForwardKinematics(m, data, q_nominal)
    pl, pr = data.oMf[model.frame_id(p.support)].translation.copy(), data.oMf[model.frame_id(p.swing)].translation.copy()
    com0 = pin.centerOfMass(m, data, q_nominal)
    ik.reset(_leg_q(model, legs, q_nominal))
    t = np.arange(0.0, p.double_support_s + p.single_support_s + 0.5 * p.sample_dt, p.sample_dt)
    com, swing = _targets(p, t, pl, pr, com0)
    flat, qs = np.eye(3), []
    for k in range(len(t)):
        feet = [PoseTarget(pl, flat), PoseTarget(swing[k], flat)]
        tasks = IkTasks(feet=(feet[0], feet[1]) if sup == 0 else (feet[1], feet[0]), com=com[k], trunk_rot=flat, foot_weights=(1.0, 1.0))
        ik.solve(tasks, p.iterations if k else 50 * p.iterations)
        if not ik.residual <= tol:
            raise InfeasibleProblem(f"reference-step IK did not converge at t = {t[k]:.3f} s (residual {ik.residual:.2e})", diagnostics={"t_s": float(t[k])})
        qs.append(_full_q(model, legs, ik.q, q_nominal))
    return ReferenceStep(t=t, q=np.array(qs), com=com, swing=swing, support_phase=t > p.double_support_s, double_support_s=p.double_support_s)


def _leg_q(model: RobotModel, legs: LegModel, q_full: np.ndarray) -> np.ndarray:
    """The leg-model configuration of a full one (a clutch knee's shank angle = drive + gap)."""
    leg_q = []
    for name in legs.leg_joints:
        gap = model.joint_q_index.get(name + "_gap")
        leg_q.append(q_full[model.joint_q_index[name]] + (q_full[gap] if gap is not None else 0.0))
    q = legs.q_of(q_full[:3], pin.Quaternion(q_full[3:7]).matrix(), leg_q)
    return q
