r"""The single-support model of a planar point-foot biped, derived from its spec.

The floating planar model (root ``root_x, root_z, root_pitch`` + joints, from
:mod:`bipedlab.dynamics.symbolic`) is reduced by pinning the left (stance)
foot at the origin: the reduced coordinates ``s = q[2:]`` are the torso pitch
and the joints, the root position follows as ``(x, z) = -g(s)``. With
:math:`\tau = \mathrm{RNEA}(q, \dot q, \ddot q)` of the floating model the
stance dynamics (B.1) are

.. math:: \tau_{2:} - B u + J_{xz}^T \tau_{0:2} = 0, \qquad f_c = \tau_{0:2},

where :math:`J_{xz} = \partial(x, z)/\partial s` and :math:`f_c` is the
ground force on the stance foot. The impact (B.7) uses the floating model's
mass matrix and the swing foot Jacobian. The legs swap roles by the
relabeling ``P`` (left <-> right joints), so the stance leg is always the
left one in the optimizer: support hip/knee = left, swing hip/knee = right.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from bipedlab.dynamics.symbolic import GRAVITY, SymbolicModel, build_symbolic_model
from bipedlab.exceptions import ModelError
from bipedlab.models.spec import RobotSpec, RootType

ROLES = ("support hip", "support knee", "swing hip", "swing knee")

# What a robot file must declare in its <model>.bipedlab.toml mapping to fit the planar model.
_FIT = ' (a robot file fits with root = "planar", [feet] with a left and a right point foot and mirrored [legs] in its .bipedlab.toml)'


@dataclass(frozen=True, eq=False)
class StanceModel:
    """Symbolic single-support model (left foot pinned) and impact map.

    Attributes:
        spec: the robot.
        full: the floating planar :class:`SymbolicModel`.
        names: reduced coordinates (torso pitch, then the joints), spec names.
        actuated: indices in ``s`` of the actuated joints (order of ``u``).
        relabel: (ns, ns) permutation swapping left and right.
        mass_kg: total mass [kg] at unit scale.
        scale: symbolic per-body mass scale (CasADi parameter of every expression);
            evaluate with :meth:`numeric` to substitute values.
    """

    spec: RobotSpec
    full: SymbolicModel
    names: tuple[str, ...]
    actuated: tuple[int, ...]
    relabel: np.ndarray
    mass_kg: float
    scale: ca.SX
    _stance: tuple
    _swing: tuple

    @property
    def ns(self) -> int:
        return len(self.names)

    @property
    def nu(self) -> int:
        return len(self.actuated)

    def root_xz(self, s: ca.SX) -> ca.SX:
        """Root (x, z) [m] with the stance foot at the origin."""
        p = self.full.frame_position_expr(ca.vertcat(0, 0, s), *self._stance)
        return -ca.vertcat(p[0], p[2])

    def full_q(self, s: ca.SX) -> ca.SX:
        return ca.vertcat(self.root_xz(s), s)

    def full_v(self, s: ca.SX, sd: ca.SX) -> ca.SX:
        return ca.vertcat(ca.jtimes(self.root_xz(s), s, sd), sd)

    def full_a(self, s: ca.SX, sd: ca.SX, sdd: ca.SX) -> ca.SX:
        vxz = ca.jtimes(self.root_xz(s), s, sd)
        axz = ca.jtimes(self.root_xz(s), s, sdd) + ca.jtimes(vxz, s, sd)
        return ca.vertcat(axz, sdd)

    def foot_xz(self, q: ca.SX, which: str) -> ca.SX:
        """(x, z) [m] of the ``"stance"`` or ``"swing"`` foot in full coordinates ``q``."""
        p = self.full.frame_position_expr(q, *(self._stance if which == "stance" else self._swing))
        return ca.vertcat(p[0], p[2])

    def dynamics(self, s: ca.SX, sd: ca.SX, sdd: ca.SX, u: ca.SX) -> tuple[ca.SX, ca.SX]:
        """(residual (ns,) [N m], contact force (fx, fz) [N]) of the stance dynamics."""
        tau = self.full.rnea_expr(self.full_q(s), self.full_v(s, sd), self.full_a(s, sd, sdd), scale=self.scale)
        Jxz = ca.jacobian(self.root_xz(s), s)
        Bu = ca.SX.zeros(self.ns)
        for k, i in enumerate(self.actuated):
            Bu[i] = u[k]
        return tau[2:] - Bu + Jxz.T @ tau[:2], tau[:2]

    def lifted_dynamics(self, s: ca.SX, sd: ca.SX, sdd: ca.SX, u: ca.SX, lift: ca.SX) -> tuple[ca.SX, ca.SX]:
        """The stance dynamics with the root motion and the contact force as extra unknowns.

        ``lift = (x, z, vx, vz, ax, az, fx, fz)``; returns (residual (ns + 8,), full q).
        Equivalent to :meth:`dynamics` (zero residual <=> the same motion and force),
        but its second derivatives are about half as expensive, which is what IPOPT's
        exact Hessian pays for at every iteration.
        """
        xz, vxz, axz, f = lift[0:2], lift[2:4], lift[4:6], lift[6:8]
        q, v, a = ca.vertcat(xz, s), ca.vertcat(vxz, sd), ca.vertcat(axz, sdd)
        tau = self.full.rnea_expr(q, v, a, scale=self.scale)
        r = self.root_xz(s)
        Jxz = ca.jacobian(r, s)
        Bu = ca.SX.zeros(self.ns)
        for k, i in enumerate(self.actuated):
            Bu[i] = u[k]
        kin = ca.vertcat(xz - r, vxz - Jxz @ sd, axz - Jxz @ sdd - ca.jtimes(Jxz @ sd, s, sd))
        return ca.vertcat(tau[:2] - f, tau[2:] - Bu + Jxz.T @ f, kin), q

    def impact(self, s: ca.SX, sd_minus: ca.SX, v_plus: ca.SX, impulse: ca.SX) -> ca.SX:
        """Impact equations (B.7), zero when ``v_plus`` (full, (nq,)) and ``impulse`` [N s] are right.

        ``M (v+ - v-) - J_sw^T impulse = 0`` and ``J_sw v+ = 0`` (perfectly inelastic).
        """
        q = self.full_q(s)
        v_minus = self.full_v(s, sd_minus)
        M = self.mass_matrix(q)
        J = self.foot_jacobian(q, "swing")
        return ca.vertcat(M @ (v_plus - v_minus) - J.T @ impulse, J @ v_plus)

    def foot_jacobian(self, q: ca.SX, which: str) -> ca.SX:
        """(2, nq) Jacobian of the foot's (x, z) in full coordinates, evaluated at ``q``."""
        qs = ca.SX.sym("q", self.full.nq)
        return ca.Function("J", [qs], [ca.jacobian(self.foot_xz(qs, which), qs)])(q)

    def mass_matrix(self, q: ca.SX) -> ca.SX:
        """Floating-model mass matrix at ``q`` (with the mass scale)."""
        qs, a = ca.SX.sym("q", self.full.nq), ca.SX.sym("a", self.full.nq)
        M = ca.jacobian(self.full.rnea_expr(qs, ca.SX.zeros(self.full.nq), a, gravity=0.0, scale=self.scale), a)
        return ca.Function("M", [qs, self.scale], [M])(q, self.scale)

    @property
    def mass(self):
        """Total mass [kg] as an expression of the scale."""
        return self.full.mass_expr(self.scale)

    def numeric(self, expr, scale: np.ndarray) -> ca.SX:
        """``expr`` with the mass scale replaced by numbers."""
        return ca.substitute(expr, self.scale, ca.DM(scale))

    def mass_scale(self, extra_kg: dict[str, float]) -> np.ndarray | None:
        """Per-body scale adding ``extra_kg`` to links; None if a body merges several links."""
        scale = np.ones(self.full.nq)
        masses = {link.name: link.inertial.mass for link in self.spec.links}
        for i, links in enumerate(self.full.body_links()):
            dm = sum(extra_kg.get(name, 0.0) for name in links)
            if dm == 0.0:
                continue
            if len(links) != 1:
                return None
            scale[i] = (masses[links[0]] + dm) / masses[links[0]]
        return scale

    def com_xz(self, s: ca.SX) -> ca.SX:
        c = self.full.com_expr(self.full_q(s), self.scale)
        return ca.vertcat(c[0], c[2])

    def link_pitch(self, s: ca.SX) -> ca.SX:
        """Absolute pitch of every moving body [rad] (sum of revolute angles from the root)."""
        out = []
        angle = {}
        for i, b in enumerate(self.full.bodies):
            base = angle.get(b.parent, 0.0)
            if b.jtype.value == "revolute":
                base = base + ca.vertcat(0, 0, s)[i] * float(b.axis[1])
            angle[i] = base
            if b.mass > 0:
                out.append(base)
        return ca.vertcat(*out)

    @property
    def gravity(self) -> float:
        return GRAVITY


