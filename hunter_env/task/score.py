"""The paper's score, Eq (4), and how an episode is read for it.

    S_t     = S_theta + S_vmin + S_vmax
    S_theta = 100 / ((w1 P + w2 R + w3 Y) + 1)
    S_vmin  = 100 alpha1 / max(|V1|, v_floor)
    S_vmax  = 100 alpha2 V2

What an episode measures (:class:`ScoreTracker`, :class:`Measured`): the maximum |pitch|, |roll|,
|yaw| during the trot, in **degrees** (yaw relative to the heading at the start, wrapped to
+-180), and the minimum and maximum forward velocity along the course, in m/s, of the *gait-cycle
average* velocity (s(t) - s(t - T)) / T, with s the distance along the course surface and T the
gait period, recorded once the gait has run one full period after its start-up ramp. The average
removes the trot's within-cycle surge, so a negative one means the robot lost ground over a whole
cycle (it slipped back), not that the trunk rocked. |V1| is floored at ``v_floor`` (m/s), so a
velocity a hair below zero cannot explode S_vmin.

What Eq (4)'s P, R, Y, V1, V2 are for an episode is a reading (:func:`read_episode`), chosen by
``ScoreParams.score_reading``:

- ``"monotone"`` (the default): P, R, Y as measured; V1 = min(0, the minimum) and V2 = max(0, the
  maximum), both 0 before the first cycle average. A gait that never slips back reads V1 = 0 and
  scores the largest S_vmin there is, 100 alpha1 / v_floor; S_vmin never increases with the
  backward speed. An episode that falls (the task's FELL event) is read at the fall as the worst
  trot short of a fall: P = R = the fall angle limit (50 deg), Y = 180 deg, an unbounded slip
  (S_vmin = 0) and V2 = 0, so S_t(fall) = 100 / (50 w1 + 50 w2 + 180 w3 + 1).
- ``"paper"``: the paper's words, "if V1 or V2 does not exist, S_vmin and S_vmax become each
  zero". V1 exists only when the minimum is < 0, V2 only when the maximum is >= 0; a fall is read
  as measured. A gait that never slips back scores S_vmin = 0, less than one that slips back a few
  mm/s (up to 10), and a fall can outscore a finish.

**A fall never outscores an episode that did not fall** (monotone reading; on the same scenario
or any other). Proof: the task checks the fall at every sample the tracker takes, so an episode
that did not fall (it reached the goal, or ran out of time) never had |pitch| or |roll| above the
fall limit: P, R <= 50; its yaw is wrapped: Y <= 180. With w1, w2, w3 >= 0 its S_theta =
100 / (w1 P + w2 R + w3 Y + 1) >= 100 / (50 w1 + 50 w2 + 180 w3 + 1) = S_t(fall); its S_vmin >= 0
and its S_vmax >= 0 (alpha1, alpha2 >= 0, V2 >= 0), so its S_t >= S_t(fall). Rounding does not
break it: each operation (degrees, products with weights >= 0, sums, 100 / x) is monotone in IEEE
arithmetic, and the limit is read as ``math.degrees`` of the very radians the task compares with.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from hunter_env import _validate as check
from hunter_env import clock
from hunter_env.compiled.jit import jit
from hunter_env.compiled.layout import Layout

#: the readings of an episode for Eq (4) (``ScoreParams.score_reading``), the default first
SCORE_READINGS = ("monotone", "paper")
#: Y of a fall under the monotone reading (deg): the largest |yaw| there is, wrapped
FALL_YAW_DEG = 180.0


@dataclass(frozen=True)
class ScoreParams:
    """Weights and gains of Eq (4) and the episode's reading; angles in degrees, velocities in
    m/s. The one home of their defaults."""

    w1: float = 1.0
    w2: float = 1.0
    w3: float = 1.0
    #: S_vmin gain (m/s): S_vmin = 100 alpha1 / max(|V1|, v_floor). alpha1, alpha2: the weight
    #: study's pick of 2026-12-15 (``evolve reproduce --only weights``), kept although today's
    #: study picks others; why, with its numbers: docs/results.md "The weights of Eq (4)"
    alpha1: float = 0.003
    #: S_vmax gain (s/m): S_vmax = 100 alpha2 V2
    alpha2: float = 0.15
    #: floor on |V1| (m/s)
    v_floor: float = 0.01
    #: what P, R, Y, V1, V2 are for an episode, one of SCORE_READINGS (:func:`read_episode`)
    score_reading: str = "monotone"

    def __post_init__(self) -> None:
        for name in ("w1", "w2", "w3", "alpha1", "alpha2"):
            check.number("score parameter", name, getattr(self, name))
        check.number("score parameter", "v_floor", self.v_floor, strict=True, what="number of m/s")
        if self.score_reading not in SCORE_READINGS:
            allowed = " or ".join(repr(r) for r in SCORE_READINGS)
            raise ValueError(
                f"score parameter score_reading must be {allowed}, got {self.score_reading!r}"
            )


@dataclass(frozen=True)
class Measured:
    """What an episode measured: the maximum |pitch|, |roll|, |yaw| (deg) and the minimum and
    maximum cycle-average velocity (m/s; None before the first)."""

    pitch_deg: float
    roll_deg: float
    yaw_deg: float
    v_min: float | None
    v_max: float | None


@dataclass(frozen=True)
class Reading:
    """Eq (4)'s inputs for an episode: P, R, Y (deg), V1, V2 (m/s). A V1 or V2 of None has no
    finite value and its term is 0: under the paper reading it does not exist, under the
    monotone one V1 is None only on a fall (the slip is unbounded)."""

    p_deg: float
    r_deg: float
    y_deg: float
    v1: float | None
    v2: float | None


# -- the reading: what P, R, Y, V1, V2 are for an episode --------------------------------------
def read_angles(
    m: Measured, params: ScoreParams, fall_angle_deg: float | None = None
) -> tuple[float, float, float]:
    """Eq (4)'s P, R, Y (deg): as measured; a fall (``fall_angle_deg``: the |pitch|, |roll|
    limit it passed) under the monotone reading: that limit for P and R, 180 for Y."""
    if fall_angle_deg is not None and params.score_reading == "monotone":
        return fall_angle_deg, fall_angle_deg, FALL_YAW_DEG
    return m.pitch_deg, m.roll_deg, m.yaw_deg


def read_v1(m: Measured, params: ScoreParams, fell: bool = False) -> float | None:
    """Eq (4)'s V1 (m/s). Monotone: min(0, the minimum), 0 before the first cycle average, None
    on a fall (unbounded: S_vmin = 0). Paper: the minimum if it is < 0, else None (it does not
    exist)."""
    if params.score_reading == "monotone":
        return None if fell else min(0.0, 0.0 if m.v_min is None else m.v_min)
    return m.v_min if m.v_min is not None and m.v_min < 0.0 else None


def read_v2(m: Measured, params: ScoreParams, fell: bool = False) -> float | None:
    """Eq (4)'s V2 (m/s). Monotone: max(0, the maximum), 0 before the first cycle average and on
    a fall. Paper: the maximum if it is >= 0, else None (it does not exist)."""
    if params.score_reading == "monotone":
        return 0.0 if fell or m.v_max is None else max(0.0, m.v_max)
    return m.v_max if m.v_max is not None and m.v_max >= 0.0 else None


def read_episode(m: Measured, params: ScoreParams, fall_angle_deg: float | None = None) -> Reading:
    """Eq (4)'s P, R, Y, V1, V2 of an episode that measured ``m``, and fell at the |pitch|,
    |roll| limit ``fall_angle_deg`` (deg; None: it did not fall)."""
    fell = fall_angle_deg is not None
    return Reading(
        *read_angles(m, params, fall_angle_deg), read_v1(m, params, fell), read_v2(m, params, fell)
    )


# -- Eq (4) -------------------------------------------------------------------------------------
def stability_score(p_deg: float, r_deg: float, y_deg: float, params: ScoreParams) -> float:
    """Eq (4): S_theta = 100 / ((w1 P + w2 R + w3 Y) + 1), angles in degrees."""
    return 100.0 / ((params.w1 * p_deg + params.w2 * r_deg + params.w3 * y_deg) + 1.0)


def min_velocity_score(v1: float | None, params: ScoreParams) -> float:
    """Eq (4): S_vmin = 100 alpha1 / max(|V1|, v_floor); V1 None (no finite V1) -> 0."""
    if v1 is None:
        return 0.0
    return 100.0 * params.alpha1 / max(abs(v1), params.v_floor)


def max_velocity_score(v2: float | None, params: ScoreParams) -> float:
    """Eq (4): S_vmax = 100 alpha2 V2; V2 None (never forward, paper reading) -> 0."""
    return 0.0 if v2 is None else 100.0 * params.alpha2 * v2


def total_score(s_theta: float, s_vmin: float, s_vmax: float) -> float:
    """Eq (4): S_t = S_theta + S_vmin + S_vmax."""
    return s_theta + s_vmin + s_vmax


def fall_score(params: ScoreParams, fall_angle_deg: float) -> float:
    """Eq (4)'s S_t of a fall under the monotone reading: 100 / (w1 a + w2 a + w3 180 + 1) with
    a = ``fall_angle_deg``; no episode that did not fall scores less (the module's proof)."""
    return stability_score(fall_angle_deg, fall_angle_deg, FALL_YAW_DEG, params)


#: S_finish's weight of reaching the goal: above what every other term of K <= 40 episodes can
#: differ by (each episode's progress term <= 100 and S_t <= 150: K (100 + 150) = 10 000)
FINISH_BONUS = 10_000.0


def finish_score(reached: bool, progress: float, s_t: float) -> float:
    """Beyond the paper: a fitness that ranks finishing first (docs/balance.md "A fitness that
    ranks finishing first"). 100 ``progress`` (the share of the start's distance to the goal
    covered, 0-1) for every episode, plus :data:`FINISH_BONUS` + S_t for one that reached the
    end. Its mean over K scenarios ranks a genome that reaches more of them above one that
    reaches fewer, then by S_t among equal finishers, and by progress among stalls and falls:
    a stall far up a slope outranks a fall at its foot, and no stall outranks a finish."""
    share = min(1.0, max(0.0, progress))
    return 100.0 * share + ((FINISH_BONUS + s_t) if reached else 0.0)


def score_terms(reading: Reading, params: ScoreParams) -> dict[str, float]:
    """Eq (4) of ``reading``: S_theta, S_vmin, S_vmax, S_t."""
    s_theta = stability_score(reading.p_deg, reading.r_deg, reading.y_deg, params)
    s_vmin = min_velocity_score(reading.v1, params)
    s_vmax = max_velocity_score(reading.v2, params)
    return {
        "S_theta": s_theta,
        "S_vmin": s_vmin,
        "S_vmax": s_vmax,
        "S_t": total_score(s_theta, s_vmin, s_vmax),
    }


# -- the tracker --------------------------------------------------------------------------------
#: the tracker's state, one float64 array (:func:`track_sample` updates it in compiled code)
TRACKER = Layout("score tracker state")
T_MAX_ROLL = TRACKER.slot("max_roll_rad")
T_MAX_PITCH = TRACKER.slot("max_pitch_rad")
T_MAX_YAW = TRACKER.slot("max_yaw_rad")
T_V_MIN = TRACKER.slot("v_min_m_s")
T_V_MAX = TRACKER.slot("v_max_m_s")
#: the latest cycle-average velocity (m/s)
T_VELOCITY = TRACKER.slot("velocity_m_s")
#: the ring's next slot and the samples taken
T_SLOT = TRACKER.slot("slot")
T_SAMPLES = TRACKER.slot("samples")
#: the window (control steps), the period (s) and the warm-up (s)
T_WINDOW = TRACKER.slot("window")
T_PERIOD = TRACKER.slot("period_s")
T_WARMUP = TRACKER.slot("warmup_s")
TRACKER_STATE_SIZE = TRACKER.size


class TrackerArrays(NamedTuple):
    """What compiled code updates of a :class:`ScoreTracker` (:func:`track_sample`)."""

    #: the state, layout :data:`TRACKER`
    state: np.ndarray
    #: the last period's distances along the course (m), one per control step
    ring: np.ndarray


@jit
def track_sample(state, ring, t_s, distance_m, roll, pitch, yaw):
    """One sample of the tracker ``state`` (layout ``T_*``) after a control step at time
    ``t_s``: the running maxima of |roll|, |pitch|, |yaw| (rad), and, once ``ring`` holds a
    whole period of distances along the course (m), the cycle-average velocity, whose minimum
    and maximum count from one period after the warm-up on."""
    a = abs(roll)
    if a > state[T_MAX_ROLL]:
        state[T_MAX_ROLL] = a
    a = abs(pitch)
    if a > state[T_MAX_PITCH]:
        state[T_MAX_PITCH] = a
    a = abs(yaw)
    if a > state[T_MAX_YAW]:
        state[T_MAX_YAW] = a
    slot, window = int(state[T_SLOT]), int(state[T_WINDOW])
    oldest = ring[slot]
    ring[slot] = distance_m
    state[T_SLOT] = (slot + 1) % window
    state[T_SAMPLES] += 1.0
    if state[T_SAMPLES] >= window:
        velocity = (distance_m - oldest) / state[T_PERIOD]
        state[T_VELOCITY] = velocity
        if t_s >= state[T_WARMUP] + state[T_PERIOD]:
            if velocity < state[T_V_MIN]:
                state[T_V_MIN] = velocity
            if velocity > state[T_V_MAX]:
                state[T_V_MAX] = velocity


class ScoreTracker:
    """Measures P, R, Y and the cycle-average velocity over an episode at the control rate, and
    scores them (:meth:`breakdown`). Its state is one array (``state``, layout ``T_*``) and the
    ring of the last period's distances (``ring``), which compiled code may update through
    :func:`track_sample` as :meth:`update` does."""

    def __init__(
        self, params: ScoreParams, period_s: float, control_dt_s: float, warmup_s: float
    ) -> None:
        self.params = params
        self.window = clock.steps_in(period_s, control_dt_s)
        self.period_s = self.window * control_dt_s
        self.warmup_s = warmup_s
        self.ring = np.zeros(self.window)
        self.state = np.zeros(TRACKER_STATE_SIZE)
        self.state[T_WINDOW], self.state[T_PERIOD] = self.window, self.period_s
        self.state[T_WARMUP] = warmup_s
        #: the two arrays, as compiled code takes them
        self.arrays = TrackerArrays(self.state, self.ring)
        self.reset(0.0)

    def reset(self, distance_m: float) -> None:
        st = self.state
        st[T_MAX_ROLL] = st[T_MAX_PITCH] = st[T_MAX_YAW] = 0.0
        st[T_V_MIN], st[T_V_MAX], st[T_VELOCITY] = math.inf, -math.inf, 0.0
        st[T_SLOT] = st[T_SAMPLES] = 0.0
        self.ring[:] = distance_m

    def update(self, t_s: float, distance_m: float, roll: float, pitch: float, yaw: float) -> None:
        """One sample after a control step; angles in rad, distance along the course in m."""
        track_sample(self.state, self.ring, t_s, distance_m, roll, pitch, yaw)

    # the running values, as floats (rad, m/s)
    max_roll = property(lambda self: float(self.state[T_MAX_ROLL]))
    max_pitch = property(lambda self: float(self.state[T_MAX_PITCH]))
    max_yaw = property(lambda self: float(self.state[T_MAX_YAW]))
    v_min = property(lambda self: float(self.state[T_V_MIN]))
    v_max = property(lambda self: float(self.state[T_V_MAX]))
    velocity = property(lambda self: float(self.state[T_VELOCITY]))

    def measured(self) -> Measured:
        """The episode's measurements so far (angles in degrees)."""
        return Measured(
            math.degrees(self.max_pitch),
            math.degrees(self.max_roll),
            math.degrees(self.max_yaw),
            self.v_min if math.isfinite(self.v_min) else None,
            self.v_max if math.isfinite(self.v_max) else None,
        )

    def breakdown(self, fall_angle_deg: float | None = None) -> dict[str, float]:
        """Eq (4) of the episode so far, plain floats: S_theta, S_vmin, S_vmax, S_t, the READ
        P, R, Y (deg), V1, V2 (m/s) Eq (4) used (:data:`hunter_env.names.SCORE_KEYS`), then the
        MEASURED ones (:data:`hunter_env.names.MEASURED_KEYS`). ``fall_angle_deg``: the episode
        fell past that |pitch|, |roll| limit (deg); None: it did not.

        A V1 or V2 without a finite value (None in :class:`Reading`) is reported as 0.0, and so
        are the measured velocities before the first cycle average: its term is 0 as a V2 of 0.0
        would score. (NaN would break equality of infos in Gymnasium's determinism checks and
        JSON logs.)
        """
        m = self.measured()
        reading = read_episode(m, self.params, fall_angle_deg)
        values = {
            **score_terms(reading, self.params),
            "P": reading.p_deg,
            "R": reading.r_deg,
            "Y": reading.y_deg,
            "V1": 0.0 if reading.v1 is None else reading.v1,
            "V2": 0.0 if reading.v2 is None else reading.v2,
            "max_pitch_deg": m.pitch_deg,
            "max_roll_deg": m.roll_deg,
            "max_yaw_deg": m.yaw_deg,
            "min_velocity_m_s": 0.0 if m.v_min is None else m.v_min,
            "max_velocity_m_s": 0.0 if m.v_max is None else m.v_max,
        }
        return {k: float(v) for k, v in values.items()}
