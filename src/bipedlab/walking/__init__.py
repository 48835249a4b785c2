"""LIPM walking (thesis sec. 5.4): pattern generator, equilibrium control, posture estimation, IK, controller."""

from bipedlab.walking.controller import GainParams, WalkCommand, WalkingController, WalkStatus
from bipedlab.walking.params import WalkParams
from bipedlab.walking.pattern import PatternGenerator, Phase, Segment, Side

__all__ = ["GainParams", "PatternGenerator", "Phase", "Segment", "Side", "WalkCommand", "WalkParams", "WalkStatus", "WalkingController"]
