"""The backlash-clutch knee (thesis sec. 5.2.2-5.3): drive model and hybrid controller.

``KneeController(params).step(t, KneeSensors(...), KneeCommand(mode, theta_cmd)) -> torque_nm``.
"""

from bipedlab.knee.controller import KneeCommand, KneeController, KneeSensors, KneeStatus
from bipedlab.knee.drive import KneeDrive
from bipedlab.knee.encoder import COUNTS_PER_REV, EncoderParams, quantize, read_encoder
from bipedlab.knee.invariance import minimum_switch_time, predict_upper_bound, switching_curve
from bipedlab.knee.modes import KneeMode, KneePhase, KneeVariant, parse_mode
from bipedlab.knee.params import KneeParams
from bipedlab.knee.pd_baseline import PDKneeController
from bipedlab.knee.spline import blend_spline

__all__ = [
    "COUNTS_PER_REV",
    "EncoderParams",
    "KneeCommand",
    "KneeController",
    "KneeDrive",
    "KneeMode",
    "KneeParams",
    "KneePhase",
    "KneeSensors",
    "KneeStatus",
    "KneeVariant",
    "PDKneeController",
    "blend_spline",
    "minimum_switch_time",
    "parse_mode",
    "predict_upper_bound",
    "quantize",
    "read_encoder",
    "switching_curve",
]
