"""Physical constants and unit factors shared by every layer (SI throughout; rpm only for printed tables)."""

from __future__ import annotations

import math

GRAVITY_M_S2 = 9.81  # the value the robots' MuJoCo and Pinocchio models use
RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)  # rad/s -> rpm
