"""Elementary functions that take a float or a numpy array, in Python and in compiled code.

The paper's equations are written once (``trajectory.py``, ``kinematics.py``, ...) and serve two
callers: the control step, which evaluates them per leg on floats, and tests and plots, which pass
arrays. Compiled (``compiled/jit.py``), each function here becomes ``math``'s on a number and
numpy's on an array, chosen once per argument type when numba compiles the caller (the
``numba.extending.overload`` below); as plain Python (``NUMBA_DISABLE_JIT=1``) the same choice is
made at every call. Either way a float goes through ``math`` (the C library), so both paths give
the same bits.
"""

from __future__ import annotations

import math

import numpy as np
from numba import types
from numba.extending import overload


def _scalar(x) -> bool:
    return isinstance(x, (float, int, np.floating, np.integer, np.bool_))


def sin(x):
    return math.sin(x) if _scalar(x) else np.sin(x)


def cos(x):
    return math.cos(x) if _scalar(x) else np.cos(x)


def sqrt(x):
    return math.sqrt(x) if _scalar(x) else np.sqrt(x)


def atan2(y, x):
    return math.atan2(y, x) if _scalar(y) and _scalar(x) else np.arctan2(y, x)


def acos(x):
    return math.acos(x) if _scalar(x) else np.arccos(x)


def where(condition, a, b):
    """``a`` where ``condition`` holds, else ``b`` (a conditional expression for scalars)."""
    if _scalar(condition):
        return a if condition else b
    return np.where(condition, a, b)


def clip(x, lo: float, hi: float):
    if _scalar(x):
        return lo if x < lo else (hi if x > hi else x)
    return np.clip(x, lo, hi)


def maximum(x, lo: float):
    if _scalar(x):
        return x if x > lo else lo
    return np.maximum(x, lo)


def full_like(x, value: float):
    """``value`` for a scalar ``x``, an array of ``value`` shaped like an array ``x``."""
    if _scalar(x):
        return value
    return np.full_like(x, value, dtype=np.float64)


# -- compiled: numba picks the implementation by the argument types -----------------------------
def _number(*args) -> bool:
    return all(isinstance(a, (types.Number, types.Boolean)) for a in args)


@overload(sin)
def _sin(x):
    return (lambda x: math.sin(x)) if _number(x) else (lambda x: np.sin(x))


@overload(cos)
def _cos(x):
    return (lambda x: math.cos(x)) if _number(x) else (lambda x: np.cos(x))


@overload(sqrt)
def _sqrt(x):
    return (lambda x: math.sqrt(x)) if _number(x) else (lambda x: np.sqrt(x))


@overload(atan2)
def _atan2(y, x):
    return (lambda y, x: math.atan2(y, x)) if _number(y, x) else (lambda y, x: np.arctan2(y, x))


@overload(acos)
def _acos(x):
    return (lambda x: math.acos(x)) if _number(x) else (lambda x: np.arccos(x))


@overload(where)
def _where(condition, a, b):
    if _number(condition):
        return lambda condition, a, b: a if condition else b
    return lambda condition, a, b: np.where(condition, a, b)


@overload(clip)
def _clip(x, lo, hi):
    if _number(x):
        return lambda x, lo, hi: lo if x < lo else (hi if x > hi else x)
    return lambda x, lo, hi: np.clip(x, lo, hi)


@overload(maximum)
def _maximum(x, lo):
    if _number(x):
        return lambda x, lo: x if x > lo else lo
    return lambda x, lo: np.maximum(x, lo)


@overload(full_like)
def _full_like(x, value):
    if _number(x):
        return lambda x, value: value
    return lambda x, value: np.full_like(x, value, dtype=np.float64)
