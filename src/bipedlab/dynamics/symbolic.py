r"""Symbolic rigid-body dynamics of a robot spec, as CasADi expressions (optimizer side).

:func:`build_symbolic_model` walks the spec's kinematic tree (revolute and
prismatic joints, fixed joints merged into their parent) and writes the
recursive Newton-Euler algorithm (RNEA) in CasADi ``SX``:

.. math:: \tau = \mathrm{RNEA}(q, \dot q, \ddot q) = M(q)\,\ddot q + C(q, \dot q) + G(q)

The mass matrix is the exact Jacobian of the RNEA with respect to
:math:`\ddot q` (it is linear in :math:`\ddot q`), the bias
:math:`C + G = \mathrm{RNEA}(q, \dot q, 0)`. Frame positions and Jacobians come
from the same forward kinematics. Coordinates follow Pinocchio's order (root
joints first, then the spec's depth-first joint order), so a test can compare
every quantity with :func:`bipedlab.dynamics.build_model` at random states.

Supported roots: ``FIXED``, ``PLANAR`` (``root_x``, ``root_z``, ``root_pitch``) and
``FLOATING`` as six explicit coordinates (:data:`FLOATING_COORDINATES`: world-frame
``root_x/y/z``, then Euler ZYX ``root_yaw/pitch/roll``), so a floating robot's order is
Pinocchio's after its free flyer is replaced by those six joints.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np

from bipedlab.exceptions import ModelError
from bipedlab.models.spec import JointType, RobotSpec, RootType
from bipedlab.models.transforms import rpy_to_matrix
from bipedlab.units import GRAVITY_M_S2

GRAVITY = GRAVITY_M_S2  # [m/s^2], the value MuJoCo and Pinocchio use (z down)


@dataclass(frozen=True)
class _Body:
    """One moving body of the tree: the joint that moves it and its merged mass."""

    joint: str
    jtype: JointType
    parent: int  # index of the parent body, -1 = world
    rot0: np.ndarray  # rotation of the joint frame in the parent body frame at q = 0
    pos0: np.ndarray  # [m] position of the joint frame in the parent body frame
    axis: np.ndarray  # unit axis in the joint (child) frame
    mass: float  # [kg]
    com: np.ndarray  # [m] in the body frame
    inertia: np.ndarray  # [kg m^2] about the CoM, body axes
    armature: float  # [kg m^2]


def _rotation(axis: np.ndarray, angle: ca.SX) -> ca.SX:
    K = ca.SX(np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]]))
    return ca.SX.eye(3) + ca.sin(angle) * K + (1 - ca.cos(angle)) * (K @ K)


def _merge(mass_a, com_a, inertia_a, mass_b, com_b, inertia_b):
    """Combine two rigid masses given in the same frame (CoM, inertia about the CoM)."""
    m = mass_a + mass_b
    c = (mass_a * com_a + mass_b * com_b) / m
    out = np.zeros((3, 3))
    for mi, ci, Ii in ((mass_a, com_a, inertia_a), (mass_b, com_b, inertia_b)):
        d = ci - c
        out += Ii + mi * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
    return m, c, out


FLOATING_COORDINATES = (
    ("root_x", JointType.PRISMATIC, (1, 0, 0)),
    ("root_y", JointType.PRISMATIC, (0, 1, 0)),
    ("root_z", JointType.PRISMATIC, (0, 0, 1)),
    ("root_yaw", JointType.REVOLUTE, (0, 0, 1)),
    ("root_pitch", JointType.REVOLUTE, (0, 1, 0)),
    ("root_roll", JointType.REVOLUTE, (1, 0, 0)),
)
"""The six coordinates of a floating root (world-frame translation, then Euler ZYX angles).

