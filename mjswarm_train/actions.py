"""The action mapping between SB3's policy space and the env's rotor commands.

SB3's Gaussian policies work best with actions in [-1, 1]. The trainer's policies output
a in [-1, 1]^4 (clipped there, as SB3 clips a Box action), and the env receives rotor
commands ``thrust = 0.5 * (a + 1)`` in [0, 1] (0 = off, 1 = full thrust), as the paper's
authors did: a = 0 gives 0.5, close to the hover command 1/1.9 = 0.526, so an untrained
policy starts near hover. The mapping is recorded in every export.
"""
from __future__ import annotations

import numpy as np

ACTION_MAPPING = {"policy_low": -1.0, "policy_high": 1.0,
                  "formula": "thrust = 0.5 * (clip(a, -1, 1) + 1)", "thrust_range": [0.0, 1.0]}


def to_thrust(actions: np.ndarray) -> np.ndarray:
    """Policy actions (any shape, last axis the 4 rotors) -> rotor commands in [0, 1]."""
    return 0.5 * (np.clip(actions, -1.0, 1.0) + 1.0)


def to_policy(thrust: np.ndarray) -> np.ndarray:
    """Inverse of ``to_thrust`` on [0, 1]."""
    return 2.0 * np.asarray(thrust) - 1.0
