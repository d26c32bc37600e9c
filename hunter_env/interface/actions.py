"""The env's action: the gait parameters the agent picks (names and bounds in
:mod:`hunter_env.names`), the two reference gaits, the per-step check, and the normalized gait
action (``action_mode="normalized"``): [-1, 1] per component, 0 the default gait."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np
from gymnasium import spaces

from hunter_env.control.gait import GaitParams
from hunter_env.names import ACTION_DTYPE, ACTION_HIGH, ACTION_LOW, ACTION_NAMES, PAPER_ACTION


def paper_action() -> np.ndarray:
    """The paper's Sec III.E gait (:data:`~hunter_env.names.PAPER_ACTION`) clipped into the
    action box."""
    return np.clip(np.array(PAPER_ACTION, dtype=np.float64), ACTION_LOW, ACTION_HIGH)


def default_action() -> np.ndarray:
    """The controller's default gait (:class:`GaitParams` defaults: the paper's Sec III.E values
    but for h_f, hunter_env/assets/README.md "Deviations"), as an action."""
    defaults = GaitParams()
    return np.array([getattr(defaults, n) for n in ACTION_NAMES], dtype=np.float64)


def action_space() -> spaces.Box:
    """The action space: :data:`~hunter_env.names.ACTION_DTYPE` (float32), physical units, its
    bounds those of the box rounded outward to float32, so that it holds the float32 rounding
    of every action in the box. The box itself (:func:`clip_action`) stays float64."""
    low = ACTION_LOW.astype(ACTION_DTYPE)
    high = ACTION_HIGH.astype(ACTION_DTYPE)
    low = np.where(low > ACTION_LOW, np.nextafter(low, ACTION_DTYPE(-np.inf)), low)
    high = np.where(high < ACTION_HIGH, np.nextafter(high, ACTION_DTYPE(np.inf)), high)
    return spaces.Box(low, high, dtype=ACTION_DTYPE)


def clip_action(action: Any) -> np.ndarray:
    """The action as float64 (a float32 one converted exactly, a float64 one unrounded), clipped
    into the box; ValueError on a bad shape, a dtype that is not real numbers (complex, bool,
    strings) or a non-finite component."""
    return np.clip(_checked(action), ACTION_LOW, ACTION_HIGH)


def _checked(action: Any) -> np.ndarray:
    """The action as float64; ValueError on a bad shape, a dtype that is not real numbers or a
    non-finite component."""
    raw = np.asarray(action)
    if raw.dtype.kind not in "fiu":  # float, signed and unsigned int
        raise ValueError(
            f"action must be real numbers (a float or int array); got dtype {raw.dtype}"
        )
    a = raw.astype(np.float64)
    if a.shape != (len(ACTION_NAMES),):
        raise ValueError(
            f"action must have shape ({len(ACTION_NAMES)},): "
            f"{', '.join(ACTION_NAMES)}; got shape {a.shape}"
        )
    bad = [
        f"{n} = {v!r}"
        for n, v in zip(ACTION_NAMES, a.tolist(), strict=True)
        if not math.isfinite(v)
    ]
    if bad:
        raise ValueError(f"action component not finite: {', '.join(bad)}")
    return a


def gait_of(action: np.ndarray, base: GaitParams) -> GaitParams:
    """``base`` with the action's components (:data:`~hunter_env.names.ACTION_NAMES`) set."""
    return replace(base, **{n: float(v) for n, v in zip(ACTION_NAMES, action, strict=True)})


# -- the normalized gait action (``action_mode="normalized"``) ------------------------------------
#: the normalized action's bounds
NORMALIZED_LOW, NORMALIZED_HIGH = -1.0, 1.0


def normalized_action_space() -> spaces.Box:
    """The normalized action space: [-1, 1] per component, float32 (exact in float32)."""
    shape = (len(ACTION_NAMES),)
    return spaces.Box(
        np.full(shape, NORMALIZED_LOW, dtype=ACTION_DTYPE),
        np.full(shape, NORMALIZED_HIGH, dtype=ACTION_DTYPE),
        dtype=ACTION_DTYPE,
    )


def from_normalized(u: np.ndarray) -> np.ndarray:
    """Physical action of a normalized one ``u`` (float64, each in [-1, 1]): piecewise linear,
    0 -> the default gait, -1 -> the box's low, +1 -> its high, written as the interpolation
    d (1 - |u|) + bound |u| so that the three are exact in floating point."""
    u = np.asarray(u, dtype=np.float64)
    d = default_action()
    bound = np.where(u >= 0.0, ACTION_HIGH, ACTION_LOW)
    t = np.abs(u)
    return d * (1.0 - t) + bound * t


def to_normalized(action: np.ndarray) -> np.ndarray:
    """Normalized action of a physical one in the box: the inverse of :func:`from_normalized`
    (the default gait -> 0, the low and high bounds -> -1 and +1, exactly)."""
    a = np.asarray(action, dtype=np.float64)
    d = default_action()
    span = np.where(a >= d, ACTION_HIGH - d, d - ACTION_LOW)
    return (a - d) / span


def clip_normalized(action: Any) -> np.ndarray:
    """A normalized action checked as :func:`clip_action` checks a physical one, as float64,
    clipped into [-1, 1]."""
    a = _checked(action)
    return np.clip(a, NORMALIZED_LOW, NORMALIZED_HIGH)
