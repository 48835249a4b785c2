"""Statically vs dynamically balanced motion (Def. 2.4, 2.5).

* Statically balanced (Def. 2.4): GCoM and ZMP stay in the support polygon
  during the entire motion.
* Dynamically balanced (Def. 2.5): the ZMP stays in the support polygon while
  the GCoM leaves it.
* Otherwise the ZMP (more precisely the FRI) leaves the polygon: unbalanced.
"""

from __future__ import annotations

import enum
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from bipedlab.balance._checks import as_array, non_negative
from bipedlab.balance.support import SupportPolygon, signed_distance
from bipedlab.exceptions import ConfigError


class BalanceClass(enum.Enum):
    """Balance of a motion."""

    STATICALLY_BALANCED = "statically balanced"
    DYNAMICALLY_BALANCED = "dynamically balanced"
    UNBALANCED = "unbalanced"


@dataclass(frozen=True)
class MotionBalance:
    """Classification of a motion and its margins.

    Attributes:
        kind: the class.
        zmp_margin_m: smallest signed distance of the ZMP to the support polygon [m].
        gcom_margin_m: smallest signed distance of the GCoM to the support polygon [m].
    """

    kind: BalanceClass
    zmp_margin_m: float
    gcom_margin_m: float


def _margins(points: np.ndarray, support) -> np.ndarray:
    if isinstance(support, SupportPolygon):
        return signed_distance(support, points)
    return np.array([signed_distance(poly, p) for poly, p in zip(support, points)])


def classify_motion(zmp, gcom, support: SupportPolygon | Sequence[SupportPolygon], *, tol_m: float = 0.0) -> MotionBalance:
    """Classify a motion by Def. 2.4 / 2.5.

    Args:
        zmp: ZMP along the motion [m], shape (T, 2) or (T, 3), time along axis 0.
        gcom: GCoM along the motion [m], same shape.
        support: one polygon for the whole motion or one per sample (length T).
        tol_m: a point counts as inside when its signed distance is >= ``-tol_m`` [m] (>= 0).

    Raises:
        ConfigError: empty or mismatched input, non-finite values, ``tol_m < 0``.
    """
    z = as_array(zmp, "zmp", last=(2, 3), ndim=(2,))
    g = as_array(gcom, "gcom", last=(2, 3), ndim=(2,))
    if z.shape[0] == 0:
        raise ConfigError("`zmp` must hold at least one sample, got none", field="zmp")
    if g.shape[0] != z.shape[0]:
        raise ConfigError(f"`gcom` must have {z.shape[0]} samples like `zmp`, got {g.shape[0]}", field="gcom")
    if not isinstance(support, SupportPolygon) and len(support) != z.shape[0]:
        raise ConfigError(f"`support` must be one polygon or {z.shape[0]} polygons, got {len(support)}", field="support")
    tol_m = non_negative(tol_m, "tol_m")
    zm = float(np.min(_margins(z, support)))
    gm = float(np.min(_margins(g, support)))
    if zm < -tol_m:
        kind = BalanceClass.UNBALANCED
    elif gm < -tol_m:
        kind = BalanceClass.DYNAMICALLY_BALANCED
    else:
        kind = BalanceClass.STATICALLY_BALANCED
    return MotionBalance(kind=kind, zmp_margin_m=zm, gcom_margin_m=gm)
