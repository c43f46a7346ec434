"""Collision-penalty curriculum: a pure function of the trainer's step counter.

``collision_scale(step) = start + (1 - start) * min(step / ramp_steps, 1)`` (1 when
``ramp_steps = 0``). Being a function of SB3's ``num_timesteps`` (drone-steps), it resumes
exactly with the counter.
"""
from __future__ import annotations

from .config import CurriculumSection


def collision_scale(config: CurriculumSection, step: int) -> float:
    """The scale on the collision penalties at ``step`` drone-steps, in [start, 1]."""
    if config.ramp_steps == 0:
        return 1.0
    frac = min(max(step, 0) / config.ramp_steps, 1.0)
    return config.start_scale + (1.0 - config.start_scale) * frac
