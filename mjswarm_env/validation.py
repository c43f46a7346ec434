"""Field checks shared by every typed config tree (the env's and the trainer's).

Each raises ``ValueError("<owner>.<name> = <value> is invalid; allowed: <what>")``.
"""
from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np


def fail(owner: str, name: str, value: Any, allowed: str) -> None:
    raise ValueError(f"{owner}.{name} = {value!r} is invalid; allowed: {allowed}")


def number(owner: str, name: str, value: Any, lo: float, hi: float, *,
           lo_open: bool = False, integer: bool = False) -> None:
    """Check ``lo <= value <= hi`` (``lo < value`` when ``lo_open``) and the type."""
    kind = "an integer" if integer else "a number"
    allowed = f"{kind} in {'(' if lo_open else '['}{lo}, {hi}]"
    ok_type = isinstance(value, numbers.Integral if integer else numbers.Real)
    if isinstance(value, (bool, np.bool_)) or not ok_type \
            or (not integer and not math.isfinite(value)):
        fail(owner, name, value, allowed)
    if value < lo or value > hi or (lo_open and value == lo):
        fail(owner, name, value, allowed)


def interval(owner: str, name: str, value: Any, lo: float, hi: float) -> None:
    """Check a ``(low, high)`` tuple with ``lo <= low <= high <= hi``."""
    if (not isinstance(value, tuple) or len(value) != 2
            or not all(isinstance(v, numbers.Real) and not isinstance(v, bool) for v in value)
            or not lo <= value[0] <= value[1] <= hi):
        fail(owner, name, value, f"a tuple (low, high) with {lo} <= low <= high <= {hi}")


def choice(owner: str, name: str, value: Any, allowed: tuple) -> None:
    if value not in allowed:
        fail(owner, name, value, f"one of {list(allowed)}")
