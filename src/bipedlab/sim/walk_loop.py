"""The simulation loop of a walk: plant, sensors, controller at 1 kHz, disturbances, logging, video.

``sim`` owns the loop: it steps MuJoCo, reads the sensors through
:class:`~bipedlab.sim.sensors.SensorReader`, hands them to the
:class:`~bipedlab.walking.controller.WalkingController` and applies its
torques. The plant's true state is read only for the log, the fall check and
the estimation error.
"""

from __future__ import annotations

import math
import os

os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen video; must precede the first `import mujoco`

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from bipedlab.balance import SupportPolygon, signed_distance, support_polygon
from bipedlab.dynamics.pinocchio_model import build_model
from bipedlab.exceptions import BipedlabError, ConfigError, NumericalError
from bipedlab.interrupts import deferred
from bipedlab.models import load_robot
from bipedlab.sim.contacts import contact_cop
from bipedlab.sim.plant import Plant, build_plant
from bipedlab.sim.sensors import Push, SensorNoise, SensorReader
from bipedlab.walking.controller import GainParams, WalkCommand, WalkingController, WalkStatus
from bipedlab.walking.equilibrium import zmp
from bipedlab.walking.params import WalkParams
from bipedlab.walking.pattern import Phase

LOG_DT = 0.01  # s
TIME_TOL_S = 1e-9  # a tick at t >= t_due - TIME_TOL_S is the one due (log, video; the compiled tick's stops too)
BACKENDS = ("auto", "native", "python")
_add = np.add.reduce
FALL_TILT_RAD = 0.6
FALL_HEIGHT_FRACTION = 0.6


@dataclass(frozen=True, kw_only=True)
class WalkSetup:
    """What to simulate.

    Attributes:
        robot: built-in robot name.
        params: walking parameters.
        noise: sensor errors.
        pushes: disturbance forces on the trunk.
        mass_error: relative link-mass error of the plant, drawn per link in [-mass_error, mass_error].
        seed: seed of the noise and the mass errors.
        video_fps: frames per second of the video, 0 for none.
        video_size: (width, height) [px].
        gains: controller gains (knee controller choice included); None = defaults.
        backend: the 1 kHz tick: "native" (compiled, :mod:`bipedlab.native`), "python"
            (:class:`~bipedlab.walking.WalkingController.step`), or "auto" (native when it is
            built and supports the walk, else Python).
    """

    robot: str = "theta"
    params: WalkParams = field(default_factory=WalkParams)
    noise: SensorNoise = field(default_factory=SensorNoise)
    pushes: tuple[Push, ...] = ()
    mass_error: float = 0.0
    seed: int = 0
    video_fps: int = 0
    video_size: tuple[int, int] = (640, 480)
    gains: GainParams | None = None
    backend: str = "auto"

    def __post_init__(self) -> None:
        if self.backend not in BACKENDS:
            raise ConfigError(f"`backend` must be one of {', '.join(BACKENDS)}, got {self.backend!r}", field="backend")
        if not 0.0 <= self.mass_error < 0.5:
            raise ConfigError(f"`mass_error` must be in the range [0, 0.5), got {self.mass_error}", field="mass_error")
        if self.video_fps < 0:
            raise ConfigError(f"`video_fps` must be >= 0, got {self.video_fps}", field="video_fps")


@dataclass
class WalkOutcome:
    """The result of a simulated walk.

    Attributes:
        fell: whether the robot fell. fall_time_s, cause: when and why (None if not).
        steps_completed: touch-downs of the swing foot.
        duration_s: simulated time [s].
        log: time series at 100 Hz (name -> array, time along axis 0).
        frames: video frames (H, W, 3) uint8.
        energy_j: mechanical work of the joint torques, sum of |tau * omega| dt [J].
        mass_kg: plant mass [kg].
        interrupted: the run was stopped by Ctrl-C; everything up to then is kept.
        backend: which tick ran the walk: "native" (compiled) or "python".
    """

    fell: bool
    fall_time_s: float | None
    cause: str | None
    steps_completed: int
    duration_s: float
    log: dict[str, np.ndarray]
    frames: list[np.ndarray]
    energy_j: float
    mass_kg: float
    interrupted: bool = False
    backend: str = "python"


