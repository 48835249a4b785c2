"""The compiled walking tick as a drop-in for the Python 1 kHz loop of :func:`bipedlab.sim.walk_loop.run_walk`.

:class:`NativeWalk` mirrors one :class:`~bipedlab.walking.WalkingController`: its per-tick
law (sensors, pattern evaluation, IK, posture estimate, ZMP, landing correction, gravity
feed-forward, clutch knees, joint PD) runs in C++ (``_tick.WalkTick``), its planning stays
in the Python controller. When the tick reaches a point where
:meth:`WalkingController._advance` would change the segment, the C++ side stops, the
Python controller is brought up to date (estimate, ZMP error, correction), runs
``_advance`` itself, and the new segment, feet and knee modes go back to C++.

Sensor noise is drawn in Python, in chunks of :data:`NOISE_CHUNK` ticks, from the reader's
seeded generator in :class:`~bipedlab.sim.sensors.SensorReader`'s order, so a noisy walk sees
the same noise with either tick.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin

from bipedlab.native import UNAVAILABLE_REASON, _tick, available
from bipedlab.walking.controller import KneeControl, WalkCommand, WalkingController, WalkStatus
from bipedlab.walking.knee_schedule import KneeMode
from bipedlab.walking.pattern import Phase, Segment, Side
from bipedlab.walking.trajectories import LipmArc

_PHASES = list(Phase)
NOISE_CHUNK = 10_000  # ticks of sensor noise drawn at a time


def unsupported(controller: WalkingController) -> str | None:
    """Why the compiled tick cannot run ``controller`` (None: it can)."""
    if not available():
        return UNAVAILABLE_REASON
    if controller.gains.knee_control is not KneeControl.CLUTCH or controller.clutch is None:
        return "the compiled tick drives the clutch knees only (knee_control=PD runs in Python)"
    if controller.ik.iterations != 1:
        return "the compiled tick runs one IK iteration per tick"
    if len(controller._knees) != 2:  # (6 actuated joints per leg: WalkingController checks that itself)
        return "the compiled tick is for two legs with one clutch knee each"
    return None


def _side_index(side: Side | None) -> int:
    return -1 if side is None else (0 if side is Side.LEFT else 1)


def segment_dict(seg: Segment, delta: np.ndarray) -> dict:
    """A :class:`Segment` (its CoM curve included) as the C++ ``SegmentC``."""
    com = seg.com
    if isinstance(com, LipmArc):
        c1, c2 = com._c
        c = [c1, c2, com.p_sf, (com.gam, 0.0)]
        p1 = v1 = (0.0, 0.0)
    else:
        c = list(com._c)
        p1, v1 = com.p1, com.v1
    zero = np.zeros(2)
    return {
        "phase": _PHASES.index(seg.phase), "t0": float(seg.t0), "duration": float(seg.duration), "support": _side_index(seg.support),
        "step": int(seg.step), "lipm": isinstance(com, LipmArc), "c": [tuple(map(float, row)) for row in c],
        "p1": tuple(map(float, p1)), "v1": tuple(map(float, v1)),
        "swing_from": np.asarray(seg.swing_from if seg.swing_from is not None else zero, float),
        "swing_to": np.asarray(seg.swing_to if seg.swing_to is not None else zero, float),
        "delta": [float(x) for x in delta],
    }


def tick_config(controller: WalkingController, reader, plant, *, torso: int, dof: np.ndarray, z_fall: float, cos_fall: float) -> dict:
    """The constants of one walk for ``_tick.WalkTick`` (index maps, gains, model, sensors)."""
    c, g, p = controller, controller.gains, controller.params
    noise = reader.noise
    return {
        "pos_adr": reader._pos.tolist(), "vel_adr": reader._vel.tolist(),
        "force_adr": reader._force.tolist(), "torque_adr": reader._torque.tolist(),
        "encoder_counts": int(noise.encoder_counts), "force_std": float(noise.force_std), "torque_std": float(noise.torque_std),
        "enc": c._enc.tolist(), "gap_leg": c._gap_leg.tolist(), "gap_enc": c._gap_enc.tolist(), "act_leg": c._act_leg.tolist(),
        "other": c._other.tolist() if len(c._other) else [], "other_enc": c._other_enc.tolist() if len(c._other) else [],
        "other_ref": [float(x) for x in c._other_ref], "effort": [float(x) for x in c._eff], "shank_enc": list(c._shank_enc),
        "nu": int(c.n_act),
        "kp_leg": g.kp_leg, "kd_leg": g.kd_leg, "kp_other": g.kp_other, "kd_other": g.kd_other, "impact_fz": g.impact_fz,
        "correction_at": g.correction_at, "gravity_ff": bool(g.gravity_ff),
        "com_height": p.com_height, "step_height": p.step_height, "swing_lift": p.swing_lift, "zmp_gain": p.zmp_gain,
        "zmp_correction_max": float(p.zmp_correction_max), "gam": float(c.pattern.gam),
        "half_x": float(c.half_size[0]), "half_y": float(c.half_size[1]), "sole_mass": float(c.sole_mass),
        "fz_min": c.flat_params.fz_min, "cop_fraction": c.flat_params.cop_fraction, "kappa": float(c._kappa),
        "model": c.legs.model.saveToString(), "q_index": c.legs.q_index.tolist(), "v_index": c.legs.v_index.tolist(),
        "foot_frames": list(c.legs.foot_frames), "damping": float(c.ik.damping),
        "dof": [int(x) for x in dof], "torso": int(torso), "z_fall": float(z_fall), "cos_fall": float(cos_fall),
    }


class NativeWalk:
    """The compiled tick of ``controller`` (already :meth:`~WalkingController.reset`) on the plant of ``reader``.

    Args:
        controller: the Python controller: its planner is used, its per-tick law replaced.
        reader: the sensor reader (sensor addresses, noise model and its generator).
        plant: the plant. torso, dof, z_fall, cos_fall: as in ``run_walk``.
        pushes: disturbances (:class:`~bipedlab.sim.sensors.Push`).
    """

    def __init__(self, controller: WalkingController, reader, plant, *, torso: int, dof: np.ndarray, z_fall: float, cos_fall: float, pushes=()) -> None:
        why = unsupported(controller)
        if why is not None:
            raise RuntimeError(why)
        self.ctrl = controller
        self.tick = _tick.WalkTick(tick_config(controller, reader, plant, torso=torso, dof=dof, z_fall=z_fall, cos_fall=cos_fall))
        for k in controller.clutch:
            self.tick.add_knee(k.params)
        self.tick.set_ik_q(np.asarray(controller.ik.q, float))
        est = controller.estimator
        self.tick.set_estimate(np.asarray(est.pos, float), np.asarray(est.rot, float), bool(est.valid))
        self._push_plan()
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

    # --- planner hand-over ----------------------------------------------------------------
    def _push_plan(self) -> None:
        c = self.ctrl
        self.tick.set_segment(segment_dict(c.segment, c._delta))
        self.tick.set_feet(np.asarray(c.pattern.feet[Side.LEFT], float), np.asarray(c.pattern.feet[Side.RIGHT], float))
        self.tick.set_knee_modes(*(_clutch_mode(k.mode) for k in c.knee_pd))
        self.tick.set_equilibrium(float(c.zmp_err), int(c._zmp_n), float(c.correction))
        if c.status is WalkStatus.DONE:
            self.tick.set_done()

    def handle_event(self) -> None:
        """Run the Python planner (``_advance``) at the tick where the C++ side stopped, then hand back."""
        c, k = self.ctrl, self.tick
        est = c.estimator
        est.pos, est.rot, est.valid = np.array(k.est_pos), np.array(k.est_rot), bool(k.est_valid)
        est.feet_base = tuple(pin.SE3(np.array(R), np.array(p)) for R, p in (k.foot_in_base(0), k.foot_in_base(1)))
        c.zmp_err, c._zmp_n, c.correction = k.zmp_err, k.zmp_n, k.correction
        c._advance(k.tick_time, (k.fz(0), k.fz(1)))
        self._push_plan()

    def run(self, model, data, t_stop: float, max_ticks: int) -> tuple[int, int]:
        """Ticks until the next stop (see ``_tick.STOP_*``); planner events and noise refills are handled here.

        Raises:
            mujoco.FatalError: MuJoCo reported an error in ``mj_step`` (as the Python tick would).
        """
        done = 0
        while True:
            try:
                code, n = self.tick.run(model._address, data._address, t_stop, max_ticks - done)
            except RuntimeError as exc:
                if str(exc).startswith("mj_step: "):
                    raise mujoco.FatalError(str(exc)) from None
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


def _clutch_mode(mode: KneeMode) -> int:
    """The C++ knee law's mode constant for the walking schedule's knee mode."""
    return int(_tick.KNEE_MODE_EXTENSION if mode is KneeMode.EXTENSION else _tick.KNEE_MODE_FLEXION)


