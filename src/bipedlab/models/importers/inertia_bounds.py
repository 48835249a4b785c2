"""MuJoCo's compiler fixes for poorly made inertias, which a mapping file may opt into.

Some real URDFs (iCub, Romeo) have moving links with no mass, a zero inertia or principal
moments that violate the triangle inequality. Pinocchio takes them; MuJoCo refuses them unless
its compiler is told to fix them (``boundmass``, ``boundinertia``, ``balanceinertia``). bipedlab
refuses them too, naming each link, unless the mapping file asks for the same fixes:

    bound_mass = 0.01          # [kg] a lower bound on every link's mass (MuJoCo's boundmass)
    bound_inertia = 1e-6       # [kg m^2] a lower bound on every principal moment (boundinertia)
    balance_inertia = true     # principal moments that violate A + B >= C all set to their mean (balanceinertia)

Every link changed is named in the robot's warnings: the numbers are the user's choice, not the file's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from bipedlab.exceptions import ModelError
from bipedlab.models.spec import Inertial

KEYS = ("bound_mass", "bound_inertia", "balance_inertia")


@dataclass(frozen=True)
class InertiaBounds:
    """The fixes asked for (all off by default).

    Attributes:
        mass: lower bound on a link's mass [kg], >= 0.
        inertia: lower bound on a link's principal moments of inertia [kg m^2], >= 0.
        balance: principal moments violating the triangle inequality are set to their mean.
    """

    mass: float = 0.0
    inertia: float = 0.0
    balance: bool = False

    @classmethod
    def from_mapping(cls, mapping: dict[str, Any]) -> "InertiaBounds":
        vals = {}
        for key, attr in (("bound_mass", "mass"), ("bound_inertia", "inertia")):
            v = mapping.get(key, 0.0)
            if isinstance(v, bool) or not isinstance(v, int | float) or not (math.isfinite(v) and 0 <= v <= 1e3):
                raise ModelError(f"mapping: {key} must be a number in [0, 1000], got {v!r}", element=key)
            vals[attr] = float(v)
        balance = mapping.get("balance_inertia", False)
        if not isinstance(balance, bool):
            raise ModelError(f"mapping: balance_inertia must be true or false, got {balance!r}", element="balance_inertia")
        return cls(balance=balance, **vals)

    @property
    def active(self) -> bool:
        return self.mass > 0 or self.inertia > 0 or self.balance

    def apply(self, inertial: Inertial) -> Inertial:
        """``inertial`` with the fixes applied in MuJoCo's order (mass bound, moment bound, balance)."""
        if not self.active:
            return inertial
        I = inertial.matrix()
        if not (math.isfinite(inertial.mass) and np.all(np.isfinite(I))):
            return inertial  # left to the validation's message
        mass = max(inertial.mass, self.mass)
        moments, R = np.linalg.eigh(I)
        bounded = np.maximum(moments, self.inertia)
        a, b, c = sorted(bounded)
        if self.balance and a + b < c * (1 - 1e-9):
            bounded = np.full(3, float(np.mean(bounded)))
        if mass == inertial.mass and np.array_equal(bounded, moments):
            return inertial  # nothing to fix: the file's numbers, bit for bit
        return Inertial.from_matrix(mass, inertial.com, R @ np.diag(bounded) @ R.T)