def make_plant(setup: WalkSetup) -> Plant:
    """The plant of ``setup`` (with its seeded link-mass errors)."""
    plant = build_plant(load_robot(setup.robot))
    if setup.mass_error:
        rng = np.random.default_rng(setup.seed + 7919)
        m = plant.model
        scale = 1.0 + rng.uniform(-setup.mass_error, setup.mass_error, m.nbody)
        scale[0] = 1.0
        m.body_mass[:] *= scale
        m.body_inertia[:] *= scale[:, None]
    return plant


def initial_state(plant: Plant, controller: WalkingController, data: mujoco.MjData) -> None:
    """Put the plant in the controller's start pose, soles on the floor."""
    pos, legs = controller.standing_pose()
    data.qpos[:] = plant.model.key_qpos[0]
    data.qpos[:3] = pos
    data.qpos[3:7] = (1.0, 0.0, 0.0, 0.0)
    gap = controller.gains.knee.gap
    for name, val in zip(controller.legs.leg_joints, legs):
        if name + "_gap" in plant.joint_qpos_index:
            data.qpos[plant.joint_qpos_index[name]] = val - gap
            data.qpos[plant.joint_qpos_index[name + "_gap"]] = gap
        else:
            data.qpos[plant.joint_qpos_index[name]] = val
    data.qvel[:] = 0.0
    mujoco.mj_forward(plant.model, data)


_LOG_COLUMNS = (
    "t", "phase", "step", "base_pos_true", "_R_true", "base_pos_est", "_R_est", "posture_valid", "com_true",
    "com_ref", "zmp_ref", "zmp", "cop_left", "cop_right", "fz", "zmp_margin", "cop_true", "feet", "support",
    "knee_modes", "torque", "qpos",
)


class _Logger:
    """The 100 Hz log: one tuple of raw copies per row in the loop; columns and angles once at the end.

    Appending a whole row at once keeps rows complete when a Ctrl-C stops the loop; the
    trunk attitudes (roll, pitch, yaw) and the posture error are computed in :meth:`arrays`,
    vectorized, from the rotation matrices logged raw.
    """

    def __init__(self) -> None:
        self.rows: list[tuple] = []

    def add(self, row: tuple) -> None:
        self.rows.append(row)

    def arrays(self) -> dict[str, np.ndarray]:
        """Column name -> array (time along axis 0)."""
        cols = zip(*self.rows) if self.rows else [()] * len(_LOG_COLUMNS)
        out = {k: np.array(v) for k, v in zip(_LOG_COLUMNS, cols)}
        R_true, R_est = out.pop("_R_true").reshape(-1, 3, 3), out.pop("_R_est").reshape(-1, 3, 3)
        out["base_rpy_true"], out["base_rpy_est"] = _rpy(R_true), _rpy(R_est)
        out["posture_error_rad"] = _rot_angle(R_true, R_est)
        return out


