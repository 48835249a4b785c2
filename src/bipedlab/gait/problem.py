"""Building the gait NLP: :func:`build_gait` -> :class:`GaitProblem`.

The solver of one problem structure (robot masses, nodes, collocation, which
constraint and cost groups exist) is built once per process and reused: the
options that vary in sweeps (speed, step time, P_W, friction, clearance, cost
weights, motor lines, bounds) only change parameters and bounds.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from bipedlab.exceptions import ConfigError
from bipedlab.gait import guess as _guess
from bipedlab.gait.options import Cost, GaitOptions
from bipedlab.gait.stance_model import StanceModel, build_stance_model
from bipedlab.gait.transcription import Layout, Structure, _point_functions, transcribe
from bipedlab.models import load_robot
from bipedlab.models.spec import Inertial, Link, RobotSpec

IPOPT_OPTIONS = {
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "ipopt.tol": 1e-6,
    "ipopt.constr_viol_tol": 1e-6,
    "ipopt.max_iter": 1000,
    "ipopt.linear_solver": "mumps",
    "print_time": False,
}


@dataclass(frozen=True, eq=False)
class Compiled:
    """A built solver for one :class:`Structure` and its layout."""

    model: StanceModel
    structure: Structure
    layout: Layout
    solver: ca.Function
    g_function: ca.Function
    point: ca.Function
    nlp: dict
    lbg: np.ndarray
    ubg: np.ndarray
    build_time_s: float


@dataclass(frozen=True, eq=False)
class GaitProblem:
    """One built gait problem (inspect it, then :func:`solve_gait` it).

    Attributes:
        options: the options it was built from.
        spec: the robot (with ``link_mass_add_kg`` applied).
        compiled: the shared solver and layout.
        p: parameter vector.
        lbx, ubx, lbg, ubg: variable and constraint bounds.
        x0: the automatic initial guess.
        build_time_s: symbolic build time [s] (0 when the solver came from the cache).
        mass_scale: per-body mass/inertia factors (``link_mass_add_kg``), a parameter
            of the shared solver, so co-design sweeps do not rebuild it.
    """

    options: GaitOptions
    spec: RobotSpec
    compiled: Compiled
    p: np.ndarray
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    x0: np.ndarray
    build_time_s: float
    mass_scale: np.ndarray

    @property
    def layout(self) -> Layout:
        return self.compiled.layout

    @property
    def model(self) -> StanceModel:
        return self.compiled.model

    def step_time(self, x: np.ndarray) -> float:
        """The step time T [s] of the decision vector ``x`` (a variable, or the fixed parameter)."""
        lay = self.layout
        return float(lay.take(x, "T")[0]) if "T" in lay.blocks else float(self.p[lay.params["step_time"][0]])


_CACHE: dict[tuple, Compiled] = {}


def _spec_with_masses(spec: RobotSpec, extra: dict[str, float]) -> RobotSpec:
    names = {link.name for link in spec.links}
    for link in extra:
        if link not in names:
            raise ConfigError(f"link_mass_add_kg: robot {spec.name!r} has no link {link!r}; links: {', '.join(sorted(names))}", field="link_mass_add_kg")
    if not any(extra.values()):
        return spec
    links = []
    for link in spec.links:
        dm = extra.get(link.name, 0.0)
        i = link.inertial
        k = (i.mass + dm) / i.mass
        if k <= 0:
            raise ConfigError(f"link_mass_add_kg[{link.name!r}] leaves a mass <= 0", field="link_mass_add_kg")
        links.append(Link(name=link.name, geoms=link.geoms, inertial=Inertial(mass=i.mass * k, com=i.com, inertia=tuple(x * k for x in i.inertia))))
    return dataclasses.replace(spec, links=tuple(links))


def structure_of(options: GaitOptions) -> Structure:
    """The problem structure implied by ``options``."""
    b = options.bounds
    return Structure(
        nodes=options.nodes,
        collocation=options.collocation,
        free_time=options.step_time_s is None and options.step_length_m is None,
        costs=tuple(c for c in Cost if options.cost_weights.get(c, 0.0) > 0),
        motor_lines=bool(options.motor_lines),
        torque_rate=b.torque_rate_nm_s is not None,
        absolute_angle=b.absolute_angle_rad is not None,
        periodic_contact_force=options.periodic_contact_force,
        impact_lift_off=options.impact_lift_off,
    )


def _key(spec: RobotSpec, st: Structure) -> tuple:
    """Everything of the spec the compiled solver depends on (two files may share a name)."""
    legs = tuple(sorted((side, tuple(joints)) for side, joints in spec.legs.items()))
    return (spec.name, spec.root, tuple((link.name, link.inertial) for link in spec.links), tuple(spec.joints), spec.feet, legs, st)


def compile_structure(spec: RobotSpec, st: Structure, *, probe_only: bool = False) -> Compiled | None:
    """Build (or fetch from the in-process cache) the solver of ``st`` for ``spec``.

    With ``probe_only`` return the cached one or None, never build.
    """
    key = _key(spec, st)
    hit = _CACHE.get(key)
    if hit is not None or probe_only:
        return hit
    t0 = time.perf_counter()
    model = build_stance_model(spec)
    nlp, layout, lbg, ubg = transcribe(model, st)
    solver = ca.nlpsol("gait", "ipopt", nlp, IPOPT_OPTIONS)
    g_fun = ca.Function("g", [nlp["x"], nlp["p"]], [nlp["g"], nlp["f"]])
    compiled = Compiled(model, st, layout, solver, g_fun, _point_functions(model), nlp, lbg, ubg, time.perf_counter() - t0)
    _CACHE[key] = compiled
    return compiled


def build_gait(options: GaitOptions) -> GaitProblem:
    """Build the direct-collocation problem of one periodic step.

    Args:
        options: the :class:`GaitOptions`.

    Returns:
        The :class:`GaitProblem` with bounds, parameters and the automatic guess.

    Raises:
        ConfigError: unknown robot, link or joint names in the options.
        ModelError: a missing or malformed robot file, or a robot that is not a
            planar point-foot biped with mirrored legs.
    """
    base = load_robot(options.robot)
    extra = dict(options.link_mass_add_kg)
    spec = _spec_with_masses(base, extra)
    st = structure_of(options)
    compiled = compile_structure(base, st, probe_only=True)
    stance = compiled.model if compiled is not None else build_stance_model(base)
    scale, model_spec = stance.mass_scale(extra), base
    if scale is None:  # a body merges several links: rebuild with the new masses (unit scale, as mass_scale's)
        model_spec, scale = spec, np.ones(stance.full.nq)
    cached = _key(model_spec, st) in _CACHE
    compiled = compile_structure(model_spec, st)
    m = compiled.model
    for joint in list(options.motor_lines) + list(options.joule_coefficients) + list(options.bounds.joint_position_rad):
        if joint not in m.names:
            raise ConfigError(f"unknown joint {joint!r} for robot {spec.name!r}; joints: {', '.join(m.names[1:])}", field="joint")
    lbx, ubx = _variable_bounds(options, m, compiled.layout)
    step_time = _step_time(options, m)
    p = _parameters(options, m, compiled.layout, step_time, scale)
    lbg, ubg = _constraint_bounds(options, m, compiled)
    x0 = _initial_guess(options, m, compiled.layout, step_time, lbx, ubx, scale)
    return GaitProblem(options, spec, compiled, p, lbx, ubx, lbg, ubg, x0, 0.0 if cached else compiled.build_time_s, scale)


def _step_time(options: GaitOptions, m: StanceModel) -> float:
    if options.step_time_s is not None:
        return options.step_time_s
    if options.step_length_m is not None:
        return options.step_length_m / options.speed_m_s
    lo, hi = options.bounds.step_time_s
    return float(np.clip(_guess.STEP_PER_LEG * _guess.leg_length(m) / options.speed_m_s, lo, hi))


def _joint_limits(options: GaitOptions, m: StanceModel) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = np.empty(m.ns), np.empty(m.ns)
    for i, n in enumerate(m.names):
        if n == "root_pitch":
            lo[i], hi[i] = options.bounds.torso_pitch_rad
        else:
            j = m.spec.joint(n)
            lo[i], hi[i] = options.bounds.joint_position_rad.get(n, (j.lower, j.upper))
    return lo, hi


def _variable_bounds(options: GaitOptions, m: StanceModel, layout: Layout) -> tuple[np.ndarray, np.ndarray]:
    b = options.bounds
    lbx, ubx = np.full(layout.nw, -np.inf), np.full(layout.nw, np.inf)
    qlo, qhi = _joint_limits(options, m)
    vel = np.array([b.joint_velocity_rad_s or (m.spec.joint(n).velocity_limit if n != "root_pitch" else 20.0) for n in m.names])
    tau = np.array([b.torque_nm or m.spec.joint(m.names[i]).effort_limit for i in m.actuated])
    for name, lo, hi in (("s", qlo, qhi), ("sd", -vel, vel), ("u", -tau, tau), ("s_mid", qlo, qhi), ("sd_mid", -vel, vel), ("u_mid", -tau, tau)):
        if name in layout.blocks:
            off, shape = layout.blocks[name]
            n = int(np.prod(shape))
            lbx[off : off + n] = np.tile(lo, shape[1])
            ubx[off : off + n] = np.tile(hi, shape[1])
    if "T" in layout.blocks:
        off, _ = layout.blocks["T"]
        lbx[off], ubx[off] = b.step_time_s
    return lbx, ubx


def _parameters(options: GaitOptions, m: StanceModel, layout: Layout, step_time: float, scale: np.ndarray) -> np.ndarray:
    p = np.zeros(layout.np_)

    def put(name, value):
        off, n = layout.params[name]
        p[off : off + n] = value

    b = options.bounds
    put("speed", options.speed_m_s)
    put("step_time", step_time)
    put("mu", options.mu)
    put("clearance", options.clearance_m)
    put("torque_rate", b.torque_rate_nm_s or 0.0)
    put("abs_angle", b.absolute_angle_rad or 0.0)
    for c in Cost:
        put(f"w_{c.name.lower()}", options.cost_weights.get(c, 0.0))
    act = [m.names[i] for i in m.actuated]
    put("joule", [options.joule_coefficients.get(n, 1.0) for n in act])
    put("mass_scale", scale)
    put("motor_slope", [options.motor_lines[n][0] / options.motor_lines[n][1] if n in options.motor_lines else 0.0 for n in act])
    return p


def _constraint_bounds(options: GaitOptions, m: StanceModel, c: Compiled) -> tuple[np.ndarray, np.ndarray]:
    lbg, ubg = c.lbg.copy(), c.ubg.copy()
    pw = options.power_w if options.power_w is not None else np.inf
    for off, n in c.layout.groups.get("power", []):
        lbg[off : off + n], ubg[off : off + n] = -pw, pw
    act = [m.names[i] for i in m.actuated]
    stall = np.array([options.motor_lines[n][0] if n in options.motor_lines else np.inf for n in act])
    for off, n in c.layout.groups.get("motor_line", []):
        ubg[off : off + n] = np.tile(stall, n // len(act))
    return lbg, ubg


def _initial_guess(options: GaitOptions, m: StanceModel, layout: Layout, step_time: float, lbx, ubx, scale: np.ndarray) -> np.ndarray:
    qlo, qhi = _joint_limits(options, m)
    s_end = _guess.end_pose(m, options.speed_m_s * step_time, qlo, qhi)
    n = options.nodes
    x0 = np.zeros(layout.nw)

    def put(name, arr):
        off, shape = layout.blocks[name]
        x0[off : off + int(np.prod(shape))] = np.asarray(arr, float).ravel(order="F")

    t, s, sd, sdd = _guess.guess_motion(m, s_end, step_time, 2 * n - 1)
    u, v_plus, impulse = _guess.guess_torques_and_impact(m, s[::2], sd[::2], sdd[::2], scale)
    for name, arr in (("s", s[::2]), ("sd", sd[::2]), ("sdd", sdd[::2]), ("u", u)):
        put(name, arr.T)
    if "s_mid" in layout.blocks:
        um = 0.5 * (u[:-1] + u[1:])
        for name, arr in (("s_mid", s[1::2]), ("sd_mid", sd[1::2]), ("sdd_mid", sdd[1::2]), ("u_mid", um)):
            put(name, arr.T)
    act = list(m.actuated)
    if "lift" in layout.blocks:
        put("lift", _guess.lift_values(m, s[::2], sd[::2], sdd[::2], u, scale).T)
    if "lift_mid" in layout.blocks:
        put("lift_mid", _guess.lift_values(m, s[1::2], sd[1::2], sdd[1::2], 0.5 * (u[:-1] + u[1:]), scale).T)
    if "abs_power" in layout.blocks:
        put("abs_power", np.abs(u * sd[::2][:, act]).T)
    if "abs_power_mid" in layout.blocks:
        put("abs_power_mid", np.abs(0.5 * (u[:-1] + u[1:]) * sd[1::2][:, act]).T)
    if "T" in layout.blocks:
        put("T", step_time)
    put("v_plus", v_plus)
    put("impulse", impulse)
    return np.clip(x0, lbx, ubx)
