"""The compiled walking code: the 1 kHz loop of :mod:`bipedlab.sim.walk_loop` and the whole-body inverse dynamics in C++.

The same control law as :class:`bipedlab.walking.WalkingController` and
:class:`bipedlab.knee.KneeController` (the Python code is the reference; tests/native
checks the two against each other), on the same Pinocchio model, stepping the same
MuJoCo plant. It exists for speed: the Python tick costs ~150 us, MuJoCo's step ~25 us.

The extension ``_tick`` is built by ``pip install`` when a C++ compiler is present and
must have been compiled against the MuJoCo and Pinocchio versions that are imported:
:func:`available` says whether it can be used, :data:`UNAVAILABLE_REASON` why not.
"""

from __future__ import annotations

import ctypes
import os

import mujoco  # noqa: F401  (loads libmujoco before the extension that links it)
import pinocchio  # noqa: F401  (loads libpinocchio before the extension that links it)


def _load_eiquadprog() -> None:
    """Load libeiquadprog (the QP solver of the compiled IK and inverse dynamics) from Pinocchio's cmeel prefix before the extension that
    links it, as ``import pinocchio`` does for libpinocchio: no Python package loads it, and the extension's rpath
    finds it only where the package is installed next to the prefix."""
    prefix = os.path.dirname(pinocchio.__file__)
    while os.path.basename(prefix) != "cmeel.prefix" and prefix != os.path.dirname(prefix):
        prefix = os.path.dirname(prefix)
    lib = os.path.join(prefix, "lib", "libeiquadprog.so")
    if os.path.exists(lib):
        ctypes.CDLL(lib)


UNAVAILABLE_REASON: str | None = None
try:
    _load_eiquadprog()
    from bipedlab.native import _tick
except (ImportError, OSError) as exc:  # built without a compiler, or a broken build
    _tick = None
    UNAVAILABLE_REASON = f"the compiled walking tick is not built ({exc})"
else:
    if int(_tick.mujoco_version) != int(mujoco.mj_version()):
        UNAVAILABLE_REASON = f"the compiled walking tick was built for MuJoCo {_tick.mujoco_version}, this is {mujoco.mj_version()}; reinstall bipedlab"
    elif _tick.pinocchio_version != pinocchio.__version__:
        UNAVAILABLE_REASON = f"the compiled walking tick was built for Pinocchio {_tick.pinocchio_version}, this is {pinocchio.__version__}; reinstall bipedlab"


def available() -> bool:
    """Whether the compiled tick can be used (built, and for the MuJoCo and Pinocchio imported)."""
    return UNAVAILABLE_REASON is None