def _rpy(R: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw [rad] (Z-Y-X) of rotation matrices ``R`` (..., 3, 3) -> (..., 3)."""
    R = np.asarray(R, float)
    return np.stack([np.arctan2(R[..., 2, 1], R[..., 2, 2]), -np.arcsin(np.clip(R[..., 2, 0], -1, 1)), np.arctan2(R[..., 1, 0], R[..., 0, 0])], axis=-1)


def _tilt(R: np.ndarray) -> float:
    return float(np.arccos(np.clip(R[2, 2], -1.0, 1.0)))


def _rot_angle(Ra: np.ndarray, Rb: np.ndarray) -> np.ndarray:
    """Angle [rad] of the relative rotation between rotation matrices ``Ra`` and ``Rb`` (..., 3, 3).

    ``2 asin(|Ra - Rb|_F / sqrt(8))``: exact for rotations (|R - I|_F^2 = 8 sin^2(angle/2)) and,
    unlike ``acos((trace - 1)/2)``, accurate at the small angles of a posture estimate.
    """
    d = np.asarray(Ra, float) - np.asarray(Rb, float)
    return 2.0 * np.arcsin(np.clip(np.sqrt(np.einsum("...ij,...ij->...", d, d) / 8.0), 0.0, 1.0))


@dataclass
class WalkSim:
    """A walk ready to run: plant, its data in the start pose, sensors and controller (see :func:`build_walk`)."""

    plant: Plant
    data: mujoco.MjData
    reader: SensorReader
    controller: WalkingController


def build_walk(setup: WalkSetup) -> WalkSim:
    """Plant, sensors and controller of ``setup``, the plant in the controller's start pose.

    Raises:
        ConfigError: the robot does not fit the walk (no trunk named ``torso``, missing foot F/T or
            joint sensors, legs that cannot stand at the walking CoM height).
        ModelError: an unknown or malformed robot (file).
    """
    spec = load_robot(setup.robot)
    plant = make_plant(setup)
    m = plant.model
    trunk = spec.trunk or spec.root_link  # the trunk the robot's mapping or detection names
    if mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, trunk) < 0:
        raise ConfigError(f"robot {spec.name!r}: its trunk {trunk!r} is not a body of the plant; the walk needs one (fall check, logs)", field="robot")
    for push in setup.pushes:
        if mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, push.body) < 0:
            raise ConfigError(f"push body {push.body!r} is not a body of robot {spec.name!r}", field="pushes")
    data = mujoco.MjData(m)
    reader = SensorReader(plant, setup.noise, np.random.default_rng(setup.seed))
    actuators = [m.actuator(i).name for i in range(m.nu)]
    ctrl = WalkingController(build_model(spec), setup.params, joint_names=reader.joint_names, actuator_names=actuators, gains=setup.gains)
    initial_state(plant, ctrl, data)
    ctrl.reset(0.0)
    return WalkSim(plant, data, reader, ctrl)


def run_walk(setup: WalkSetup, *, progress: Callable[[float, float], None] | None = None, max_time_s: float | None = None, video_path=None) -> WalkOutcome:
    """Simulate the walk of ``setup``; a fall ends the run early (never raises for a fall).

    A Ctrl-C (KeyboardInterrupt) ends the run too: the outcome up to then is returned with
    ``interrupted=True`` (and the video streamed so far is closed properly).

    The 1 kHz tick runs compiled (:mod:`bipedlab.native`) or in Python, as ``setup.backend``
    says; the two run the same control law (tests/native compares them).

    Args:
        setup: what to simulate.
        progress: called as ``progress(t, t_planned)`` about every 0.1 s of simulated time.
        max_time_s: stop after this simulated time [s] (default: the planned walk + 2 s).
        video_path: stream the video (``setup.video_fps`` > 0) to this .mp4 instead of keeping the frames.

    Raises:
        ConfigError: ``backend="native"`` and the compiled tick cannot run this walk.
    """
    sim = build_walk(setup)
    plant, data, reader, ctrl = sim.plant, sim.data, sim.reader, sim.controller
    m = plant.model
    t_plan = _planned_duration(setup.params)
    t_max = max_time_s if max_time_s is not None else t_plan + 2.0
    renderer, cam, frames = _video_setup(plant, setup)
    writer = video_tmp = None
    if renderer is not None and video_path is not None:
        import imageio.v2 as imageio

        video_tmp = _temporary_name(video_path)  # renamed to video_path once the video is closed (atomic)
        writer = imageio.get_writer(video_tmp, fps=setup.video_fps, codec="libx264", quality=7, macro_block_size=8)
    loop = loop_constants(sim)
    dof, torso = loop["dof"], loop["torso"]
    fallen = FallCheck(trunk=torso, z_fall=loop["z_fall"], cos_fall=loop["cos_fall"])  # the compiled tick gets the same limits
    feet_sites = plant.sole_sites
    dt = m.opt.timestep
    n = int(round(t_max / dt))
    native = _native_tick(setup, sim, **loop)
    xmat, ctrl_in = data.xmat, data.ctrl
    power = np.zeros(m.nu)
    log, energy, steps, prev_phase = _Logger(), 0.0, 0, Phase.STAND
    fell, fall_t, cause, interrupted = False, None, None, False
    next_log, next_frame, next_prog = 0.0, 0.0, 0.0
    zmp_out_since = None

    def after_tick(t: float, cmd: WalkCommand) -> bool:
        """Log, video, progress and the fall check after the tick at ``t``; True ends the walk."""
        nonlocal next_log, next_frame, next_prog, zmp_out_since, fell, fall_t, cause
        if t >= next_log - TIME_TOL_S:
            margin = _margin(data, feet_sites, cmd, plant)
            zmp_out_since = (zmp_out_since if zmp_out_since is not None else t) if margin < 0 else None
            _log_row(log, t, data, torso, xmat[torso].reshape(3, 3), cmd, margin, _true_cop(plant, data))
            next_log += LOG_DT
        if renderer is not None and t >= next_frame - TIME_TOL_S:
            renderer.update_scene(data, cam)
            frame = renderer.render()
            if writer is not None:
                writer.append_data(frame)
            else:
                frames.append(frame.copy())
            next_frame += 1.0 / setup.video_fps
        if progress is not None and t >= next_prog:
            progress(t, t_plan)
            next_prog += 0.1
        if fallen(data):
            fell, fall_t = True, t
            cause = fall_cause(data, torso)
            if zmp_out_since is not None:
                cause += f"; the measured ZMP had left the support polygon at t = {zmp_out_since:.2f} s"
            return True
        return cmd.status is WalkStatus.DONE

    try:
        if native is not None:  # compiled ticks between the points where the loop must look
            left = n
            while left > 0:
                t_stop = min(next_log, next_frame if renderer is not None else math.inf, next_prog if progress is not None else math.inf)
                stop, done = native.run(m, data, t_stop, left)
                if stop == native.STOP_NONFINITE:
                    raise _nonfinite(native.tick.tick_time, native.command())
                left -= done
                if after_tick(native.tick.tick_time, native.command()):
                    break
        else:
            for _ in range(n):
                t = float(data.time)
                if setup.pushes:
                    data.xfrc_applied[:] = 0.0
                    for push in setup.pushes:
                        push.apply(m, data)
                cmd = ctrl.step(t, reader.read(data))
                if not math.isfinite(_add(cmd.torque)):
                    raise _nonfinite(t, cmd)
                ctrl_in[:] = cmd.torque
                if prev_phase is Phase.SINGLE and cmd.phase is not Phase.SINGLE:
                    steps += 1
                prev_phase = cmd.phase
                mujoco.mj_step(m, data)
                np.multiply(ctrl_in, data.qvel[dof], out=power)
                energy += float(_add(np.abs(power, out=power))) * dt  # ndarray.sum without its Python wrapper
                if after_tick(t, cmd):
                    break
    except KeyboardInterrupt:
        interrupted = True
    except BaseException:
        _close_video(renderer, writer, video_tmp, None)
        raise
    interrupted = _close_video(renderer, writer, video_tmp, video_path) or interrupted
    if native is not None:
        steps, energy = native.steps, native.energy_j
    return WalkOutcome(fell, fall_t, cause, steps, float(data.time), log.arrays(), frames, energy, float(m.body_mass.sum()), interrupted,
                       "native" if native is not None else "python")


def _temporary_name(path) -> Path:
    p = Path(path)
    return p.with_name(f".{p.stem}.tmp{os.getpid()}{p.suffix}")


def _close_video(renderer, writer, tmp, path) -> bool:
    """Close the renderer and the video; rename the finished video to ``path`` (None: drop it).

    The close and the rename hold interrupting signals (:func:`bipedlab.interrupts.deferred`), so a
    second Ctrl-C cannot leave half a file; a signal held there is returned as True (interrupted).
    """
    if renderer is not None:
        renderer.close()
    if writer is None:
        return False
    try:
        with deferred():
            writer.close()
            if path is not None:
                os.replace(tmp, path)
            else:
                Path(tmp).unlink(missing_ok=True)
    except KeyboardInterrupt:
        return True
    return False


def _nonfinite(t: float, cmd: WalkCommand) -> NumericalError:
    """The error that stops a walk whose controller commanded a NaN or infinite torque at ``t`` [s]."""
    refs = [name for name, x in (("CoM reference", cmd.com_ref), ("ZMP reference", cmd.zmp_ref)) if not np.all(np.isfinite(x))]
    why = f" (its {' and '.join(refs)} too)" if refs else ""
    return NumericalError(f"the walking controller commanded a non-finite torque at t = {t:.3f} s{why}; the walk stopped there", keys=["torque"])


def loop_constants(sim: WalkSim) -> dict:
    """What the loop needs of the plant, in the start pose of ``sim``: ``dof`` (qvel index of each
    actuator's joint), ``torso`` (body id), the fall limits ``z_fall`` [m] and ``cos_fall``, and the
    time tolerance ``time_tol_s`` [s] of the loop's due times."""
    m = sim.plant.model
    torso = m.body(sim.plant.spec.trunk or sim.plant.spec.root_link).id
    fall = FallCheck.at_start(sim.data, torso)
    return {
        "dof": np.array([int(m.jnt_dofadr[m.actuator_trnid[i, 0]]) for i in range(m.nu)]), "torso": torso,
        "z_fall": fall.z_fall, "cos_fall": fall.cos_fall, "time_tol_s": TIME_TOL_S,
    }


def tick_backend(setup: WalkSetup, sim: WalkSim) -> str:
    """The tick ``run_walk`` will use for ``setup``: "native" or "python".

    Raises:
        ConfigError: ``backend="native"`` and the compiled tick cannot run this walk (the reason named).
    """
    if setup.backend == "python":
        return "python"
    from bipedlab.native.walk import unsupported

    why = unsupported(sim.controller)
    if why is None:
        return "native"
    if setup.backend == "native":
        raise ConfigError(f"backend 'native': {why}", field="backend")
    return "python"


def _native_tick(setup: WalkSetup, sim: WalkSim, **kw):
    """The compiled tick for ``setup.backend`` ("auto": when it can run this walk), or None for the Python one."""
    if tick_backend(setup, sim) == "python":
        return None
    from bipedlab.native.walk import NativeWalk

    return NativeWalk(sim.controller, sim.reader, sim.plant, pushes=setup.pushes, **kw)


_DIVERGENCE_WARNINGS = [int(w) for w in (mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQVEL, mujoco.mjtWarning.mjWARN_BADQPOS)]


@dataclass(frozen=True, kw_only=True)
class FallCheck:
    """The walks' fall check, one for the thesis, DCM and gait-library walks: the trunk tilted more than
    ``FALL_TILT_RAD`` (its z axis' vertical component below ``cos_fall``), its height above the floor below
    ``z_fall``, a non-finite state, or MuJoCo's divergence warnings (MuJoCo then resets the state by itself,
    leaving no NaN). ``floor_tan``: the floor's slope along x (height measured from the tilted floor).
    """

    trunk: int
    z_fall: float
    cos_fall: float = math.cos(FALL_TILT_RAD)
    floor_tan: float = 0.0

    @classmethod
    def at_start(cls, data: mujoco.MjData, trunk: int, *, slope_deg: float = 0.0) -> FallCheck:
        """The check for a walk starting in ``data``: fallen below ``FALL_HEIGHT_FRACTION`` of the trunk's start height."""
        tan = math.tan(math.radians(slope_deg))
        return cls(trunk=trunk, z_fall=FALL_HEIGHT_FRACTION * float(data.xpos[trunk, 2] - tan * data.xpos[trunk, 0]), floor_tan=tan)

    def __call__(self, data: mujoco.MjData) -> bool:
        """Whether the walk in ``data`` has fallen (a NaN anywhere makes the sum NaN)."""
        b = self.trunk
        z = data.xpos[b, 2] - self.floor_tan * data.xpos[b, 0] if self.floor_tan else data.xpos[b, 2]
        return bool(data.xmat[b, 8] < self.cos_fall or z < self.z_fall or not math.isfinite(_add(data.qpos)) or _diverged(data))


def fall_cause(data: mujoco.MjData, trunk: int) -> str:
    """Why a walk counts as fallen (the fall check's words): trunk tilt, trunk height or a diverged simulation."""
    if not np.all(np.isfinite(data.qpos)):
        return "the simulation diverged (non-finite state)"
    if _diverged(data):
        return "the simulation diverged (MuJoCo reported unstable accelerations, positions or velocities and reset the state)"
    tilt = _tilt(data.xmat[trunk].reshape(3, 3))
    return f"trunk tilted {tilt:.2f} rad (limit {FALL_TILT_RAD})" if tilt > FALL_TILT_RAD else f"trunk dropped to {float(data.xpos[trunk, 2]):.2f} m"


def _diverged(data: mujoco.MjData) -> bool:
    """Whether MuJoCo has warned of a diverging state (it resets the state then; the run must not go on as if walking)."""
    warnings = data.warning.number
    return any(warnings[i] for i in _DIVERGENCE_WARNINGS)


def _planned_duration(params: WalkParams) -> float:
    from bipedlab.walking.pattern import PatternGenerator

    pg = PatternGenerator(params)
    seg = pg.reset(0.0, [0.0, params.d_feet / 2], [0.0, -params.d_feet / 2])
    queue = list(pg.queue)
    while queue:
        seg = queue.pop(0)
        p, v, _ = seg.com.at(seg.duration)
        if seg.phase is Phase.DOUBLE:
            queue.insert(0, pg.single(seg.t_end, p, v))
        elif seg.phase is Phase.SINGLE:
            queue[0:0] = pg.land(seg.t_end, p, v, seg.support.other, seg.swing_to)
    return seg.t_end


def _video_setup(plant: Plant, setup: WalkSetup):
    if not setup.video_fps:
        return None, None, []
    w, h = setup.video_size
    try:
        renderer = mujoco.Renderer(plant.model, height=h, width=w)
    except Exception as exc:  # no OpenGL: walk without video rather than fail
        raise BipedlabError(f"offscreen rendering failed ({exc}); set MUJOCO_GL=egl before starting Python, or use --no-video") from None
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    cam.trackbodyid = plant.model.body(plant.spec.trunk or plant.spec.root_link).id
    cam.distance, cam.azimuth, cam.elevation = 2.6, 130.0, -15.0
    return renderer, cam, []


_CORNERS = np.array([(-1.0, -1.0, 0.0), (1.0, -1.0, 0.0), (1.0, 1.0, 0.0), (-1.0, 1.0, 0.0)])  # a sole's corners, counter-clockwise


def _margin(data: mujoco.MjData, sites: tuple[int, ...], cmd: WalkCommand, plant: Plant) -> float:
    """Distance [m] of the measured ZMP inside the true support polygon (< 0 outside), by ``bipedlab.balance``.

    The measured CoPs are placed at the true foot sites and weighted by their normal forces
    (:func:`bipedlab.walking.equilibrium.zmp`, the controller's ZMP of the feet); the polygon is the loaded sole's
    rectangle, or in double support the hull of both soles' corners
    (:func:`~bipedlab.balance.support_polygon`); the margin is
    :func:`~bipedlab.balance.signed_distance`.
    """
    if not np.all(np.isfinite(cmd.zmp)):
        return -np.inf
    hx, hy = plant.spec.feet[0].half_size[:2]
    corners, feet, cops = [], [], []
    fzs = cmd.fzs.tolist()
    for s, fz, (cx, cy) in zip(sites, fzs, cmd.cops.tolist()):  # scalars: it runs at 100 Hz
        px, py = float(data.site_xpos[s, 0]), float(data.site_xpos[s, 1])
        r00, r01, _, r10, r11 = data.site_xmat[s, :5].tolist()
        feet.append((px, py))
        cops.append((r00 * cx + r01 * cy, r10 * cx + r11 * cy))  # the sole-frame CoP turned into the world frame
        if fz > 20.0:  # a flat sole's corners stay counter-clockwise in the ground plane (upside down is a fall anyway)
            corners.append([(px + r00 * sx * hx + r01 * sy * hy, py + r10 * sx * hx + r11 * sy * hy) for sx, sy in _CORNERS[:, :2].tolist()])
    if not corners:
        return -np.inf
    z = zmp(cops, fzs, feet)
    poly = SupportPolygon(vertices=np.array(corners[0])) if len(corners) == 1 else support_polygon(corners[0] + corners[1])
    return float(signed_distance(poly, z))


def _true_cop(plant: Plant, data: mujoco.MjData) -> np.ndarray:
    """CoP (x, y) [m] of MuJoCo's contact forces on the robot (:func:`bipedlab.sim.contacts.contact_cop`; NaN in flight)."""
    try:
        return contact_cop(plant, data)[:2]
    except ConfigError:  # no contact pushes on the robot
        return np.full(2, np.nan)


def _log_row(log: _Logger, t: float, data: mujoco.MjData, torso: int, R: np.ndarray, cmd: WalkCommand, margin: float, cop_true: np.ndarray) -> None:
    """One row in :data:`_LOG_COLUMNS` order (copies: MjData's arrays are views that change)."""
    log.add((
        t, _PHASES.index(cmd.phase), cmd.step, data.xpos[torso].copy(), R.copy(), cmd.base_pos, cmd.base_rot, cmd.posture_valid,
        data.subtree_com[torso].copy(), cmd.com_ref, cmd.zmp_ref, cmd.zmp, cmd.cops[0], cmd.cops[1], cmd.fzs, margin, cop_true,
        cmd.feet, cmd.support, [k.value for k in cmd.knee_modes], cmd.torque.copy(), data.qpos.copy(),
    ))


_PHASES = list(Phase)
