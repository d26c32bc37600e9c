"""The Gymnasium env: HUNTER trots a course; the action is the gait, the reward is Eq (4).

Ids (registered in ``hunter_env/__init__.py``): ``HunterSlope-v0`` (course ``slope1``),
``HunterCourse-v0`` (``slope2``), ``HunterFlat-v0`` (``flat``). The reference for users is the
class docstring of :class:`HunterEnv` (and the README section "The Gymnasium environments").

Layout, dm_control style: :func:`observe` and :func:`score_info` are read-outs of a
:class:`~hunter_env.simulation.HunterSim`; the task (reward, termination) and the Gymnasium
plumbing (spaces, seeding, rendering, pickling) live in :class:`HunterEnv`.
"""

from __future__ import annotations

import inspect
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from hunter_env.control import trajectory as tr
from hunter_env.control.gait import STAGES, ControlSwitches, GaitParams
from hunter_env.model import DEFAULT_TIMESTEP, LEGS, ContactParams
from hunter_env.score import ScoreParams
from hunter_env.simulation import (
    DEFAULT_CONTROL_DT,
    FELL,
    FINISHED,
    START_X,
    UNSTABLE,
    HunterSim,
    SimConfig,
)
from hunter_env.terrain import MAX_ANGLE_DEG, Course

# -- action ------------------------------------------------------------------------------------
#: the action's components, in order (physical units: m, m, m, m, kg, N/m)
ACTION_NAMES = ("stride_m", "foot_height_m", "initial_position_m", "bending_m", "mass_kg",
                "stiffness_n_per_m")
#: Table I for the first four, except foot height's upper bound, raised from 0.06 to 0.080 m so
#: that the paper's own Sec III.E gait (h_f = 0.080 m) is an action; M and K: wide enough to hold
#: the paper's M 18.43 kg, K 2857.54 N/m and K 3000 N/m with room around them
ACTION_LOW = np.array([0.065, 0.030, 0.440, 0.110, 5.0, 1500.0])
ACTION_HIGH = np.array([0.085, 0.080, 0.450, 0.140, 40.0, 4500.0])
ACTION_LOW.setflags(write=False)
ACTION_HIGH.setflags(write=False)
#: the paper's Sec III.E gait: l_f 0.082, h_f 0.080, initial position 0.445, bending 0.134,
#: M 18 kg, K 3000 N/m
PAPER_ACTION = (0.082, 0.080, 0.445, 0.134, 18.0, 3000.0)


def paper_action() -> np.ndarray:
    """The paper's Sec III.E gait (:data:`PAPER_ACTION`) clipped into the action box."""
    return np.clip(np.array(PAPER_ACTION, dtype=np.float64), ACTION_LOW, ACTION_HIGH)


def default_action() -> np.ndarray:
    """The controller's default gait (:class:`GaitParams` defaults: the paper's Sec III.E values
    except h_f = 0.030 m, README "Deviations"), as an action."""
    defaults = GaitParams()
    return np.array([getattr(defaults, n) for n in ACTION_NAMES], dtype=np.float64)


# -- observation ----------------------------------------------------------------------------
JOINT_NAMES = tuple(f"{leg}_{j}" for leg in LEGS for j in ("abduction", "hip", "knee"))
#: the observation's components, in order (see the table in :class:`HunterEnv`)
OBSERVATION_NAMES = (
    "roll", "pitch", "yaw", "gyro_x", "gyro_y", "gyro_z", "vel_x", "vel_y", "vel_z",
    "height_over_terrain",
    *(f"{j}_pos" for j in JOINT_NAMES), *(f"{j}_vel" for j in JOINT_NAMES),
    *(f"{leg}_contact" for leg in LEGS), *(f"{leg}_force_z" for leg in LEGS),
    "phase_sin", "phase_cos", "slope_estimate", "stage",
)
OBS_DIM = len(OBSERVATION_NAMES)


