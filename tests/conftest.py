"""Shared fixtures: robots and their models, built once per session."""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")
# no background C compilations of CasADi functions into the user's cache from the suite (the whole-body re-solve
# compiles its residual and kernels on first use); tests/gait/test_whole_body_compiled.py turns it on in a temp cache
os.environ.setdefault("BIPEDLAB_COMPILE", "0")

from bipedlab.models import get_robot, robot_names  # noqa: E402

BUILTIN = robot_names()


@pytest.fixture(scope="session", params=BUILTIN)
def any_robot(request):
    return get_robot(request.param)


@pytest.fixture(scope="session")
def theta():
    return get_robot("theta")


@pytest.fixture(scope="session")
def prototype17():
    return get_robot("prototype17")


def _knee_closed_loop(params, seed: int, n: int, policy, plant_friction_scale: float = 1.0):
    """A crude knee plant in closed loop with ``policy(k, inputs) -> torque`` for ``n`` samples.

    ``inputs`` = (t, theta_drive, theta_drive_dot, theta_shank, theta_shank_dot, mode, theta_cmd, theta_cmd_dot):
    the arguments of ``KneeController.step_values``. Yields (k, inputs, torque) after each sample, before the
    plant moves. The drive follows the params' affine torque model with friction (x ``plant_friction_scale``,
    which also holds a drive at rest), plus noise; the shank walks at random with rare kicks, so that it
    overtakes the command (free phase, side switches), and is dragged by the tappet. Modes change at random
    (~1 % of the samples), commands (~2 %); seeded by ``seed``.
    """
    import math

    import numpy as np

    from bipedlab.knee import KneeMode

    modes = (KneeMode.EXTENSION, KneeMode.FLEXION, KneeMode.FREE)
    rng = np.random.default_rng(seed)
    gap, dt = params.theta_gap_rad, params.control_dt_s
    inv_inertia = (params.a_max_accel_rad_s2 + params.friction_decel_rad_s2) / params.torque_limit_nm  # [rad/s^2 / N m]
    fric = plant_friction_scale * params.friction_decel_rad_s2
    d, vd, s, vs, t = 0.0, 0.0, 0.2, 0.0, 0.0
    mode, cmd, cmd_dot = KneeMode.EXTENSION, 0.2, 0.0
    for k in range(n):
        if rng.random() < 0.01:
            mode = modes[rng.integers(3)]
        if rng.random() < 0.02:
            cmd, cmd_dot = float(s + rng.normal(0.0, 0.05)), float(rng.normal(0.0, 0.3))
        inputs = (t, d, vd, s, vs, mode, cmd, cmd_dot)
        tau = policy(k, inputs)
        yield k, inputs, tau
        acc = tau * inv_inertia - math.copysign(fric, vd) if vd != 0.0 else math.copysign(max(abs(tau * inv_inertia) - fric, 0.0), tau)
        vd += (acc + rng.normal(0.0, 5.0)) * dt
        d += vd * dt
        kick = rng.normal(0.0, 20.0) if rng.random() < 0.005 else 0.0
        vs += rng.normal(0.0, 0.5) * math.sqrt(dt) - 2.0 * vs * dt + kick * dt
        s += vs * dt
        if abs(d - s) > gap:  # the tappet drags the shank
            s, vs = d - math.copysign(gap, d - s), vd
        t += dt * (1.0 + 0.05 * rng.random())


@pytest.fixture(scope="session")
def knee_closed_loop():
    """The random closed loop of the knee law tests (tests/knee, tests/native): see :func:`_knee_closed_loop`."""
    return _knee_closed_loop
