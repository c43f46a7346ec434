"""Classical controllers that need no learning (and no torch).

- ``HoverController``: hold the altitude of the first observation (reads only obs).
- ``LeeController`` / ``StraightToGoalController``: Mellinger/Lee geometric position
  control straight to the goal, no avoidance (reads the true state).
- ``SBCController``: safety barrier certificates + Lee (needs a QP solver: the
  ``baselines`` extra; imported lazily, so the benchmark imports without it).
"""
from .attitude import AttitudeGains, MIXER_INV, attitude_thrust_to_commands
from .hover import HoverController, HoverGains
from .lee import LeeController, LeeGains, StraightToGoalController
from .sbc import SBCConfig, SBCController

__all__ = ["AttitudeGains", "MIXER_INV", "attitude_thrust_to_commands", "HoverController",
           "HoverGains", "LeeController", "LeeGains", "StraightToGoalController",
           "SBCConfig", "SBCController"]