def build_stance_model(spec: RobotSpec) -> StanceModel:
    """Reduce a planar biped spec to its left-stance model.

    Raises:
        ModelError: not a planar root, not two point feet, or legs that do not mirror.
    """
    if spec.root is not RootType.PLANAR:
        raise ModelError(f"robot {spec.name!r}: gait optimization needs a planar root, not {spec.root.value}{_FIT}", element="root")
    sides = {f.side: f for f in spec.feet}
    if set(sides) != {"left", "right"} or not all(f.is_point for f in spec.feet):
        raise ModelError(f"robot {spec.name!r}: gait optimization needs a left and a right point foot{_FIT}", element="feet")
    legs = {k: tuple(v) for k, v in spec.legs.items()}
    if set(legs) != {"left", "right"} or len(legs["left"]) != len(legs["right"]):
        raise ModelError(f"robot {spec.name!r}: spec.legs must name mirrored left and right joints{_FIT}", element="legs")
    full = build_symbolic_model(spec)
    names = full.joint_names[2:]
    P = np.eye(len(names))
    for a, b in zip(legs["left"], legs["right"]):
        ia, ib = names.index(a), names.index(b)
        P[[ia, ib]] = P[[ib, ia]]
    actuated = tuple(i for i, n in enumerate(names) if n != "root_pitch" and spec.joint(n).actuated)
    order = legs["left"] + legs["right"]
    actuated = tuple(sorted(actuated, key=lambda i: order.index(names[i]) if names[i] in order else len(order) + i))
    return StanceModel(
        spec=spec,
        full=full,
        names=names,
        actuated=actuated,
        relabel=P,
        mass_kg=spec.mass,
        scale=ca.SX.sym("mass_scale", full.nq),
        _stance=(sides["left"].link, sides["left"].pos),
        _swing=(sides["right"].link, sides["right"].pos),
    )