Unlike Pinocchio's free flyer (quaternion, nq = 7, nv = 6), the symbolic model writes a
floating root as six explicit joints; ``v`` holds the coordinates' time derivatives
(the world-frame linear velocity and the Euler angle rates), singular at pitch = +-90 deg.
"""


def _bodies(spec: RobotSpec) -> tuple[list[_Body], dict[str, tuple[int, np.ndarray, np.ndarray]]]:
    """Moving bodies in Pinocchio order, and each link's (body, rotation, offset) in it."""
    bodies: list[_Body] = []
    where: dict[str, tuple[int, np.ndarray, np.ndarray]] = {}
    inert = {link.name: link.inertial for link in spec.links}

    def add_mass(body: int, R: np.ndarray, p: np.ndarray, link: str) -> None:
        i = inert[link]
        b = bodies[body]
        m, c, I = _merge(b.mass, b.com, b.inertia, i.mass, R @ np.asarray(i.com) + p, R @ i.matrix() @ R.T)
        bodies[body] = _Body(**{**b.__dict__, "mass": m, "com": c, "inertia": I})

    if spec.root is RootType.PLANAR:
        z3 = np.zeros(3)
        for name, jt, ax in (("root_x", JointType.PRISMATIC, (1, 0, 0)), ("root_z", JointType.PRISMATIC, (0, 0, 1)), ("root_pitch", JointType.REVOLUTE, (0, 1, 0))):
            bodies.append(_Body(name, jt, len(bodies) - 1, np.eye(3), z3, np.array(ax, float), 0.0, z3, np.zeros((3, 3)), 0.0))
        root_body = 2
    elif spec.root is RootType.FLOATING:  # Euler ZYX coordinates: R = Rz(yaw) Ry(pitch) Rx(roll), translations in the world frame
        z3 = np.zeros(3)
        for name, jt, ax in FLOATING_COORDINATES:
            bodies.append(_Body(name, jt, len(bodies) - 1, np.eye(3), z3, np.array(ax, float), 0.0, z3, np.zeros((3, 3)), 0.0))
        root_body = 5
    elif spec.root is RootType.FIXED:
        root_body = -1
    else:
        raise ModelError(f"robot {spec.name!r}: symbolic dynamics support fixed, planar and floating roots, not {spec.root.value}", element="root")
    where[spec.root_link] = (root_body, np.eye(3), np.zeros(3))
    if root_body >= 0:
        add_mass(root_body, np.eye(3), np.zeros(3), spec.root_link)
    for j in spec.ordered_joints():
        pb, pR, pp = where[j.parent]
        R0 = pR @ rpy_to_matrix(j.origin_rpy)
        p0 = pR @ np.asarray(j.origin_xyz, float) + pp
        if j.type is JointType.FIXED:
            where[j.child] = (pb, R0, p0)
            if pb >= 0:
                add_mass(pb, R0, p0, j.child)
            continue
        axis = np.asarray(j.axis, float)
        bodies.append(_Body(j.name, j.type, pb, R0, p0, axis / np.linalg.norm(axis), 0.0, np.zeros(3), np.zeros((3, 3)), float(j.armature)))
        where[j.child] = (len(bodies) - 1, np.eye(3), np.zeros(3))
        add_mass(len(bodies) - 1, np.eye(3), np.zeros(3), j.child)
    return bodies, where


