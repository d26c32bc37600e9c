"""Elementary functions that take a Python float or a numpy array.

The paper's equations are written once (``trajectory.py``, ``kinematics.py``, ...) and serve two
callers: the controller, which evaluates them per leg on Python floats at the control rate, where
``math`` is about 20x faster than numpy's call overhead; and tests and plots, which pass arrays.
"""

from __future__ import annotations

import math

import numpy as np


def sin(x):
    return math.sin(x) if type(x) is float else np.sin(x)


def cos(x):
    return math.cos(x) if type(x) is float else np.cos(x)


def sqrt(x):
    return math.sqrt(x) if type(x) is float else np.sqrt(x)


def atan2(y, x):
    return math.atan2(y, x) if type(y) is float and type(x) is float else np.arctan2(y, x)


def acos(x):
    return math.acos(x) if type(x) is float else np.arccos(x)


def where(condition, a, b):
    """``a`` where ``condition`` holds, else ``b`` (a conditional expression for scalars)."""
    if type(condition) is bool:
        return a if condition else b
    return np.where(condition, a, b)


def clip(x, lo: float, hi: float):
    if type(x) is float:
        return lo if x < lo else (hi if x > hi else x)
    return np.clip(x, lo, hi)


def maximum(x, lo: float):
    if type(x) is float:
        return x if x > lo else lo
    return np.maximum(x, lo)