def observation_bounds(model: mujoco.MjModel) -> tuple[np.ndarray, np.ndarray]:
    """Low and high of the observation Box: finite where physical, infinite elsewhere."""
    inf = math.inf
    bounds = {"roll": (-math.pi, math.pi), "pitch": (-0.5 * math.pi, 0.5 * math.pi),
              "yaw": (-math.pi, math.pi), "phase_sin": (-1.0, 1.0), "phase_cos": (-1.0, 1.0),
              "slope_estimate": (-0.5 * math.pi, 0.5 * math.pi),
              "stage": (0.0, float(len(STAGES) - 1))}
    for leg in LEGS:
        bounds[f"{leg}_contact"] = (0.0, 1.0)
    for j in JOINT_NAMES:
        bounds[f"{j}_pos"] = tuple(float(v) for v in model.joint(j).range)
    low = np.array([bounds.get(n, (-inf, inf))[0] for n in OBSERVATION_NAMES])
    high = np.array([bounds.get(n, (-inf, inf))[1] for n in OBSERVATION_NAMES])
    return low, high


def observe(sim: HunterSim) -> np.ndarray:
    """The observation vector (:data:`OBSERVATION_NAMES`) of the simulation's current state."""
    d, s, st = sim.data, sim.sensors, sim.controller.state
    theta = float(tr.gait_phase(sim.controller.time_s, sim.params.period_s, 0.0))
    return np.concatenate([
        sim.rpy(), s.angular_velocity(d), s.body_velocity(d), [sim.height_over_terrain()],
        d.qpos[s.joint_qpos], d.qvel[s.joint_qvel],
        s.contact_flags(d).astype(np.float64), s.foot_forces_body(d)[:, 2],
        [math.sin(theta), math.cos(theta), st.slope_estimate_rad, float(st.stage)],
    ]).astype(np.float64)


#: the score keys of ``info`` (Eq (4) terms and their inputs)
SCORE_KEYS = ("S_theta", "S_vmin", "S_vmax", "S_t", "P", "R", "Y", "V1", "V2")


def score_info(sim: HunterSim) -> dict[str, float]:
    """Eq (4) so far, as plain floats; a V1 / V2 that does not exist is reported as 0.0
    (``ScoreTracker.breakdown``)."""
    return sim.tracker.breakdown()


# -- argument checks ----------------------------------------------------------------------------
def _construct(what: str, factory: Callable[..., Any], **kwargs: Any) -> Any:
    """Build a config object, re-raising its complaint as a ValueError that says which argument."""
    try:
        return factory(**kwargs)
    except (TypeError, ValueError) as err:
        raise ValueError(f"HunterEnv argument {what}: {err}") from err


def _check_bool(name: str, value: Any) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"HunterEnv argument {name} must be True or False, got {value!r}")
    return bool(value)


def _check_number(name: str, value: Any, minimum: float = 0.0, strict: bool = False) -> float:
    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
    if ok and math.isfinite(value) and (value > minimum if strict else value >= minimum):
        return float(value)
    rel = ">" if strict else ">="
    raise ValueError(f"HunterEnv argument {name} must be a finite number {rel} {minimum:g}, "
                     f"got {value!r}")


def _check_int(name: str, value: Any, minimum: int = 1) -> int:
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool) and value >= minimum:
        return int(value)
    raise ValueError(f"HunterEnv argument {name} must be an integer >= {minimum}, got {value!r}")


def _check_range(name: str, value: Any) -> tuple[float, float] | None:
    """None (off) or (low, high) with 0 < low <= high."""
    if value is None:
        return None
    try:
        low, high = value
    except (TypeError, ValueError):
        raise ValueError(f"HunterEnv argument {name} must be None or a pair (low, high), "
                         f"got {value!r}") from None
    low = _check_number(f"{name}[0]", low, 0.0, strict=True)
    high = _check_number(f"{name}[1]", high, 0.0, strict=True)
    if low > high:
        raise ValueError(f"HunterEnv argument {name}: low {low:g} is above high {high:g}")
    return low, high


# -- the env ------------------------------------------------------------------------------------
_CONTACT = ContactParams()
_SCORE = ScoreParams()


