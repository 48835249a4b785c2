"""The compiled walking tick: the thesis walk's 1 kHz law in C++, driven from :func:`bipedlab.sim.walk_loop.run_walk`.

:class:`NativeWalk` runs the per-tick law of one :class:`~bipedlab.walking.WalkingController`
(sensors, pattern evaluation, IK, posture estimate, ZMP, landing correction, gravity
feed-forward, clutch knees, joint PD) in C++ (``_tick.WalkTick``), the way Ruckig's Python
drives its C++: through public typed records (:mod:`bipedlab.walking.tick_records`). The
controller's :attr:`~bipedlab.walking.WalkingController.config` (the law's constants) and the
loop's :class:`~bipedlab.walking.tick_records.TickLoop` (the plant's) go in once; the planner
stays in Python: when the planner must run, the tick stops and hands back a ``TickState``,
:meth:`WalkingController.advance` runs the planner, and its ``TickPlan`` goes back.

Sensor noise is drawn in Python, in chunks of :data:`NOISE_CHUNK` ticks, from the reader's
seeded generator in :class:`~bipedlab.sim.sensors.SensorReader`'s order, so a noisy walk sees
the same noise with either tick.
"""

from __future__ import annotations

import mujoco
import numpy as np

from bipedlab.exceptions import InfeasibleProblem
from bipedlab.native import UNAVAILABLE_REASON, _tick, available
from bipedlab.walking.controller import KneeControl, WalkCommand, WalkingController
from bipedlab.walking.tick_records import TickLoop

NOISE_CHUNK = 10_000  # ticks of sensor noise drawn at a time


def unsupported(controller: WalkingController) -> str | None:
    """Why the compiled tick cannot run ``controller`` (None: it can)."""
    if not available():
        return UNAVAILABLE_REASON
    if controller.gains.knee_control is not KneeControl.CLUTCH or controller.clutch is None:
        return "the compiled tick drives the clutch knees only (knee_control=PD runs in Python)"
    if controller.gains.ik_iterations != 1:
        return "the compiled tick runs one IK iteration per tick"
    if len(controller.config.gap_leg) != 2:  # (6 actuated joints per leg: WalkingController checks that itself)
        return "the compiled tick is for two legs with one clutch knee each"
    return None


def tick_loop(reader, *, torso: int, dof: np.ndarray, z_fall: float, cos_fall: float, time_tol_s: float) -> TickLoop:
    """The plant-side constants of the compiled loop: ``reader``'s sensor addresses and errors, the loop's (``run_walk``'s
    ``loop_constants``: actuated dofs, trunk, fall limits, time tolerance)."""
    n = reader.noise
    return TickLoop(
        pos_adr=tuple(map(int, reader.pos_adr)), vel_adr=tuple(map(int, reader.vel_adr)),
        force_adr=tuple(map(int, reader.force_adr)), torque_adr=tuple(map(int, reader.torque_adr)),
        encoder_counts=int(n.encoder_counts), force_std=float(n.force_std), torque_std=float(n.torque_std),
        dof=tuple(int(x) for x in dof), torso=int(torso), z_fall=float(z_fall), cos_fall=float(cos_fall), time_tol_s=float(time_tol_s),
    )


