"""The env's pushes: the ``pushes`` and ``random_pushes`` keywords, checked, and the schedule an
episode draws from them at reset (:func:`draw_schedule`).

A push is an impulse (N s) in a horizontal direction (deg from +x toward +y: 90 pushes the robot
to its left) over a duration (ms), at a time (s since the reset) or at a gait phase (``cycle``,
a whole number, and ``phase`` in [0, 1): the time (cycle + phase) T of the episode's period).
The simulation applies it as a constant force on the trunk's centre of mass over whole control
steps (:mod:`hunter_env.sim.pushes`): the duration rounds to a whole number of control steps
(at least one), the start to the nearest control step, and the force is the impulse over the
rounded duration, so the impulse is exact. Any of the numbers may be a [low, high] range, drawn
at each reset.

    pushes=[{"impulse_n_s": 24, "direction_deg": 90, "duration_ms": 100, "time_s": 3.0}]
    pushes=[{"impulse_n_s": 24, "direction_deg": -90, "cycle": 3, "phase": [0, 1]}]
    random_pushes={"rate_hz": 0.1, "impulse_n_s": [10, 24], "direction_deg": [0, 360]}

``random_pushes`` adds pushes at the times of a Poisson process of ``rate_hz`` from
``start_s`` (default: the end of the start-up ramp, 1 s) to the episode's time limit, each with
its impulse, direction and duration drawn. The draws come after the other randomization's, from
the env's ``np_random``: the same seed gives the same pushes, bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from hunter_env import _validate as check
from hunter_env.sim.pushes import Push
from hunter_env.world.ground import draw_level, level

ARG = check.ENV_ARGUMENT
#: the bounds of a push's numbers
MAX_IMPULSE_N_S = 500.0
MIN_DURATION_MS, MAX_DURATION_MS = 1.0, 2000.0
MAX_TIME_S = 3600.0
MAX_CYCLE = 10_000
#: the most pushes a schedule may hold, given or drawn
MAX_PUSHES = 1000
MAX_RATE_HZ = 10.0
DEFAULT_DURATION_MS = 100.0
#: random pushes start after the start-up ramp by default (s)
DEFAULT_START_S = 1.0

_PUSH_KEYS = ("impulse_n_s", "direction_deg", "duration_ms", "time_s", "cycle", "phase")
_RANDOM_KEYS = ("rate_hz", "impulse_n_s", "direction_deg", "duration_ms", "start_s")


@dataclass(frozen=True)
class PushSpec:
    """One push as given (each number, or a (low, high) range)."""

    impulse: float | tuple[float, float]
    direction: float | tuple[float, float]
    duration_ms: float | tuple[float, float]
    time_s: float | tuple[float, float] | None
    cycle: int | None
    phase: float | tuple[float, float] | None


@dataclass(frozen=True)
class RandomPushes:
    """``random_pushes`` as given."""

    rate_hz: float
    impulse: float | tuple[float, float]
    direction: float | tuple[float, float]
    duration_ms: float | tuple[float, float]
    start_s: float


def _mapping(where: str, value: Any, keys: tuple[str, ...]) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise ValueError(f"{where} must be a mapping with keys from {list(keys)}, got {value!r}")
    unknown = sorted(str(k) for k in value if k not in keys)
    if unknown:
        raise ValueError(f"{where}: unknown keys {unknown}; allowed: {list(keys)}")
    return value


def _common(where: str, spec: Mapping[str, Any], direction_default: Any = None) -> tuple:
    if "impulse_n_s" not in spec:
        raise ValueError(f"{where} needs impulse_n_s (N s)")
    impulse = level(f"{where}: impulse_n_s", spec["impulse_n_s"], 0.0, MAX_IMPULSE_N_S, "N s")
    direction = spec.get("direction_deg", direction_default)
    if direction is None:
        raise ValueError(f"{where} needs direction_deg (deg from +x toward +y)")
    direction = level(f"{where}: direction_deg", direction, -360.0, 360.0, "deg")
    duration = level(
        f"{where}: duration_ms",
        spec.get("duration_ms", DEFAULT_DURATION_MS),
        MIN_DURATION_MS,
        MAX_DURATION_MS,
        "ms",
    )
    return impulse, direction, duration


def parse_pushes(value: Any) -> tuple[PushSpec, ...]:
    """The ``pushes`` keyword (None or a list of mappings), checked."""
    if value is None:
        return ()
    if isinstance(value, (str, bytes, Mapping)) or not hasattr(value, "__iter__"):
        raise ValueError(f"{ARG} pushes must be a list of push mappings, got {value!r}")
    out = []
    for i, item in enumerate(value):
        where = f"{ARG} pushes[{i}]"
        if i >= MAX_PUSHES:
            raise ValueError(f"{ARG} pushes: at most {MAX_PUSHES} pushes")
        spec = _mapping(where, item, _PUSH_KEYS)
        impulse, direction, duration = _common(where, spec)
        timed, phased = "time_s" in spec, "cycle" in spec or "phase" in spec
        if timed == phased:
            raise ValueError(f"{where} needs either time_s, or cycle and phase (a gait phase)")
        time_s = cycle = phase = None
        if timed:
            time_s = level(f"{where}: time_s", spec["time_s"], 0.0, MAX_TIME_S, "s")
        else:
            cycle = spec.get("cycle")
            if isinstance(cycle, bool) or not isinstance(cycle, (int, np.integer)):
                raise ValueError(f"{where}: cycle must be a whole number 0..{MAX_CYCLE}")
            if not 0 <= int(cycle) <= MAX_CYCLE:
                raise ValueError(f"{where}: cycle must be a whole number 0..{MAX_CYCLE}")
            cycle = int(cycle)
            phase = level(f"{where}: phase", spec.get("phase", 0.0), 0.0, 1.0, "(of a cycle)")
        out.append(PushSpec(impulse, direction, duration, time_s, cycle, phase))
    return tuple(out)


def parse_random_pushes(value: Any) -> RandomPushes | None:
    """The ``random_pushes`` keyword (None or a mapping), checked."""
    if value is None:
        return None
    where = f"{ARG} random_pushes"
    spec = _mapping(where, value, _RANDOM_KEYS)
    if "rate_hz" not in spec:
        raise ValueError(f"{where} needs rate_hz (pushes per simulated second)")
    rate = level(f"{where}: rate_hz", spec["rate_hz"], 0.0, MAX_RATE_HZ, "Hz")
    if isinstance(rate, tuple) or rate <= 0.0:
        raise ValueError(f"{where}: rate_hz must be one number > 0 and <= {MAX_RATE_HZ:g}")
    impulse, direction, duration = _common(where, spec, direction_default=(0.0, 360.0))
    start = level(f"{where}: start_s", spec.get("start_s", DEFAULT_START_S), 0.0, MAX_TIME_S, "s")
    if isinstance(start, tuple):
        raise ValueError(f"{where}: start_s must be one number")
    return RandomPushes(rate, impulse, direction, duration, start)


def push(time_s: float, impulse: float, direction_deg: float, duration_ms: float, dt: float):
    """A :class:`~hunter_env.sim.pushes.Push` at control period ``dt``, and its record for
    ``info``: its start and duration rounded to control steps, the force the impulse over the
    rounded duration."""
    first = int(round(time_s / dt))
    steps = max(1, int(round(duration_ms / 1000.0 / dt)))
    a = math.radians(direction_deg)
    f = impulse / (steps * dt)
    force = (f * math.cos(a), f * math.sin(a), 0.0)
    record = {
        "time_s": first * dt,
        "duration_s": steps * dt,
        "impulse_n_s": impulse,
        "direction_deg": direction_deg,
        "force_n": list(force),
    }
    return Push(first, steps, force), record


def draw_schedule(
    pushes: tuple[PushSpec, ...],
    random_pushes: RandomPushes | None,
    rng: np.random.Generator,
    dt: float,
    period_s: float,
    horizon_s: float,
) -> tuple[tuple[Push, ...], list[dict]]:
    """An episode's pushes and their records, in time order: the given ones (their ranges drawn
    in the order given), then the random ones up to ``horizon_s`` (the episode's time limit)."""
    drawn = []
    for p in pushes:
        impulse = draw_level(p.impulse, rng)
        direction = draw_level(p.direction, rng)
        duration = draw_level(p.duration_ms, rng)
        if p.time_s is not None:
            time_s = draw_level(p.time_s, rng)
        else:
            time_s = (p.cycle + draw_level(p.phase, rng)) * period_s
        drawn.append((time_s, impulse, direction, duration))
    if random_pushes is not None:
        r, t = random_pushes, random_pushes.start_s
        while True:
            t += float(rng.exponential(1.0 / r.rate_hz))
            if t >= horizon_s:
                break
            if len(drawn) >= MAX_PUSHES:
                raise ValueError(
                    f"{ARG} random_pushes: more than {MAX_PUSHES} pushes in one episode; "
                    "lower rate_hz or the episode's time limit"
                )
            drawn.append(
                (t, draw_level(r.impulse, rng), draw_level(r.direction, rng),
                 draw_level(r.duration_ms, rng))
            )  # fmt: skip
    made = sorted((push(*d, dt) for d in drawn), key=lambda pr: pr[0].first_step)
    return tuple(p for p, _ in made), [r for _, r in made]