@dataclass(frozen=True, eq=False)
class SymbolicModel:
    """CasADi dynamics and kinematics of one robot spec.

    Attributes:
        spec: the robot description.
        joint_names: names of the coordinates of ``q`` (Pinocchio order).
        rnea: ``Function(q, v, a) -> tau`` [N m or N], shapes (nq,) each.
        mass_matrix: ``Function(q) -> M`` (nq, nq) [kg m^2 ...].
        bias: ``Function(q, v) -> C + G``.
    """

    spec: RobotSpec
    joint_names: tuple[str, ...]
    bodies: tuple[_Body, ...]
    link_body: dict

    @property
    def nq(self) -> int:
        return len(self.bodies)

    def index(self, joint: str) -> int:
        """Index of ``joint`` in ``q``."""
        try:
            return self.joint_names.index(joint)
        except ValueError:
            raise ModelError(f"robot {self.spec.name!r} has no joint {joint!r}; joints: {', '.join(self.joint_names)}", element=joint) from None

    def _kinematics(self, q: ca.SX) -> list[tuple[ca.SX, ca.SX]]:
        """World rotation and origin of every body frame."""
        out: list[tuple[ca.SX, ca.SX]] = []
        for i, b in enumerate(self.bodies):
            Rp, pp = (ca.SX.eye(3), ca.SX.zeros(3)) if b.parent < 0 else out[b.parent]
            Rj, pj = self._joint_motion(b, q[i])
            out.append((Rp @ Rj, pp + Rp @ pj))
        return out

    @staticmethod
    def _joint_motion(b: _Body, qi: ca.SX) -> tuple[ca.SX, ca.SX]:
        """Rotation and position of the body frame in its parent body frame."""
        R0 = ca.SX(b.rot0)
        if b.jtype is JointType.REVOLUTE:
            return R0 @ _rotation(b.axis, qi), ca.SX(b.pos0)
        return R0, ca.SX(b.pos0) + R0 @ ca.SX(b.axis) * qi

    def rnea_expr(self, q: ca.SX, v: ca.SX, a: ca.SX, gravity: float = GRAVITY, scale: ca.SX | None = None) -> ca.SX:
        """Joint forces of the inverse dynamics (symbolic), body-frame Newton-Euler.

        Args:
            q, v, a: positions, velocities, accelerations, shape (nq,).
            gravity: [m/s^2] along -z.
            scale: optional per-body factor on mass and inertia, shape (nq,)
                (uniform density change of a body; e.g. a CasADi parameter).
        """
        n = self.nq
        w, dw, acc, R, r = [None] * n, [None] * n, [None] * n, [None] * n, [None] * n
        for i, b in enumerate(self.bodies):
            Ri, ri = self._joint_motion(b, q[i])
            R[i], r[i] = Ri, ri
            if b.parent < 0:
                wp, dwp, ap = ca.SX.zeros(3), ca.SX.zeros(3), ca.SX([0.0, 0.0, gravity])
            else:
                wp, dwp, ap = w[b.parent], dw[b.parent], acc[b.parent]
            z = ca.SX(b.axis)
            wi, dwi = Ri.T @ wp, Ri.T @ dwp
            ai = Ri.T @ (ca.cross(dwp, ri) + ca.cross(wp, ca.cross(wp, ri)) + ap)
            if b.jtype is JointType.REVOLUTE:
                dwi = dwi + ca.cross(wi, z * v[i]) + z * a[i]
                wi = wi + z * v[i]
            else:
                ai = ai + 2 * ca.cross(wi, z * v[i]) + z * a[i]
            w[i], dw[i], acc[i] = wi, dwi, ai
        f = [ca.SX.zeros(3) for _ in range(n)]
        t = [ca.SX.zeros(3) for _ in range(n)]
        tau = [None] * n
        for i in reversed(range(n)):
            b = self.bodies[i]
            c, I = ca.SX(b.com), ca.SX(b.inertia)
            k = 1.0 if scale is None else scale[i]
            F = k * b.mass * (acc[i] + ca.cross(dw[i], c) + ca.cross(w[i], ca.cross(w[i], c)))
            N = k * (I @ dw[i] + ca.cross(w[i], I @ w[i]))
            f[i] = f[i] + F
            t[i] = t[i] + N + ca.cross(c, F)
            z = ca.SX(b.axis)
            tau[i] = ca.dot(t[i] if b.jtype is JointType.REVOLUTE else f[i], z) + b.armature * a[i]
            if b.parent >= 0:
                fp = R[i] @ f[i]
                f[b.parent] = f[b.parent] + fp
                t[b.parent] = t[b.parent] + R[i] @ t[i] + ca.cross(r[i], fp)
        return ca.vertcat(*tau)

    def frame_position_expr(self, q: ca.SX, link: str, pos=(0.0, 0.0, 0.0)) -> ca.SX:
        """World position [m] of the point ``pos`` (link frame) of ``link``."""
        if link not in self.link_body:
            raise ModelError(f"robot {self.spec.name!r} has no link {link!r}", element=link)
        body, Rl, pl = self.link_body[link]
        local = ca.SX(Rl @ np.asarray(pos, float) + pl)
        if body < 0:
            return local
        Rw, pw = self._kinematics(q)[body]
        return pw + Rw @ local

    def frame_rotation_expr(self, q: ca.SX, link: str) -> ca.SX:
        """World rotation (3, 3) of ``link``'s frame."""
        if link not in self.link_body:
            raise ModelError(f"robot {self.spec.name!r} has no link {link!r}", element=link)
        body, Rl, _ = self.link_body[link]
        if body < 0:
            return ca.SX(Rl)
        return self._kinematics(q)[body][0] @ ca.SX(Rl)

    def com_expr(self, q: ca.SX, scale: ca.SX | None = None) -> ca.SX:
        """Whole-body centre of mass [m] (``scale``: as in :meth:`rnea_expr`)."""
        kin = self._kinematics(q)
        acc = ca.SX.zeros(3)
        for i, (b, (Rw, pw)) in enumerate(zip(self.bodies, kin)):
            if b.mass > 0:
                acc = acc + (1.0 if scale is None else scale[i]) * b.mass * (pw + Rw @ ca.SX(b.com))
        return acc / self.mass_expr(scale)

    def mass_expr(self, scale: ca.SX | None = None):
        """Total mass [kg] (``scale``: as in :meth:`rnea_expr`)."""
        return sum((1.0 if scale is None else scale[i]) * b.mass for i, b in enumerate(self.bodies) if b.mass > 0)

    def body_links(self) -> list[list[str]]:
        """Names of the links merged into each body."""
        out: list[list[str]] = [[] for _ in self.bodies]
        for link, (body, _, _) in self.link_body.items():
            if body >= 0:
                out[body].append(link)
        return out

    @cached_property
    def _sym(self) -> tuple[ca.SX, ca.SX, ca.SX]:
        return ca.SX.sym("q", self.nq), ca.SX.sym("v", self.nq), ca.SX.sym("a", self.nq)

    @cached_property
    def rnea(self) -> ca.Function:
        q, v, a = self._sym
        return ca.Function("rnea", [q, v, a], [self.rnea_expr(q, v, a)], ["q", "v", "a"], ["tau"])

    @cached_property
    def mass_matrix(self) -> ca.Function:
        q, v, a = self._sym
        M = ca.jacobian(self.rnea_expr(q, ca.SX.zeros(self.nq), a, gravity=0.0), a)
        return ca.Function("mass_matrix", [q], [ca.simplify(M)], ["q"], ["M"])

    @cached_property
    def bias(self) -> ca.Function:
        q, v, _ = self._sym
        return ca.Function("bias", [q, v], [self.rnea_expr(q, v, ca.SX.zeros(self.nq))], ["q", "v"], ["h"])

    def frame_position(self, link: str, pos=(0.0, 0.0, 0.0)) -> ca.Function:
        """``Function(q) -> p`` world position of a point on ``link`` [m]."""
        q = self._sym[0]
        return ca.Function("frame_position", [q], [self.frame_position_expr(q, link, pos)], ["q"], ["p"])

    def frame_jacobian(self, link: str, pos=(0.0, 0.0, 0.0)) -> ca.Function:
        """``Function(q) -> J`` (3, nq), the translational Jacobian of a point on ``link``."""
        q = self._sym[0]
        return ca.Function("frame_jacobian", [q], [ca.jacobian(self.frame_position_expr(q, link, pos), q)], ["q"], ["J"])


def build_symbolic_model(spec: RobotSpec) -> SymbolicModel:
    """Symbolic (CasADi) dynamics of ``spec``.

    Args:
        spec: a robot with a fixed, planar or floating root.

    Returns:
        The :class:`SymbolicModel`; its coordinates are ordered as in Pinocchio
        (a floating root as :data:`FLOATING_COORDINATES`).
    """
    bodies, where = _bodies(spec)
    return SymbolicModel(spec=spec, joint_names=tuple(b.joint for b in bodies), bodies=tuple(bodies), link_body=where)
