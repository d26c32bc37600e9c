"""A cheap stand-in for HunterEnv in evolve's tests (registered as ``FakeHunter-v0``; reach it as
``"evolve_fake_env:FakeHunter-v0"`` from any process with this folder on the path).

Same action layout as hunter_env's (names, bounds), declared the way evolve reads it (the
classmethod ``action_contract()``, evolve/config/envs.py), the same info keys, an analytic score
with a known optimum, and fault injection: ``unstable_above`` / ``raise_above`` /
``crash_above`` map an action component to a threshold above which a step reports
``sim_unstable``, raises, or kills its process; ``crash_on_init`` kills the process that builds
the env; ``step_sleep_s`` makes episodes slow; ``noise``
adds a reset-seed-dependent offset to S_theta (so a test can see which reset seed was used).

Scenarios: the domain randomization arguments of HunterEnv (``slope_jitter_deg``,
``friction_range``, ``trunk_mass_scale_range``, ``reset_noise_scale``), when set, each add a
uniform draw at reset (after the noise's) to the offset, and ``course_offsets`` (course name ->
number) adds a course's. Outcomes: with ``goal_steps`` the episode reaches the end (terminated,
``is_success``) at that step, with ``fall_below`` a step whose S_theta is below it falls
(terminated, ``fell``); with either, info also has the measured angles ``max_pitch_deg`` etc.

``FakeGaitHunter-v0`` (:class:`FakeGaitHunterEnv`) is the same env with HunterEnv's gait options:
it declares ``gait_option_contract()``, reads ``reset(options={"gait": {...}})`` (S_theta then
has :func:`gait_offset` added; info ``gait`` the options as used) and declares its
``randomization_draw`` (the slope angle 15 deg + its jitter draw, the friction draw), so that
stratified scenarios can be chosen on it. ``FakeHunter-v0`` declares neither and ignores options.
"""

from __future__ import annotations

import os
import time
from typing import NamedTuple

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding

ACTION_NAMES = (
    "stride_m",
    "foot_height_m",
    "initial_position_m",
    "bending_m",
    "mass_kg",
    "stiffness_n_per_m",
)
ACTION_LOW = np.array([0.065, 0.030, 0.440, 0.110, 5.0, 1500.0])
ACTION_HIGH = np.array([0.085, 0.080, 0.450, 0.140, 40.0, 4500.0])
#: where S_theta peaks (at 100 + the reset offset)
OPTIMUM = np.array([0.080, 0.050, 0.445, 0.130, 18.43, 2857.54])
ENV_ID = "FakeHunter-v0"
QUALIFIED_ID = f"evolve_fake_env:{ENV_ID}"


def fake_score(action, offset: float = 0.0) -> dict[str, float]:
    """The fake Eq (4): S_theta = 100 / (1 + 10 |x - x*|^2) + offset on the normalised action,
    S_vmax = 10 x_stride, S_vmin = 0."""
    x = (np.asarray(action, dtype=float) - ACTION_LOW) / (ACTION_HIGH - ACTION_LOW)
    o = (OPTIMUM - ACTION_LOW) / (ACTION_HIGH - ACTION_LOW)
    s_theta = 100.0 / (1.0 + 10.0 * float(np.sum((x - o) ** 2))) + offset
    s_vmax = 10.0 * float(x[0])
    return {"S_theta": s_theta, "S_vmin": 0.0, "S_vmax": s_vmax, "S_t": s_theta + s_vmax}


class Contract(NamedTuple):
    """The action contract evolve reads: names, lower and upper bounds."""

    names: tuple[str, ...]
    low: tuple[float, ...]
    high: tuple[float, ...]