class HunterEnv(gym.Env):
    """HUNTER trotting a terrain course; the action is the gait, the return is the paper's score.

    ## Description

    The HUNTER quadruped (24 kg, 0.6 m long) trots with the paper's controller: ellipse foot
    trajectories (Eq (1)-(3)), centre-point movement on slopes (Eq (6)-(9)), admittance on the
    foot force (Eq (5), (10)) and slope recognition from pitch (Fig 7). The agent does not drive
    the joints: it chooses the gait parameters and impedance gains the controller uses, as the
    paper's evolutionary tuner does. One env step runs ``cycles_per_step`` gait cycles (period
    T = ``GaitParams.period_s``, 0.8 s; the paper's 1 s does not trot in MuJoCo) of the 100 Hz
    controller with the action held. A constant action over a whole
    episode is exactly what the tuner evaluates; an RL agent may change it cycle by cycle.

    ## Action Space

    ``Box(low=ACTION_LOW, high=ACTION_HIGH, shape=(6,), dtype=float64)``, physical units:

    | Num | Name (``ACTION_NAMES``) | Meaning                          | Min   | Max   | Unit |
    |-----|-------------------------|----------------------------------|-------|-------|------|
    | 0   | ``stride_m``            | stride l_f (Eq 1)                | 0.065 | 0.085 | m    |
    | 1   | ``foot_height_m``       | foot height h_f (Eq 2)           | 0.030 | 0.080 | m    |
    | 2   | ``initial_position_m``  | hip-to-sole height at the centre | 0.440 | 0.450 | m    |
    | 3   | ``bending_m``           | bending effector on 15 deg       | 0.110 | 0.140 | m    |
    | 4   | ``mass_kg``             | impedance mass M (Eq 5)          | 5     | 40    | kg   |
    | 5   | ``stiffness_n_per_m``   | impedance stiffness K (Eq 5)     | 1500  | 4500  | N/m  |

    Rows 0-3 are Table I, except h_f's upper bound: 0.080 m instead of 0.06 m, so that the
    paper's own Sec III.E gait (h_f = 0.080 m) is an action. The damping is critical,
    B = 2 sqrt(M K), unless ``damping_n_s_per_m`` fixes it. Out-of-bounds actions are clipped
    to the box; a NaN or infinite component raises ValueError naming it. ``default_action()``
    is the controller's default gait: 0.082, 0.030, 0.445, 0.134, 18, 3000; ``paper_action()``
    the paper's Sec III.E gait: 0.082, 0.080, 0.445, 0.134, 18, 3000.

    ## Observation Space

    ``Box(shape=(46,), dtype=float64)``; names in ``OBSERVATION_NAMES``. Frames: x forward,
    y left, z up.

    | Num   | Observation                                             | Min   | Max  | Unit  |
    |-------|---------------------------------------------------------|-------|------|-------|
    | 0     | trunk roll                                              | -pi   | pi   | rad   |
    | 1     | trunk pitch (nose-up positive)                          | -pi/2 | pi/2 | rad   |
    | 2     | trunk yaw (relative to the heading at reset)            | -pi   | pi   | rad   |
    | 3-5   | trunk angular velocity x, y, z (gyro, body frame)       | -inf  | inf  | rad/s |
    | 6-8   | trunk linear velocity x, y, z (body frame)              | -inf  | inf  | m/s   |
    | 9     | trunk height above the terrain under it                 | -inf  | inf  | m     |
    | 10-21 | joint positions FL, FR, HL, HR x (abduction, hip, knee) | range | range| rad   |
    | 22-33 | joint velocities, same order                            | -inf  | inf  | rad/s |
    | 34-37 | foot contact flags FL, FR, HL, HR (force > 1 N)         | 0     | 1    |       |
    | 38-41 | foot contact force along the trunk z axis, same order   | -inf  | inf  | N     |
    | 42-43 | gait phase sin, cos (the ellipse angle of FL and HR)    | -1    | 1    |       |
    | 44    | the controller's ground-slope estimate                  | -pi/2 | pi/2 | rad   |
    | 45    | controller stage, index into ``STAGES`` (below)         | 0     | 3    |       |

    Stages: 0 flat, 1 flat_to_slope, 2 slope, 3 slope_to_flat.
    Joint ranges: abduction +-0.6, hip -1.2..2.2, knee -2.7..-0.2 rad. The observation is
    clipped to the box (MuJoCo's soft joint limits let a joint pass its limit by a hair).

    ## Rewards

    The paper's score, Eq (4) (``hunter_env/score.py``):
    S_t = S_theta + S_vmin + S_vmax with S_theta = 100 / (w1 P + w2 R + w3 Y + 1),
    S_vmin = 100 alpha1 / max(|V1|, v_floor), S_vmax = 100 alpha2 V2. P, R, Y: the maximum
    |pitch|, |roll|, |yaw| so far, in degrees; V1 (< 0) the minimum and V2 (>= 0) the maximum
    forward velocity along the course, measured on the gait-cycle average velocity
    (s(t) - s(t - T)) / T once the gait has run one period after its start-up ramp (1 s). A
    missing V1 or V2 contributes 0 (the paper's rule; so a robot that never slips back gets
    S_vmin = 0); ``no_backward="floor"`` scores "never backward" as |V1| = v_floor instead.

    The reward of a step is the increase of S_t since the previous step; the first step's reward
    is S_t itself, so the episode return equals the final S_t (up to one rounding: each reward
    is taken against the running return, so rounding never accumulates). A step that ends in
    simulation instability has reward 0.

    ## Info

    Every ``reset`` and ``step``: ``S_theta``, ``S_vmin``, ``S_vmax``, ``S_t``, ``P``, ``R``,
    ``Y`` (deg), ``V1``, ``V2`` (m/s; 0.0 where the paper says it does not exist),
    ``distance_m`` (along the course surface since reset), ``stage`` (name from ``STAGES``),
    ``sim_unstable``, ``is_success``, ``fell`` (bools). At reset the score is that of an empty
    trot (S_theta = 100).

    ## Episode End

    Terminated, checked after every control step (the step stops there at once):

    - fall (``fell``): trunk centre less than 0.22 m above the terrain under it, or |roll| or
      |pitch| above 50 deg;
    - simulation instability (``sim_unstable``): any MuJoCo warning or a non-finite state; the
      step returns the previous (finite) observation and score and reward 0;
    - success (``is_success``): the trunk passed the course's goal, 1 m onto its final segment.

    Truncated: by the TimeLimit wrapper, ``max_episode_steps`` (registered: 50 steps for
    HunterSlope-v0 and HunterFlat-v0, 70 for HunterCourse-v0: about twice the cycles the paper's
    gait needs at no slip, where one cycle advances 2 l_f = 0.164 m, plus the start-up ramp).

    ## Arguments

    Checked when the env is made; a bad one (or an unknown one) raises ValueError saying what is
    wrong and what is allowed. All but ``course`` are keyword-only.

    | Argument                 | Default   | Meaning                                             |
    |--------------------------|-----------|-----------------------------------------------------|
    | ``course``               | the id's  | "flat", "slope1", "slope2" or [(length_m, angle_deg)] |
    | ``impedance``            | True      | admittance on the foot force, Eq (5)                |
    | ``position_control``     | True      | centre-point movement, Eq (6)-(9)                   |
    | ``variable_impedance``   | True      | yaw/roll-dependent stiffness, Eq (10)               |
    | ``slope_recognition``    | True      | slope recognition from pitch, Fig 7                 |
    | ``friction``             | 0.6       | foot-ground friction coefficient                    |
    | ``physics_dt``           | 0.002     | MuJoCo timestep (s)                                 |
    | ``control_dt``           | 0.01      | controller period (s); a multiple of physics_dt     |
    | ``cycles_per_step``      | 1         | gait cycles per env step                            |
    | ``w1``, ``w2``, ``w3``   | 1.0       | weights of P, R, Y in S_theta (per degree)          |
    | ``alpha1``               | 0.001     | S_vmin gain (m/s)                                   |
    | ``alpha2``               | 0.5       | S_vmax gain (s/m)                                   |
    | ``v_floor``              | 0.01      | floor on abs(V1) (m/s)                              |
    | ``no_backward``          | "paper"   | "paper" (missing V1: 0) or "floor" (as v_floor)     |
    | ``reset_noise_scale``    | 0.0       | +-uniform noise on joint qpos (rad), qvel (rad/s)   |
    | ``damping_n_s_per_m``    | None      | impedance B; None: critical, 2 sqrt(M K)            |
    | ``friction_range``       | None      | DR: (low, high) friction per reset                  |
    | ``trunk_mass_scale_range`` | None    | DR: (low, high) scale of trunk mass and inertia     |
    | ``slope_jitter_deg``     | 0.0       | DR: +-jitter on each sloped segment's angle (deg)   |
    | ``render_mode``          | None      | "rgb_array" or "human"                              |
    | ``width``, ``height``    | 640, 480  | rgb_array frame size                                |

    Domain randomization (DR; all off by default) is drawn from the env's ``np_random`` at each
    reset: friction and the trunk-mass scale uniform in their ranges, and every sloped
    (non-zero-angle) segment's angle moved by a uniform draw in +-``slope_jitter_deg``; the
    episode's draws are in ``env.unwrapped.sim.config``.

    ## Rendering

    ``rgb_array``: a (height, width, 3) uint8 frame from a side camera tracking the trunk (set
    ``MUJOCO_GL=egl`` or ``osmesa`` headless); one frame per step, so ``metadata["render_fps"]`` is
    1 / step duration. ``human``: ``mujoco.viewer.launch_passive`` at the first reset, same camera,
    updated about 60 times per simulated second, in real time.

    Pickling or deep-copying an env gives a freshly made env with the same arguments, seed
    generator and spec (the MuJoCo objects are rebuilt); reset it before stepping.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 1}

    def __new__(cls, *args: Any, **kwargs: Any) -> HunterEnv:
        # An unknown keyword is a ValueError at make() like every other bad argument, while
        # __init__ keeps its exact signature for introspection (IDEs, config checkers).
        names = [p for p in inspect.signature(cls.__init__).parameters if p != "self"]
        unknown = sorted(set(kwargs) - set(names))
        if unknown:
            raise ValueError(f"HunterEnv: unknown argument(s) {unknown}; "
                             f"the arguments are {sorted(names)}")
        return super().__new__(cls)

    def __init__(
        self,
        course: str | Sequence[tuple[float, float]] = "slope1",
        *,
        impedance: bool = True,
        position_control: bool = True,
        variable_impedance: bool = True,
        slope_recognition: bool = True,
        friction: float = _CONTACT.friction,
        physics_dt: float = DEFAULT_TIMESTEP,
        control_dt: float = DEFAULT_CONTROL_DT,
        cycles_per_step: int = 1,
        w1: float = _SCORE.w1,
        w2: float = _SCORE.w2,
        w3: float = _SCORE.w3,
        alpha1: float = _SCORE.alpha1,
        alpha2: float = _SCORE.alpha2,
        v_floor: float = _SCORE.v_floor,
        no_backward: str = _SCORE.no_backward,
        reset_noise_scale: float = 0.0,
        damping_n_s_per_m: float | None = None,
        friction_range: tuple[float, float] | None = None,
        trunk_mass_scale_range: tuple[float, float] | None = None,
        slope_jitter_deg: float = 0.0,
        render_mode: str | None = None,
        width: int = 640,
        height: int = 480,
    ) -> None:
        kwargs = {k: v for k, v in locals().items() if k not in ("self", "__class__")}
        self._kwargs = kwargs

        # -- what the simulation is made of (their own classes validate their values) ----------
        self._course = _construct("course", Course.from_spec, course=course)
        if self._course.goal_x <= START_X:
            raise ValueError(
                f"HunterEnv argument course: the course is too short; its goal (x = "
                f"{self._course.goal_x:.2f} m) is not ahead of the start (x = {START_X:.2f} m). "
                "A one-segment course must be longer than 1.3 m."
            )
        switches = ControlSwitches(**{name: _check_bool(name, kwargs[name])
                                      for name in ControlSwitches.names()})
        contact = _construct("friction", ContactParams,
                             friction=_check_number("friction", friction, 0.0, strict=True))
        score = _construct("score", ScoreParams, w1=w1, w2=w2, w3=w3, alpha1=alpha1,
                           alpha2=alpha2, v_floor=v_floor, no_backward=no_backward)
        self._config = SimConfig(course=self._course, contact=contact, physics_dt=physics_dt,
                                 control_dt=control_dt, switches=switches, score=score)
        _construct("physics_dt / control_dt", self._config.substeps)
        self._base_params = _construct("damping_n_s_per_m", GaitParams,
                                       damping_n_s_per_m=damping_n_s_per_m)
        self.cycles_per_step = _check_int("cycles_per_step", cycles_per_step)
        per_cycle = self._base_params.period_s / float(control_dt)
        if abs(per_cycle - round(per_cycle)) > 1e-6:
            raise ValueError(f"HunterEnv argument control_dt ({control_dt} s) must divide the gait "
                             f"period ({self._base_params.period_s} s) into whole control steps")
        self._control_steps = self.cycles_per_step * round(per_cycle)
        self.reset_noise_scale = _check_number("reset_noise_scale", reset_noise_scale)

        # -- domain randomization -----------------------------------------------------------
        self._friction_range = _check_range("friction_range", friction_range)
        if self._friction_range:
            for end in self._friction_range:
                _construct("friction_range", ContactParams, friction=end)
        self._mass_range = _check_range("trunk_mass_scale_range", trunk_mass_scale_range)
        self._jitter_deg = _check_number("slope_jitter_deg", slope_jitter_deg)
        steepest = max(abs(s.angle_deg) for s in self._course.segments)
        if self._jitter_deg > 0 and steepest + self._jitter_deg > MAX_ANGLE_DEG:
            raise ValueError(
                f"HunterEnv argument slope_jitter_deg: {self._jitter_deg:g} deg on this course's "
                f"steepest segment ({steepest:g} deg) passes the {MAX_ANGLE_DEG:g} deg limit"
            )

        # -- rendering ----------------------------------------------------------------------
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"HunterEnv argument render_mode must be None or one of "
                             f"{self.metadata['render_modes']}, got {render_mode!r}")
        self.render_mode = render_mode
        self.width = _check_int("width", width)
        self.height = _check_int("height", height)
        step_s = self._control_steps * float(control_dt)
        self.metadata = {**type(self).metadata, "render_fps": 1.0 / step_s}
        self._renderer: mujoco.Renderer | None = None
        self._viewer = None
        self._camera = mujoco.MjvCamera()

        # -- simulation and spaces ------------------------------------------------------------
        self.sim = HunterSim(self._config, self._gait(default_action()))
        self.action_space = spaces.Box(ACTION_LOW.copy(), ACTION_HIGH.copy(), dtype=np.float64)
        self._obs_low, self._obs_high = observation_bounds(self.sim.model)
        self.observation_space = spaces.Box(self._obs_low, self._obs_high, dtype=np.float64)
        self._start_episode()

    # -- pieces -----------------------------------------------------------------------------
    def _gait(self, action: np.ndarray) -> GaitParams:
        return replace(self._base_params,
                       **{n: float(v) for n, v in zip(ACTION_NAMES, action, strict=True)})

    def check_action(self, action: Any) -> np.ndarray:
        """The action as float64, clipped into the box; ValueError on a bad shape or non-finite."""
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (len(ACTION_NAMES),):
            raise ValueError(f"action must have shape ({len(ACTION_NAMES)},): "
                             f"{', '.join(ACTION_NAMES)}; got shape {a.shape}")
        bad = [f"{n} = {v!r}" for n, v in zip(ACTION_NAMES, a.tolist(), strict=True)
               if not math.isfinite(v)]
        if bad:
            raise ValueError(f"action component not finite: {', '.join(bad)}")
        return np.clip(a, ACTION_LOW, ACTION_HIGH)

    def _draw_config(self) -> SimConfig:
        """This episode's SimConfig: the base one, or a domain-randomized draw from np_random."""
        cfg, rng = self._config, self.np_random
        if self._friction_range:
            cfg = replace(cfg, contact=replace(cfg.contact,
                                               friction=float(rng.uniform(*self._friction_range))))
        if self._mass_range:
            cfg = replace(cfg, trunk_mass_scale=float(rng.uniform(*self._mass_range)))
        if self._jitter_deg > 0:
            j = self._jitter_deg
            segs = [(s.length_m, s.angle_deg + float(rng.uniform(-j, j)) if s.angle_deg else 0.0)
                    for s in self._course.segments]
            cfg = replace(cfg, course=Course(segs, name=f"{self._course.name}+jitter"))
        return cfg

    def _start_episode(self) -> None:
        """Bookkeeping after ``sim.reset``: the running return and the last good read-out."""
        self._return = 0.0
        self._obs = np.clip(observe(self.sim), self._obs_low, self._obs_high)
        self._score = score_info(self.sim)
        self._distance = self.sim.distance()
        self._stage = STAGES[self.sim.controller.state.stage]

    def _info(self, unstable: bool, success: bool, fell: bool) -> dict[str, Any]:
        return {**self._score, "distance_m": self._distance, "stage": self._stage,
                "sim_unstable": unstable, "is_success": success, "fell": fell}

    # -- Gymnasium API ----------------------------------------------------------------------
    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        config = self._draw_config()
        if config != self.sim.config:
            self._close_render()
            self.sim = HunterSim(config, self._gait(default_action()))
        else:
            self.sim.set_params(self._gait(default_action()))
        self.sim.reset(self.np_random, self.reset_noise_scale)
        self._start_episode()
        if self.render_mode == "human":
            self._sync_viewer(force=True)
        return self._obs.copy(), self._info(False, False, False)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        sim = self.sim
        sim.set_params(self._gait(self.check_action(action)))
        if self.render_mode == "human":
            event = None
            for _ in range(self._control_steps):
                event = sim.control_step()
                self._sync_viewer()
                if event is not None:
                    break
        else:
            event = sim.run(self._control_steps)
        unstable, fell, success = event == UNSTABLE, event == FELL, event == FINISHED
        reward = 0.0
        if not unstable:
            obs, score = observe(sim), score_info(sim)
            unstable = not (np.isfinite(obs).all() and all(map(math.isfinite, score.values())))
        if unstable:
            fell = success = False  # the state they would be judged on is not trustworthy
        else:
            reward = score["S_t"] - self._return
            self._return += reward
            self._obs = np.clip(obs, self._obs_low, self._obs_high)
            self._score, self._distance = score, sim.distance()
            self._stage = STAGES[sim.controller.state.stage]
        return (self._obs.copy(), reward, unstable or fell or success, False,
                self._info(unstable, success, fell))

    # -- rendering --------------------------------------------------------------------------
    def _track_trunk(self, cam: mujoco.MjvCamera) -> None:
        """A side view that follows the trunk."""
        cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        cam.trackbodyid = self.sim.sensors.trunk
        cam.distance, cam.azimuth, cam.elevation = 1.8, 90.0, -15.0
        cam.lookat[:] = self.sim.data.xpos[self.sim.sensors.trunk]

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("HunterEnv.render() called without a render_mode; pass "
                            "render_mode='rgb_array' or 'human' to gym.make")
            return None
        if self.render_mode == "human":
            self._sync_viewer(force=True)
            return None
        if self._renderer is None:
            vis = self.sim.model.vis.global_
            vis.offwidth, vis.offheight = max(vis.offwidth, self.width), max(vis.offheight,
                                                                             self.height)
            self._renderer = mujoco.Renderer(self.sim.model, height=self.height, width=self.width)
            self._track_trunk(self._camera)
        self._renderer.update_scene(self.sim.data, camera=self._camera)
        return self._renderer.render()

    def _sync_viewer(self, force: bool = False) -> None:
        """Human mode: show the state about 60 times per simulated second, paced to real time."""
        if self._viewer is None:
            import mujoco.viewer

            self._viewer = mujoco.viewer.launch_passive(self.sim.model, self.sim.data)
            with self._viewer.lock():
                self._track_trunk(self._viewer.cam)
            self._frame_t, self._frame_wall = -math.inf, time.perf_counter()
        if not self._viewer.is_running():
            return
        t = self.sim.time
        if not force and t - self._frame_t < 1.0 / 60.0:
            return
        self._viewer.sync()
        ahead = (t - self._frame_t) - (time.perf_counter() - self._frame_wall)
        if math.isfinite(ahead) and 0.0 < ahead < 1.0:  # not after a reset (t jumps back)
            time.sleep(ahead)
        self._frame_t, self._frame_wall = t, time.perf_counter()

    def _close_render(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None

    def close(self) -> None:
        self._close_render()

    # -- pickling ---------------------------------------------------------------------------
    def __getstate__(self) -> dict[str, Any]:
        return {"kwargs": self._kwargs, "spec": self.spec, "np_random": self._np_random,
                "np_random_seed": self._np_random_seed}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(**state["kwargs"])
        self.spec = state["spec"]
        self._np_random, self._np_random_seed = state["np_random"], state["np_random_seed"]


# inspect.signature(HunterEnv) would show __new__'s (*args, **kwargs); show __init__'s arguments
HunterEnv.__signature__ = inspect.signature(HunterEnv.__init__).replace(
    parameters=list(inspect.signature(HunterEnv.__init__).parameters.values())[1:],
    return_annotation=inspect.Signature.empty)
