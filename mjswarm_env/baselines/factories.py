"""Controller factories ``factory(config, layout) -> Controller`` for ``registry.py``.

``registry.make_controller("mjswarm_env.baselines.factories:sbc_factory", config)`` works
without registration; ``registry._BUILTIN`` can name them as "sbc" / "straight_to_goal".
"""
from __future__ import annotations

from ..config import SwarmConfig
from ..layout import ObservationLayout
from .lee import LeeController
from .sbc import SBCConfig, SBCController


def sbc_factory(config: SwarmConfig, layout: ObservationLayout) -> SBCController:
    """SBC with QuadSwarm's parameters (needs the ``baselines`` extra: daqp)."""
    return SBCController(SBCConfig())


def straight_to_goal_factory(config: SwarmConfig, layout: ObservationLayout) -> LeeController:
    """The Lee position controller straight to the goal, no avoidance (a floor)."""
    return LeeController()