class NativeWalk:
    """The compiled tick of ``controller`` (already :meth:`~WalkingController.reset`) on the plant of ``reader``.

    Args:
        controller: the Python controller: its planner and records are used, its per-tick law runs compiled.
        reader: the sensor reader (sensor addresses, noise model and its generator).
        plant: the plant. torso, dof, z_fall, cos_fall, time_tol_s: ``run_walk``'s ``loop_constants``.
        pushes: disturbances (:class:`~bipedlab.sim.sensors.Push`).
    """

    STOP_NONFINITE = int(_tick.STOP_NONFINITE) if _tick is not None else -1

    def __init__(self, controller: WalkingController, reader, plant, *, torso: int, dof: np.ndarray, z_fall: float, cos_fall: float, time_tol_s: float, pushes=()) -> None:
        why = unsupported(controller)
        if why is not None:
            raise RuntimeError(why)
        self.ctrl = controller
        loop = tick_loop(reader, torso=torso, dof=dof, z_fall=z_fall, cos_fall=cos_fall, time_tol_s=time_tol_s)
        self.tick = _tick.WalkTick(controller.config, loop, controller.ik.config)  # the tick's IK is the controller's QpIk
        for k in controller.clutch:
            self.tick.add_knee(k.params)
        self.tick.set_ik_q(np.asarray(controller.ik.q, float))
        est = controller.estimator
        self.tick.set_estimate(np.asarray(est.pos, float), np.asarray(est.rot, float), bool(est.valid))
        self.tick.set_plan(controller.plan())
        self._noise, self._rng = reader.noise, reader.rng  # drawn in chunks as the walk needs it (STOP_NOISE)
        m = plant.model
        self.tick.set_pushes([(p.t_s, p.duration_s, float(m.body(p.body).id), *map(float, p.force)) for p in pushes])

    def _draw_noise(self) -> None:
        """The next :data:`NOISE_CHUNK` ticks' F/T noise, drawn in SensorReader's order (force then torque, each (2, 3), per tick)."""
        n, rng = self._noise, self._rng
        per_tick = 6 * bool(n.force_std) + 6 * bool(n.torque_std)
        rows = np.empty((NOISE_CHUNK, per_tick))
        for tick in range(NOISE_CHUNK):  # one call per tick and sensor, like SensorReader.read (the same stream)
            j = 0
            if n.force_std:
                rows[tick, :6] = rng.normal(0.0, n.force_std, (2, 3)).ravel()
                j = 6
            if n.torque_std:
                rows[tick, j:] = rng.normal(0.0, n.torque_std, (2, 3)).ravel()
        self.tick.set_noise(rows, per_tick)

    def handle_event(self) -> None:
        """Run the Python planner at the tick where the C++ side stopped, then hand its plan back."""
        self.tick.set_plan(self.ctrl.advance(self.tick.state()))

    def run(self, model, data, t_stop: float, max_ticks: int) -> tuple[int, int]:
        """Ticks until the next stop (see ``_tick.STOP_*``); planner events and noise refills are handled here.

        Raises:
            mujoco.FatalError: MuJoCo reported an error in ``mj_step`` (as the Python tick would).
            InfeasibleProblem: the IK's QP had no solution (as :meth:`QpIk.solve` raises it in the Python tick).
        """
        done = 0
        while True:
            try:
                code, n = self.tick.run(model._address, data._address, t_stop, max_ticks - done)
            except RuntimeError as exc:
                if str(exc).startswith("mj_step: "):
                    raise mujoco.FatalError(str(exc)) from None
                if str(exc).startswith("whole-body IK: "):  # as QpIk.solve raises it in the Python tick
                    raise InfeasibleProblem(str(exc)) from None
                raise
            done += n
            if code == _tick.STOP_EVENT:
                self.handle_event()
            elif code == _tick.STOP_NOISE:
                self._draw_noise()
            else:
                return code, done

    # --- what the loop logs ---------------------------------------------------------------
    def command(self) -> WalkCommand:
        """The last tick's command, as :meth:`WalkingController.step` returns it (copies)."""
        c, k = self.ctrl, self.tick
        seg = c.segment
        return WalkCommand(
            np.array(k.torque), c.status, seg.phase, seg.step, np.array(k.com_ref), np.array(k.zmp_ref), np.array(k.zmp),
            np.array(k.est_pos), np.array(k.est_rot), bool(k.est_valid), (c.knee_pd[0].mode, c.knee_pd[1].mode),
            np.array([k.cop(0), k.cop(1)]), np.array([k.fz(0), k.fz(1)]), np.array([k.foot(0), k.foot(1)]), int(k.support),
        )

    @property
    def steps(self) -> int:
        return int(self.tick.steps)

    @property
    def energy_j(self) -> float:
        return float(self.tick.energy)
