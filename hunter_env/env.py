"""The Gymnasium env: HUNTER trots a course; the action is the gait, the reward is Eq (4).

The manual is :class:`HunterEnv`'s docstring; recipes: docs/env.md "The Gymnasium environments".
dm_control's layout: the simulation (``simulation.py``), the task (``task.py``), the observation
(``observation.py``), the arguments (``arguments.py``, ``reset_options.py``, ``randomization.py``,
``pickling.py``), here the Gymnasium plumbing.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from hunter_env import _validate as check
from hunter_env import loop
from hunter_env.control.gait import ControlSwitches, GaitParams
from hunter_env.interface.actions import (
    action_space,
    clip_action,
    clip_normalized,
    default_action,
    from_normalized,
    gait_of,
    normalized_action_space,
    paper_action,  # noqa: F401 - re-exported (docs/env.md)
)
from hunter_env.interface.arguments import (
    STALL_DISTANCE_M,
    STALL_WINDOW_S,
    EnvArguments,
    render_arguments,
)
from hunter_env.interface.learning import (
    CYCLE_OBS_DTYPE,
    CycleStats,
    cycle_observation_bounds,
    observe_cycle,
)
from hunter_env.interface.observation import observation_bounds, observe
from hunter_env.interface.pickling import PicklesByArguments
from hunter_env.interface.pushes import draw_schedule
from hunter_env.interface.randomization import randomization_draw
from hunter_env.interface.render import FrameRenderer, HumanViewer
from hunter_env.interface.reset_options import episode_gait
from hunter_env.interface.rewards import RewardParams, progress_terms, total_reward
from hunter_env.names import (
    ACTION_CONTRACT,
    BALANCE_OPTION_NAMES,
    FINISH_KEY,
    GAIT_OPTION_CONTRACT,
    MEASURED_KEYS,
    REWARD_TERMS,
    SCORE_KEYS,
    STAGES,
    ActionContract,
)
from hunter_env.sim.simulation import DEFAULT_CONTROL_DT, HunterSim, SimConfig
from hunter_env.task.score import ScoreParams, finish_score
from hunter_env.task.trot import FELL, LEFT_COURSE, REACHED_END, UNSTABLE, TrotTask
from hunter_env.world.model import DEFAULT_TIMESTEP, ContactParams

_CONTACT, _SCORE, _REWARD = ContactParams(), ScoreParams(), RewardParams()
_SWITCHES = ControlSwitches()


class HunterEnv(gym.Env, PicklesByArguments):
    """HUNTER trotting a terrain course; the action is the gait, the return is the paper's score.

    ## Description

    The HUNTER quadruped (24 kg, 0.6 m long) trots with the paper's controller: ellipse foot
    trajectories (Eq (1)-(3)), centre-point movement on slopes (Eq (6)-(9)), admittance on the
    foot force (Eq (5), (10)) and slope recognition from pitch (Fig 7). The agent does not drive
    the joints: it chooses the gait parameters and impedance gains the controller uses, as the
    paper's evolutionary tuner does. One env step runs ``cycles_per_step`` gait cycles (period
    T = ``GaitParams.period_s``, 0.8 s: hunter_env/assets/README.md "Deviations"; a reset may
    set another, Reset options below) of the 250 Hz controller with the action held. A constant
    action over a whole episode is exactly what the tuner evaluates; an RL agent may change it
    cycle by cycle.

    ## Action Space

    ``Box(low=ACTION_LOW, high=ACTION_HIGH, shape=(6,), dtype=float32)``, physical units; float64
    actions are taken unrounded (``hunter_env.names``; ``action_contract()``: names and bounds):

    | Num | Name (``ACTION_NAMES``) | Meaning                          | Min   | Max   | Unit |
    |-----|-------------------------|----------------------------------|-------|-------|------|
    | 0   | ``stride_m``            | stride l_f (Eq 1)                | 0.065 | 0.085 | m    |
    | 1   | ``foot_height_m``       | foot height h_f (Eq 2)           | 0.020 | 0.080 | m    |
    | 2   | ``initial_position_m``  | hip-to-sole height at the centre | 0.440 | 0.450 | m    |
    | 3   | ``bending_m``           | bending effector on 15 deg       | 0.110 | 0.140 | m    |
    | 4   | ``mass_kg``             | impedance mass M (Eq 5)          | 5     | 40    | kg   |
    | 5   | ``stiffness_n_per_m``   | impedance stiffness K (Eq 5)     | 1500  | 4500  | N/m  |

    Rows 0-3 are Table I (h_f 0.03-0.06 m) but for h_f's bounds: the upper one lets the paper's
    Sec III.E gait be an action, the lower one the most robust gaits found
    (hunter_env/assets/README.md "Deviations"); configs/yaw.yaml searches Table I's box. The
    period and the Eq (7)-(9) gains are episode settings (Reset options). The damping is
    critical, B = 2 sqrt(M K), unless ``damping_n_s_per_m`` fixes it. Out-of-bounds actions are
    clipped to the box; a NaN or infinite component raises ValueError naming it.
    ``default_action()`` is the controller's default gait: 0.082, 0.030, 0.445, 0.134, 18, 3000;
    ``paper_action()`` the paper's Sec III.E gait: 0.082, 0.080, 0.445, 0.134, 18, 3000.

    ``action_mode="normalized"``: ``Box(-1, 1, shape=(6,), float32)`` instead, 0 the default gait
    (so a zero-initialized policy starts where the hand-tuned gait is), -1 and +1 the bounds
    above, piecewise linear between them (``actions.from_normalized``, its inverse
    ``actions.to_normalized``; exact at -1, 0 and +1). Out-of-box components are clipped to
    [-1, 1]. (Gymnasium's ``RescaleAction`` with Python floats warns "Box low's precision
    lowered": its bounds are float64; give it ``np.float32`` bounds, or use this mode.)

    ## Observation Space

    ``Box(shape=(46,), dtype=float64)``; names in ``names.OBSERVATION_NAMES``. Frames: x forward,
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
    | 45    | controller stage, index into ``names.STAGES`` (below)   | 0     | 3    |       |

    The forces (38-41) are the simulation's one read-out, the admittance's input at the next
    control step (``sim.foot_force_n``); the phase, the slope estimate and the stage are what the
    controller reports (``ControllerState.phase_rad``, ...), at the observation's time.
    Stages: 0 flat, 1 flat_to_slope, 2 slope, 3 slope_to_flat.
    Joint ranges: abduction +-0.6, hip -1.2..2.2, knee -2.7..-0.2 rad. The observation is
    clipped to the box (MuJoCo's soft joint limits let a joint pass its limit by a hair).

    ``observation_mode="cycle"``, the observation for learning: ``Box(shape=(38,), dtype=float32)``,
    finite bounds, clipped to them; names in ``names.CYCLE_OBSERVATION_NAMES``
    (``hunter_env/interface/learning.py``). "The step" is the last env step's control steps (at
    reset: none, the summaries 0):

    | Num   | Observation                                                      | Bounds       |
    |-------|------------------------------------------------------------------|--------------|
    | 0-5   | mean over the step of roll, pitch, yaw (rad), gyro x, y, z (rad/s) | +-pi, +-10 |
    | 6-11  | maximum over the step of their absolute values                   | 0..pi, 0..10 |
    | 12-14 | roll, pitch, yaw at the step's end (rad)                         | +-pi         |
    | 15-17 | trunk linear velocity x, y, z, body frame (m/s)                  | +-3          |
    | 18    | trunk height above the terrain under it (m)                      | 0..1         |
    | 19    | the controller's ground-slope estimate (rad)                     | +-pi/2       |
    | 20    | cycle-average forward velocity, the score's (m/s; 0 before one)  | +-3          |
    | 21-23 | the score's running maxima of abs(pitch), abs(roll), abs(yaw) (rad) | 0..pi     |
    | 24-25 | the score's minimum, maximum cycle-average velocity (m/s; 0 before) | +-3       |
    | 26    | progress: course distance travelled / start-to-goal distance     | +-2          |
    | 27    | course distance left to the goal (m)                             | +-20         |
    | 28-33 | the previous step's action, normalized (the default gait at reset) | +-1        |
    | 34-37 | the stage, one-hot (flat, flat_to_slope, slope, slope_to_flat)   | 0..1         |

    ## Rewards

    The paper's score, Eq (4) (``hunter_env/task/score.py``, tracked by the task,
    ``hunter_env/task/trot.py``):
    S_t = S_theta + S_vmin + S_vmax with S_theta = 100 / (w1 P + w2 R + w3 Y + 1),
    S_vmin = 100 alpha1 / max(|V1|, v_floor), S_vmax = 100 alpha2 V2. Measured: the maximum
    |pitch|, |roll|, |yaw| so far (deg) and the minimum and maximum forward velocity along the
    course, on the gait-cycle average velocity (s(t) - s(t - T)) / T once the gait has run one
    period after its start-up ramp (1 s). What P, R, Y, V1, V2 are is ``score_reading``'s:

    - ``"monotone"`` (default): the measured angles, V1 = min(0, minimum), V2 = max(0, maximum);
      never slipping back scores the largest S_vmin (100 alpha1 / v_floor). A fall is read at the
      fall as P = R = 50, Y = 180 (deg), S_vmin = 0, V2 = 0: it never outscores an episode that
      did not fall (proof in ``hunter_env/task/score.py``).
    - ``"paper"``: the paper's rule, a missing V1 (never backward) or V2 contributes 0, so a robot
      that never slips back gets S_vmin = 0; a fall is read as measured.

    The reward of a step is the increase of S_t since the previous step (negative where S_t
    drops, e.g. at a fall); the first step's reward is S_t itself, so the episode return equals
    the final S_t (up to one rounding: each reward is taken against the running return, so
    rounding never accumulates). A step that ends in simulation instability has reward 0.

    ``reward_mode="progress"``, a reward to learn from, Markov in the ``"cycle"`` observation:
    the sum, in this order, of ``reward_progress`` = ``progress_reward_weight`` x the course
    distance gained in the step (m), ``reward_stability`` = -``stability_cost_weight`` x (w1 P_c +
    w2 R_c + w3 Y_c), P_c, R_c, Y_c the step's maximum abs(pitch), abs(roll), abs(yaw) (rad),
    ``reward_fall`` = -``fall_penalty`` on the step that falls, ``reward_success`` =
    ``success_bonus`` on the step that reaches the goal (``hunter_env/interface/rewards.py``); each
    term is in the step's ``info``. The score is tracked and reported in ``info`` as in the default.

    ## Info

    Every ``step`` (``reset``: those from ``distance_m`` on): ``S_theta``, ``S_vmin``,
    ``S_vmax``, ``S_t`` and the values they were computed from, ``P``, ``R``, ``Y`` (deg),
    ``V1``, ``V2`` (m/s; 0.0 where there is none: missing under "paper", a fall's V1 under
    "monotone"; ``names.SCORE_KEYS``); the measured ``max_pitch_deg``, ``max_roll_deg``,
    ``max_yaw_deg``, ``min_velocity_m_s``, ``max_velocity_m_s`` (0.0 before the first cycle
    average; ``names.MEASURED_KEYS``); ``distance_m`` (along the course surface since reset),
    ``S_finish`` (beyond the paper, a fitness that ranks finishing first: 100 x the share of the
    distance to the goal covered, plus 10 000 + S_t once the end is reached; 0 at reset),
    ``stage`` (name from ``STAGES``), ``sim_unstable``, ``is_success``, ``fell``, ``left_course``,
    ``stalled`` (bools, Episode End); ``gait`` (the Reset options as used, all three, plain
    floats); ``pushes``: the pushes applied so far this episode, each ``{"time_s", "duration_s",
    "impulse_n_s", "direction_deg", "force_n"}`` as the simulation applies it (Arguments,
    ``pushes``). ``reset``'s info has no score and no measured keys (no trot yet, never a score of
    nothing); a step's info under ``reward_mode="progress"`` also has ``names.REWARD_TERMS``.

    ## Episode End

    Terminated, checked after every control step by the task (``env.unwrapped.task``, a
    ``TrotTask``; the step stops there at once):

    - fall (``fell``): trunk centre less than 0.22 m above the ground under it, or |roll| or
      |pitch| above 50 deg;
    - left the course (``left_course``): the trunk centre more than 2 m to the side of the
      course's centre line (the ground itself is 12 m wide: nothing falls off an edge);
    - simulation instability (``sim_unstable``): any MuJoCo warning or a non-finite state; the
      step returns the previous (finite) observation and score and reward 0;
    - success (``is_success``): the trunk passed the course's goal, 1 m onto its final segment.

    Truncated, by the env itself:

    - at the time limit, ``max_episode_s`` of simulated time, by default its course's own: the
      distance from the start to the goal at a slow 0.05 m/s (a quarter of the default gait's
      no-slip speed 2 l_f / T) plus the start-up ramp, rounded up to ten seconds
      (``arguments.course_time_limit_s``), as whole env steps of the episode's period (rounded
      up). Measured, the default action reaches the goal of slope1 in 23.1 / 15.5 / 30.3 s at
      T = 0.8 / 0.5 / 1.0 s, slope2 in 29.5 / 20.1 / 38.0 s, flat in 23.6 / 13.9 / 29.7 s; the
      slowest gait of the box (stride 0.065 m, T 1.0 s) in 41.6, 50.1 and 38.6 s;
    - when it stalls (``stalled``): the last ``stall_window_s`` (10) seconds gained less than
      ``stall_distance_m`` (0.1 m) along the course, counted from the end of the start-up ramp
      and checked at the end of each step (``stall_window_s=None``: never);
    - after ``episode_steps`` env steps, if given (the time limit then does not apply);
      ``gym.make(..., max_episode_steps=N)`` adds a TimeLimit and the shorter limit ends the
      episode.

    No TimeLimit is registered, so ``gym.make("HunterSlope-v1", course="slope2")`` gets slope2's
    limit and a course given as a spec its own by the same rule:

    - ``HunterSlope-v1``: course ``slope1``, 80 s
    - ``HunterCourse-v1``: course ``slope2``, 110 s
    - ``HunterFlat-v1``: course ``flat``, 100 s

    ## Arguments

    Checked when the env is made; a bad one (or an unknown one) raises ValueError saying what is
    wrong and what is allowed. All but ``course`` are keyword-only.

    | Argument                 | Default   | Meaning                                             |
    |--------------------------|-----------|-----------------------------------------------------|
    | ``course``               | the id's  | a course name or spec (The world, below)            |
    | ``impedance``            | True      | admittance on the foot force, Eq (5)                |
    | ``position_control``     | True      | centre-point movement, Eq (6)-(9)                   |
    | ``variable_impedance``   | True      | yaw/roll-dependent stiffness, Eq (10)               |
    | ``slope_recognition``    | True      | slope recognition from pitch, Fig 7                 |
    | ``lateral_balance``      | False     | lateral balance, beyond the paper (The world)       |
    | ``friction``             | 0.6       | foot-ground friction coefficient                    |
    | ``physics_dt``           | 0.002     | MuJoCo timestep (s)                                 |
    | ``control_dt``           | 0.004     | controller period (s); a multiple of physics_dt     |
    | ``cycles_per_step``      | 1         | gait cycles per env step                            |
    | ``w1``, ``w2``, ``w3``   | 1.0       | weights of P, R, Y in S_theta (per degree)          |
    | ``alpha1``               | 0.003     | S_vmin gain (m/s)                                   |
    | ``alpha2``               | 0.15      | S_vmax gain (s/m)                                   |
    | ``v_floor``              | 0.01      | floor on abs(V1) (m/s)                              |
    | ``score_reading``        | "monotone" | "monotone" or "paper": P, R, Y, V1, V2 (Rewards)   |
    | ``reset_noise_scale``    | 0.0       | +-uniform noise on joint qpos (rad), qvel (rad/s)   |
    | ``damping_n_s_per_m``    | None      | impedance B; None: critical, 2 sqrt(M K)            |
    | ``friction_range``       | None      | DR: (low, high) friction per reset                  |
    | ``trunk_mass_scale_range`` | None    | DR: (low, high) scale of trunk mass and inertia     |
    | ``slope_jitter_deg``     | 0.0       | DR: +-jitter on each sloped segment's angle (deg)   |
    | ``observation_mode``     | "snapshot" | "snapshot" or "cycle" (Observation Space)          |
    | ``action_mode``          | "physical" | "physical" or "normalized" (Action Space)          |
    | ``reward_mode``          | "score"   | "score" (Eq 4 split over steps) or "progress"       |
    | ``progress_reward_weight`` | 10.0    | "progress": reward per metre gained                 |
    | ``stability_cost_weight`` | 1.0      | "progress": cost per rad of the step's max angles   |
    | ``fall_penalty``         | 20.0      | "progress": cost of the step that falls             |
    | ``success_bonus``        | 20.0      | "progress": reward of the step that reaches the goal |
    | ``episode_steps``        | None      | env steps before truncation; None: the time limit   |
    | ``max_episode_s``        | None      | time limit (simulated s); None: the course's        |
    | ``stall_window_s``       | 10.0      | stall end's window (s); None: no stall end          |
    | ``stall_distance_m``     | 0.1       | stall end: least distance gained over the window (m) |
    | ``pushes``               | None      | pushes on the trunk (The world, below)              |
    | ``random_pushes``        | None      | DR: pushes at random times (The world, below)       |
    | ``render_mode``          | None      | "rgb_array" or "human"                              |
    | ``width``, ``height``    | 640, 480  | rgb_array frame size                                |

    Domain randomization (DR; all off by default) is drawn from the env's ``np_random`` at each
    reset, in this order: friction and the trunk-mass scale uniform in their ranges, every
    sloped (non-zero-angle) segment's angle moved by a uniform draw in +-``slope_jitter_deg``
    (courses of segments), the course's own levels given as ranges and its open seed, the joint
    noise, then the pushes; the episode's draws are in ``env.unwrapped.sim.config`` (its
    ``course``) and ``env.unwrapped.sim.pushes``.

    ## The world

    ``course`` takes a name: the paper's ``flat``, ``slope1``, ``slope2`` (Fig 3), or
    ``cross_slope`` (flat, 10 deg sideways), ``stairs`` (4 steps of 5 cm up and down) and
    ``rough`` (2 cm bumps on flat ground); or a spec: ``[(length_m, angle_deg), ...]`` (the
    paper's kind, angles within +-40 deg), ``[(length_m, angle_deg, lateral_deg), ...]`` (a
    cross-slope), or a mapping with a ``kind`` (``hunter_env/world/``, one module per kind):

    - ``{"kind": "cross_slope", "lateral_deg": 10, "base": "slope1"}``: every segment of a base
      profile also tilted sideways (the ground rising toward +y, the robot's left); the robot
      starts standing on the tilt;
    - ``{"kind": "stairs", "rise_m": 0.04, "run_m": 0.3, "count": 1, "down": False}``: a flat
      run-up, ``count`` steps of ``rise_m`` and ``run_m``, a landing, as many down if ``down``,
      flat; along the course a flight counts as its pitch line;
    - ``{"kind": "rough", "amplitude_m": 0.02, "wavelength_m": 0.5, "base": "flat", "seed":
      None}``: a MuJoCo heightfield of smooth bumps up to ``amplitude_m`` over a base profile; a
      ``seed`` of None draws a new pattern at each reset.

    A kind's level (``lateral_deg``, ``rise_m``, ``amplitude_m``) may be a ``[low, high]`` range,
    drawn at each reset. Sizes and counts are bounded (a bad spec raises ValueError saying what
    is allowed). Every course is 12 m wide; its corridor, 4 m (Episode End).

    ``pushes`` is a list of pushes on the trunk, each ``{"impulse_n_s", "direction_deg"}`` (deg
    from +x toward +y: 90 pushes the robot to its left), ``"duration_ms"`` (default 100) and
    either ``"time_s"`` (since the reset) or ``"cycle"`` and ``"phase"`` (a gait phase in
    [0, 1) of that cycle); ``random_pushes`` is ``{"rate_hz", "impulse_n_s", "direction_deg",
    "duration_ms", "start_s"}``, pushes at the times of a Poisson process from ``start_s``
    (default 1 s) to the time limit. Any number may be a ``[low, high]`` range drawn at each
    reset. A push is a constant force on the trunk's centre of mass over whole control steps, the
    impulse over the duration rounded to control steps (at least one), applied inside the
    compiled episode loop (``hunter_env/interface/pushes.py``); the same seed gives the same
    pushes, bit for bit.

    ``lateral_balance=True`` (beyond the paper; off by default: the paper's controller, bit for
    bit) adds the y direction to the controller: each swing foot placed sideways from the
    trunk's lateral velocity through the abduction joints, and the legs' lengths levelling the
    trunk across a slope (``hunter_env/control/balance.py``; docs/balance.md measures it). Its
    gains are gait options (Reset options).

    A randomized reset (DR, or a course or push with a range or an open seed) rebuilds the
    MuJoCo model whenever its draw differs from the model's: edits made by hand to
    ``env.unwrapped.sim.model`` (say its gravity) are lost then, and survive only resets that
    draw nothing. Change the world through these arguments, which every reset honours.

    ## Reset options

    ``reset(seed=s, options={"gait": {"period_s": 0.64, "beta": 9.0, "gamma": 3.5}})`` sets these
    ``GaitParams`` fields for the episode, any subset (``options`` None, ``{}`` or no "gait": the
    defaults, bit for bit). Names and bounds: ``names.GAIT_OPTION_*`` (the reasons are there),
    ``HunterEnv.gait_option_contract()`` (building nothing).

    - ``period_s``: gait period T (Eq 1-2), default 0.8, 0.5-1.0 s (checked as given), rounded to
      the nearest whole number of control periods, round(T / control_dt) control_dt to 12
      decimals (0.6431 -> 0.644 s at 250 Hz; the controller's clock and the score's window step by
      control periods, and a tuner's continuous gene need not know control_dt).
    - ``beta``: foot-height compensation gain (Eq 7-8), default 10, 1-30.
    - ``gamma``: the downhill legs' centre-shift gain (Eq 9), default 4, 1-10.
    - the lateral balance's gains (beyond the paper; they act where ``lateral_balance`` is on,
      and a reset refuses them where it is off): ``balance_velocity_gain_s``: the swing foot's
      lateral offset per m/s of lateral velocity, default 0.25, 0-0.5 s;
      ``balance_roll_gain_m_per_rad``: per rad of roll, default 0, 0-1 m/rad;
      ``balance_roll_rate_gain_m_s_per_rad``: per rad/s of roll rate, default 0, 0-0.1 m s/rad;
      ``balance_tilt_gain_m_per_rad``: per rad of cross-slope, default 0, 0-1 m/rad;
      ``level_roll_gain_m_per_rad``: the legs' shortening per rad of roll, default 0.3, 0-0.4 m/rad.

    An unknown key, options that are no mapping, a value not finite or out of bounds: ValueError
    naming the key and what is allowed, before the seed is used. The episode's gait:
    ``env.unwrapped.sim.params``, ``info["gait"]``.

    ## Rendering

    ``rgb_array``: a (height, width, 3) uint8 frame from a side camera tracking the trunk (set
    ``MUJOCO_GL=egl`` or ``osmesa`` headless); one frame per step, so ``metadata["render_fps"]`` is
    1 / step duration. ``human``: ``mujoco.viewer.launch_passive`` at the first reset, same camera,
    updated about 60 times per simulated second, in real time.

    Pickling or deep-copying an env gives a freshly made env with the same arguments, seed
    generator and spec (``gymnasium.utils.EzPickle``: the MuJoCo objects are rebuilt); reset it
    before stepping.

    Every default, bound and step limit above is checked against the code by
    tests/hunter_env/test_env_manual.py (and tests/test_docs.py for the step limits).

    ## Version History

    - v1 (HunterSlope-v1, HunterCourse-v1, HunterFlat-v1): the ground is 12 m wide and leaving
      the 4 m corridor is its own outcome (``left_course``), no longer a fall off the strip's edge;
      the episode limit is a time limit (80, 110, 100 s) and a stalled episode ends
      (``stalled``), where v0 cut every episode at a fixed number of gait cycles (50, 70, 60);
      the control rate is 250 Hz, the yaw control also by thrust and the stance line flat (the
      dynamics v0's ids took on 2026-12-18 without a new version); new: course kinds
      (cross-slope, stairs, rough ground) and pushes.
    - v0: the first version (HunterSlope-v0, HunterCourse-v0, HunterFlat-v0); removed, its ids
      raise Gymnasium's ``DeprecatedEnv`` naming v1.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 1}

    #: what ``reset(seed=seed)`` draws for the domain randomization, building nothing
    #: (:func:`hunter_env.interface.randomization.randomization_draw`): a tuner chooses its
    #: scenarios by it
    randomization_draw = staticmethod(randomization_draw)

    @classmethod
    def action_contract(cls) -> ActionContract:
        """The action's component names and box bounds (plain tuples), building nothing."""
        return ACTION_CONTRACT

    @classmethod
    def gait_option_contract(cls) -> ActionContract:
        """The gait options' names and bounds (Reset options), building nothing."""
        return GAIT_OPTION_CONTRACT

    @check.known_keywords
    def __init__(
        self,
        course: str | Sequence[tuple[float, float]] = "slope1",
        *,
        impedance: bool = True,
        position_control: bool = True,
        variable_impedance: bool = True,
        slope_recognition: bool = True,
        lateral_balance: bool = _SWITCHES.lateral_balance,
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
        score_reading: str = _SCORE.score_reading,
        reset_noise_scale: float = 0.0,
        damping_n_s_per_m: float | None = None,
        friction_range: tuple[float, float] | None = None,
        trunk_mass_scale_range: tuple[float, float] | None = None,
        slope_jitter_deg: float = 0.0,
        observation_mode: str = "snapshot",
        action_mode: str = "physical",
        reward_mode: str = "score",
        progress_reward_weight: float = _REWARD.progress_reward_weight,
        stability_cost_weight: float = _REWARD.stability_cost_weight,
        fall_penalty: float = _REWARD.fall_penalty,
        success_bonus: float = _REWARD.success_bonus,
        episode_steps: int | None = None,
        max_episode_s: float | None = None,
        stall_window_s: float | None = STALL_WINDOW_S,
        stall_distance_m: float = STALL_DISTANCE_M,
        pushes: Sequence[Mapping[str, Any]] | None = None,
        random_pushes: Mapping[str, Any] | None = None,
        render_mode: str | None = None,
        width: int = 640,
        height: int = 480,
    ) -> None:
        kwargs = {k: v for k, v in locals().items() if k != "self"}
        PicklesByArguments.__init__(self, **kwargs)
        self._args = EnvArguments.parse(kwargs)
        self.cycles_per_step = self._args.cycles_per_step
        self.reset_noise_scale = self._args.reset_noise_scale

        # -- rendering ----------------------------------------------------------------------
        self.render_mode, self.width, self.height = render_arguments(
            render_mode, width, height, self.metadata["render_modes"]
        )
        self._renderer: FrameRenderer | None = None
        self._viewer: HumanViewer | None = None

        # -- simulation, task and spaces ------------------------------------------------------
        self._set_gait(self._args.gait)
        self.task = TrotTask(self._args.score)
        #: the last step's summaries (for the learning observation or the progress reward;
        #: None: not collected, the default)
        learning = self._args.observation_mode == "cycle" or self._args.reward_mode == "progress"
        self._cycle = CycleStats() if learning else None
        self._reward_terms = REWARD_TERMS if self._args.reward_mode == "progress" else ()
        self._build(self._args.config)
        self.task.initialize_episode(self.sim)
        self._normalized = self._args.action_mode == "normalized"
        # float32; step() takes float64 unrounded
        self.action_space = normalized_action_space() if self._normalized else action_space()
        if self._args.observation_mode == "snapshot":
            self._obs_low, self._obs_high = observation_bounds(self.sim.model)
            self._obs_dtype = np.float64
        else:
            self._obs_low, self._obs_high = cycle_observation_bounds()
            self._obs_dtype = CYCLE_OBS_DTYPE
        self.observation_space = spaces.Box(self._obs_low, self._obs_high, dtype=self._obs_dtype)
        #: env steps before truncation (``episode_steps``); None: from the time limit, at each
        #: reset, for the episode's gait period
        self.episode_steps = self._args.episode_steps
        self._start_episode()

    # -- pieces -----------------------------------------------------------------------------
    def _set_gait(self, gait: GaitParams) -> None:
        """The episode's base gait (the action is set into it), its step length and info."""
        self._gait = gait
        self._control_steps = self._args.control_steps(gait.period_s)
        self._step_s = step_s = self._control_steps * float(self._args.config.control_dt)
        self.metadata = {**type(self).metadata, "render_fps": 1.0 / step_s}
        names = GAIT_OPTION_CONTRACT.names
        if not self._args.config.switches.lateral_balance:  # the gains that act, as used
            names = [n for n in names if n not in BALANCE_OPTION_NAMES]
        self._gait_info = {name: float(getattr(gait, name)) for name in names}

    def _build(self, config: SimConfig) -> None:
        """A new simulation of ``config``, the task listening to it."""
        self._close_render()
        self.sim = HunterSim(config, gait_of(default_action(), self._gait))
        self.sim.add_listener(self.task)
        if self._cycle is not None:
            self.sim.add_listener(self._cycle)
        if self.render_mode == "human":
            self._viewer = HumanViewer()
            self.sim.add_listener(self._viewer)

    def _start_episode(self) -> None:
        """Bookkeeping after the task started the episode: the running return and the last good
        read-out."""
        self._return = 0.0
        self._steps = 0
        #: the step limit of the episode (Episode End)
        self._step_limit = self.episode_steps or math.ceil(
            self._args.time_limit_s / self._step_s - 1e-9
        )
        #: (simulated s, course distance) at the start and the end of each step, for the stall end
        self._progress: list[tuple[float, float]] = [(self.sim.time, 0.0)]
        self._action = default_action()
        if self._cycle is not None:
            self._cycle.start()
        self._obs = self._clip(self._observe())
        self._push_records: list[dict] = []
        self._score_info = self.task.breakdown()
        self._distance = self.task.distance(self.sim)
        self._stage = STAGES[self.sim.controller.state.stage]

    def _observe(self) -> np.ndarray:
        """The observation of the mode (Observation Space), float64, unclipped."""
        if self._args.observation_mode == "snapshot":
            return observe(self.sim)
        return observe_cycle(self.sim, self.task, self._cycle, self._action)

    def _clip(self, obs: np.ndarray) -> np.ndarray:
        """An observation clipped to the box, in its dtype."""
        return np.clip(obs, self._obs_low, self._obs_high).astype(self._obs_dtype, copy=False)

    def _physical(self, action: Any) -> np.ndarray:
        """The step's action in physical units, checked and clipped (Action Space)."""
        if self._normalized:
            return from_normalized(clip_normalized(action))
        return clip_action(action)

    def _reward(self, score: dict[str, float], fell: bool, success: bool) -> tuple[float, dict]:
        """The step's reward and its terms for ``info`` (Rewards): the increase of S_t, taken
        against the running return; or the progress terms (:mod:`hunter_env.interface.rewards`)."""
        if self._args.reward_mode == "score":
            return score["S_t"] - self._return, {}
        terms = progress_terms(
            self._args.reward,
            self._args.score,
            self.task.distance(self.sim) - self._distance,
            tuple(self._cycle.absmax()[:3]),
            fell,
            success,
        )
        return total_reward(terms), terms

    def _info(self, event: str | None, stalled: bool = False) -> dict[str, Any]:
        now = self.sim.time + 1e-9
        return {
            **self._score_info,
            "distance_m": self._distance,
            FINISH_KEY: finish_score(
                event == REACHED_END,
                self.task.progress(self._distance),
                self._score_info.get("S_t", 0.0),
            ),
            "stage": self._stage,
            "sim_unstable": event == UNSTABLE,
            "is_success": event == REACHED_END,
            "fell": event == FELL,
            "left_course": event == LEFT_COURSE,
            "stalled": stalled,
            "gait": dict(self._gait_info),
            "pushes": [dict(r) for r in self._push_records if r["time_s"] <= now],
        }

    def _stalled(self) -> bool:
        """Whether the last ``stall_window_s`` gained less than ``stall_distance_m`` along the
        course, counted from the end of the start-up ramp (Episode End)."""
        window = self._args.stall_window_s
        if window is None:
            return False
        now, distance = self._progress[-1]
        since = now - window
        if since < self._gait.start_ramp_s - 1e-9:
            return False
        then = next(d for t, d in reversed(self._progress) if t <= since + 1e-9)
        return distance - then < self._args.stall_distance_m

    def _draw_pushes(self) -> None:
        """The episode's pushes, drawn after the other randomization (``pushes``,
        ``random_pushes``; :mod:`hunter_env.interface.pushes`), set on the simulation."""
        args = self._args
        if not args.pushes and args.random_pushes is None:
            self._push_records = []
            return
        schedule, self._push_records = draw_schedule(
            args.pushes,
            args.random_pushes,
            self.np_random,
            float(args.config.control_dt),
            self._gait.period_s,
            self._step_limit * self._step_s,
        )
        self.sim.set_pushes(schedule)

    # -- Gymnasium API ----------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        # checked before the seed is used
        config = self._args.config
        balance = config.switches.lateral_balance
        gait = episode_gait(self._args.gait, options, float(config.control_dt), balance)
        super().reset(seed=seed)
        self._set_gait(gait)
        config = self._args.draw_config(self.np_random)
        if config != self.sim.config:
            self._build(config)
        else:
            self.sim.set_params(gait_of(default_action(), gait))
        self.task.initialize_episode(self.sim, self.np_random, self.reset_noise_scale)
        self._start_episode()
        self._draw_pushes()
        if self._viewer is not None:
            self._viewer.sync(self.sim, force=True)
        info = self._info(None)
        for key in SCORE_KEYS + MEASURED_KEYS:  # no score before the first step
            del info[key]
        return self._obs.copy(), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        sim, task = self.sim, self.task
        physical = self._physical(action)
        sim.set_params(gait_of(physical, self._gait))
        if self._cycle is not None:
            self._cycle.start()
        event = loop.run(sim, self._control_steps, task)
        unstable = event == UNSTABLE
        reward, terms = 0.0, dict.fromkeys(self._reward_terms, 0.0)
        if not unstable:
            self._action = physical
            obs, score = self._observe(), task.breakdown()
            unstable = not (np.isfinite(obs).all() and all(map(math.isfinite, score.values())))
        if unstable:
            event = UNSTABLE  # a state judged on no further: not trustworthy
        else:
            failed, success = event in (FELL, LEFT_COURSE), event == REACHED_END
            reward, terms = self._reward(score, failed, success)
            self._return += reward
            self._obs = self._clip(obs)
            self._score_info, self._distance = score, task.distance(sim)
            self._stage = STAGES[sim.controller.state.stage]
        self._steps += 1
        self._progress.append((sim.time, self._distance))
        terminated = event is not None
        stalled = not terminated and self._stalled()
        truncated = not terminated and (stalled or self._steps >= self._step_limit)
        info = {**self._info(event, stalled), **terms}
        return self._obs.copy(), reward, terminated, truncated, info

    # -- rendering --------------------------------------------------------------------------
    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn(
                "HunterEnv.render() called without a render_mode; pass "
                "render_mode='rgb_array' or 'human' to gym.make"
            )
            return None
        if self.render_mode == "human":
            self._viewer.sync(self.sim, force=True)
            return None
        if self._renderer is None:
            self._renderer = FrameRenderer(self.sim, self.width, self.height)
        return self._renderer.render(self.sim)

    def _close_render(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()

    def close(self) -> None:
        self._close_render()
