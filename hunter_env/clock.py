"""Durations on a fixed-step clock: the one home of "a period is a whole number of steps" (the
gait period on the control clock, the control period on the physics clock)."""

from __future__ import annotations

#: how far a step count may be from a whole number and still be whole (float division noise:
#: 0.006 / 0.002 is 2.9999999999999996)
WHOLE_TOLERANCE = 1e-6


def steps_in(duration_s: float, step_s: float) -> int:
    """The nearest whole number n >= 1 of steps of ``step_s`` in ``duration_s``."""
    return max(1, round(duration_s / step_s))


def is_whole(duration_s: float, step_s: float) -> bool:
    """``duration_s`` is a whole number >= 1 of steps of ``step_s`` (to float noise)."""
    n = duration_s / step_s
    return abs(n - round(n)) <= WHOLE_TOLERANCE and round(n) >= 1


def whole_period(duration_s: float, step_s: float) -> float:
    """``duration_s`` rounded to the nearest whole number of steps, :func:`steps_in` ``step_s``
    (s), written to 12 decimals so that 0.643 s at 0.01 s reads 0.64, not 0.6400000000000001."""
    return round(steps_in(duration_s, step_s) * step_s, 12)
