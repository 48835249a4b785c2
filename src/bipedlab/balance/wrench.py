r"""The point of a horizontal plane where a wrench has no horizontal moment.

Both the ZMP (2.6) and the CoP (2.7) are this point for a ground-reaction
wrench: for a force :math:`F` and a moment :math:`M_r` about a reference point
:math:`r`, the moment about :math:`p` is :math:`M_p = M_r + (r - p) \times F`.
Requiring :math:`M_{p,x} = M_{p,y} = 0` with :math:`p_z = h` gives

.. math::

    p_x = r_x - \frac{M_{r,y} + (r_z - h) F_x}{F_z}, \qquad
    p_y = r_y + \frac{M_{r,x} - (r_z - h) F_y}{F_z}.
"""

from __future__ import annotations

import numpy as np

from bipedlab.balance._checks import as_array, finite
from bipedlab.exceptions import ConfigError

MIN_NORMAL_FORCE = 1e-9  # N: below this the point is undefined (no support)


def _zmp_3(f: np.ndarray, m: np.ndarray, r: np.ndarray, h: float) -> np.ndarray:
    """:func:`zero_moment_point` of one wrench, in floats (checked input, 10x faster than the array path)."""
    fx, fy, fz = float(f[0]), float(f[1]), float(f[2])
    if not fz > MIN_NORMAL_FORCE:
        raise ConfigError(f"`force` must push on the ground (F_z > {MIN_NORMAL_FORCE} N), got F_z = {fz:.3g} N", field="force")
    dz = float(r[2]) - h
    return np.array([float(r[0]) - (float(m[1]) + dz * fx) / fz, float(r[1]) + (float(m[0]) - dz * fy) / fz, h])


def zero_moment_point(force, moment, ref_point, *, plane_height: float = 0.0) -> np.ndarray:
    """The point on the plane ``z = plane_height`` where the wrench's horizontal moment vanishes.

    Vectorized: leading axes (e.g. time along axis 0) broadcast.

    Args:
        force: resultant force [N], shape (..., 3), world frame.
        moment: moment about ``ref_point`` [N m], shape (..., 3), world frame.
        ref_point: point the moment is taken about [m], shape (..., 3).
        plane_height: height of the ground plane [m].

    Returns:
        The point [m], shape (..., 3), with z = ``plane_height``.

    Raises:
        ConfigError: non-finite input, wrong shapes, or a vertical force
            ``F_z <= 1e-9 N`` (the wrench does not push on the ground).
    """
    f = as_array(force, "force", last=3)
    m = as_array(moment, "moment", last=3)
    r = as_array(ref_point, "ref_point", last=3)
    h = finite(plane_height, "plane_height")
    if f.ndim == m.ndim == r.ndim == 1:
        return _zmp_3(f, m, r, h)
    fz = f[..., 2]
    if np.any(fz <= MIN_NORMAL_FORCE):
        raise ConfigError(f"`force` must push on the ground (F_z > {MIN_NORMAL_FORCE} N), got F_z = {np.min(fz):.3g} N", field="force")
    dz = r[..., 2] - h
    px = r[..., 0] - (m[..., 1] + dz * f[..., 0]) / fz
    py = r[..., 1] + (m[..., 0] - dz * f[..., 1]) / fz
    return np.stack([px, py, np.full_like(px, h)], axis=-1)


def shift_moment(force, moment, from_point, to_point) -> np.ndarray:
    """Moment [N m] about ``to_point`` of a wrench given about ``from_point`` (all (..., 3), world)."""
    f = as_array(force, "force", last=3)
    m = as_array(moment, "moment", last=3)
    a = as_array(from_point, "from_point", last=3)
    b = as_array(to_point, "to_point", last=3)
    return m + np.cross(a - b, f)