class FakeHunterEnv(gym.Env):
    metadata = {"render_modes": []}
    #: envs built in this process so far
    instances = 0

    @classmethod
    def action_contract(cls) -> Contract:
        return Contract(ACTION_NAMES, tuple(ACTION_LOW.tolist()), tuple(ACTION_HIGH.tolist()))

    def __init__(
        self,
        course: str = "slope1",
        *,
        noise: float = 0.0,
        unstable_above: dict | None = None,
        raise_above: dict | None = None,
        crash_above: dict | None = None,
        step_sleep_s: float = 0.0,
        crash_on_init: bool = False,
        slope_jitter_deg: float = 0.0,
        friction_range: tuple[float, float] | None = None,
        trunk_mass_scale_range: tuple[float, float] | None = None,
        reset_noise_scale: float = 0.0,
        course_offsets: dict | None = None,
        goal_steps: int | None = None,
        fall_below: float | None = None,
        render_mode: str | None = None,
    ) -> None:
        if crash_on_init:
            os._exit(18)
        if course not in ("flat", "slope1", "slope2"):
            raise ValueError(f"FakeHunterEnv argument course: unknown course {course!r}")
        if step_sleep_s < 0:
            raise ValueError("FakeHunterEnv argument step_sleep_s must be >= 0")
        FakeHunterEnv.instances += 1
        self.instance = FakeHunterEnv.instances
        self.noise = noise
        self.faults = {
            "unstable": unstable_above or {},
            "raise": raise_above or {},
            "crash": crash_above or {},
        }
        self.step_sleep_s = step_sleep_s
        #: (scale, low, high) of each randomization set: a uniform draw in [low, high] x scale
        self.draws = [
            (scale, low, high)
            for scale, (low, high), on in (
                (1.0, (-slope_jitter_deg, slope_jitter_deg), slope_jitter_deg > 0),
                (10.0, friction_range or (0, 0), friction_range is not None),
                (10.0, trunk_mass_scale_range or (0, 0), trunk_mass_scale_range is not None),
                (100.0, (-reset_noise_scale, reset_noise_scale), reset_noise_scale > 0),
            )
            if on
        ]
        self.course_offset = (course_offsets or {}).get(course, 0.0)
        self.goal_steps, self.fall_below = goal_steps, fall_below
        self.steps = 0
        self.action_space = spaces.Box(ACTION_LOW.copy(), ACTION_HIGH.copy(), dtype=np.float64)
        self.observation_space = spaces.Box(-np.inf, np.inf, (1,), dtype=np.float64)
        self.offset = 0.0

    def _triggered(self, kind: str, action: np.ndarray) -> bool:
        return any(
            action[ACTION_NAMES.index(name)] > threshold
            for name, threshold in self.faults[kind].items()
        )

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.offset = self.noise * float(self.np_random.normal())
        for scale, low, high in self.draws:
            self.offset += scale * float(self.np_random.uniform(low, high))
        self.offset += self.course_offset
        self.steps = 0
        return np.zeros(1), {}

    def step(self, action):
        a = np.clip(np.asarray(action, dtype=np.float64), ACTION_LOW, ACTION_HIGH)
        if self.step_sleep_s:
            time.sleep(self.step_sleep_s)
        if self._triggered("crash", a):
            os._exit(17)
        if self._triggered("raise", a):
            raise RuntimeError("injected fault")
        info = {
            **fake_score(a, self.offset),
            "env_instance": self.instance,
            "stage": "flat",
            "sim_unstable": self._triggered("unstable", a),
        }
        self.steps += 1
        ended = bool(info["sim_unstable"])
        if self.goal_steps is not None or self.fall_below is not None:
            fell = self.fall_below is not None and info["S_theta"] < self.fall_below
            success = not fell and self.steps == self.goal_steps
            ended = ended or fell or success
            off = abs(self.offset)
            info.update(
                is_success=success,
                fell=fell,
                max_pitch_deg=3.0 * off,
                max_roll_deg=off,
                max_yaw_deg=2.0 * off,
                min_velocity_m_s=-0.01 * off,
            )
        return np.zeros(1), 0.0, ended, False, info


GAIT_NAMES = ("period_s", "beta", "gamma")
GAIT_LOW, GAIT_HIGH = (0.5, 1.0, 1.0), (1.0, 30.0, 10.0)
GAIT_DEFAULT = {"period_s": 0.8, "beta": 10.0, "gamma": 4.0}
#: where the gait offset peaks (at 0)
GAIT_OPTIMUM = {"period_s": 0.64, "beta": 9.0, "gamma": 3.5}
GAIT_ENV_ID = "FakeGaitHunter-v0"
GAIT_QUALIFIED_ID = f"evolve_fake_env:{GAIT_ENV_ID}"
#: the base angle of the fake's one sloped segment (deg)
SLOPE_DEG = 15.0


def gait_offset(gait: dict) -> float:
    """-10 x the squared normalised distance of the gait options from :data:`GAIT_OPTIMUM`."""
    return -10.0 * sum(
        ((gait[n] - GAIT_OPTIMUM[n]) / (hi - lo)) ** 2
        for n, lo, hi in zip(GAIT_NAMES, GAIT_LOW, GAIT_HIGH, strict=True)
    )


class Draw(NamedTuple):
    first_slope_deg: float | None
    friction: float | None


class FakeGaitHunterEnv(FakeHunterEnv):
    @classmethod
    def gait_option_contract(cls) -> Contract:
        return Contract(GAIT_NAMES, GAIT_LOW, GAIT_HIGH)

    @staticmethod
    def randomization_draw(
        seed: int,
        course: str = "slope1",
        *,
        slope_jitter_deg: float = 0.0,
        friction_range=None,
        trunk_mass_scale_range=None,
    ) -> Draw:
        """What :meth:`reset` draws for ``seed`` (after the noise's normal draw)."""
        rng, _ = seeding.np_random(int(seed))
        rng.normal()
        angle = SLOPE_DEG
        if slope_jitter_deg > 0:
            angle += float(rng.uniform(-slope_jitter_deg, slope_jitter_deg))
        friction = float(rng.uniform(*friction_range)) if friction_range is not None else None
        return Draw(angle, friction)

    def reset(self, *, seed=None, options=None):
        gait = dict(GAIT_DEFAULT)
        unknown = set(options or {}) - {"gait"} or set((options or {}).get("gait") or {}) - set(
            GAIT_NAMES
        )
        if unknown:
            raise ValueError(f"FakeGaitHunterEnv reset options: unknown {sorted(unknown)}")
        gait.update({k: float(v) for k, v in ((options or {}).get("gait") or {}).items()})
        self.gait = gait
        obs, info = super().reset(seed=seed)
        self.offset += gait_offset(gait)
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = super().step(action)
        return obs, reward, terminated, truncated, {**info, "gait": dict(self.gait)}


if ENV_ID not in gym.registry:
    gym.register(ENV_ID, entry_point="evolve_fake_env:FakeHunterEnv", max_episode_steps=2)
if GAIT_ENV_ID not in gym.registry:
    gym.register(GAIT_ENV_ID, entry_point="evolve_fake_env:FakeGaitHunterEnv", max_episode_steps=2)
