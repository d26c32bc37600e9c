"""The shared vocabulary of hunter_env: legs, joints, the action and observation layouts, the
score keys and the controller's stages. One home each; everything else imports them.

Pure Python and numpy: importing this module builds nothing and does not import MuJoCo.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

#: the legs, in the order of every per-leg array: fore left, fore right, hind left, hind right
LEGS = ("FL", "FR", "HL", "HR")
#: each leg's joints, proximal to distal
LEG_JOINTS = ("abduction", "hip", "knee")
#: the 12 actuated joints (MJCF names), in qpos / ctrl order
JOINT_NAMES = tuple(f"{leg}_{joint}" for leg in LEGS for joint in LEG_JOINTS)

#: the controller's stages of Sec III (index = ``ControllerState.stage``)
STAGES = ("flat", "flat_to_slope", "slope", "slope_to_flat")

# -- action ------------------------------------------------------------------------------------
#: the action's components, in order (physical units: m, m, m, m, kg, N/m)
ACTION_NAMES = (
    "stride_m",
    "foot_height_m",
    "initial_position_m",
    "bending_m",
    "mass_kg",
    "stiffness_n_per_m",
)
#: Table I for the first four, except foot height's bounds, 0.020-0.080 m where Table I gives
#: 0.03-0.06: the paper's own Sec III.E gait (h_f = 0.080 m) and the robust gaits found below
#: Table I are actions (hunter_env/assets/README.md "Deviations"); M and K: wide enough to hold the
#: paper's M 18.43 kg, K 2857.54 N/m and K 3000 N/m with room around them (read-only)
ACTION_LOW = np.array([0.065, 0.020, 0.440, 0.110, 5.0, 1500.0])
ACTION_HIGH = np.array([0.085, 0.080, 0.450, 0.140, 40.0, 4500.0])
ACTION_LOW.setflags(write=False)
ACTION_HIGH.setflags(write=False)
#: the action space's dtype, as Gymnasium's MuJoCo envs (Stable-Baselines3's env checker asks for
#: float32); ``step`` takes float64 actions too and uses them unrounded (a tuner's genes)
ACTION_DTYPE = np.float32
#: the paper's Sec III.E gait: l_f 0.082, h_f 0.080, initial position 0.445, bending 0.134,
#: M 18 kg, K 3000 N/m
PAPER_ACTION = (0.082, 0.080, 0.445, 0.134, 18.0, 3000.0)


class ActionContract(NamedTuple):
    """What an env's action is: component names and the box bounds, as plain tuples.

    The protocol between an env and a tuner (evolve): the env class's classmethod
    ``action_contract()`` returns one, so the genes can be mapped onto the action without
    building the env. The gait options of a reset are declared the same way
    (``gait_option_contract()``)."""

    names: tuple[str, ...]
    low: tuple[float, ...]
    high: tuple[float, ...]


#: hunter_env's action contract (``HunterEnv.action_contract()``)
ACTION_CONTRACT = ActionContract(
    ACTION_NAMES, tuple(float(v) for v in ACTION_LOW), tuple(float(v) for v in ACTION_HIGH)
)

# -- gait options (episode-level, ``reset(options={"gait": {...}})``) ------------------------------
#: the GaitParams fields a reset may set for its episode, in order: the period and Eq (7)-(9)'s
#: gains, then the lateral balance's gains (used where ``lateral_balance`` is on)
#: the lateral balance's gains, options only where ``lateral_balance`` is on
BALANCE_OPTION_NAMES = (
    "balance_velocity_gain_s",
    "balance_roll_gain_m_per_rad",
    "balance_roll_rate_gain_m_s_per_rad",
    "balance_tilt_gain_m_per_rad",
    "level_roll_gain_m_per_rad",
)
GAIT_OPTION_NAMES = ("period_s", "beta", "gamma", *BALANCE_OPTION_NAMES)
#: their bounds, chosen so that the controller stays well-posed over the whole box:
#:
#: - period_s, 0.5-1.0 s: 1.0 s is the paper's own period (Sec III.E), the slowest it ran; at
#:   0.5 s a half period is still 62 control steps at 250 Hz, the expected-load blend (10 % of a
#:   half period) spans 6 of them, and the stance foot moves at 2 l_f / T <= 0.34 m/s.
#:   The env rounds it to a whole number of control periods at reset (HunterEnv's manual).
#: - beta (Eq 7-8), 1-30: the paper's "gain to prevent excessive compensation": beta >= 1 keeps
#:   the height change p / beta no larger than the bend p itself; at 30 it is under 5 mm on the
#:   15 deg slope (p = bending <= 0.14 m), i.e. off. A swing height h_f - p / beta below 0 is
#:   clipped to 0 (control/trajectory.py, compensated_heights).
#: - gamma (Eq 9), 1-10: "the gain to prevent the excessive movement": gamma >= 1 keeps the
#:   downhill legs' shift p / gamma no larger than the bend p, so their ellipse (shift + l_f / 2
#:   <= 0.18 m on the 15 deg slope) stays inside the leg's forward reach at the nominal height,
#:   0.26 m (gamma 0.5 would need 0.32 m); at 10 the shift is under 14 mm, i.e. off.
#: - the lateral balance's gains (hunter_env/control/balance.py), each from 0 (that term off) to
#:   where its offset alone reaches the 8 cm limit or the legs' shortening 4 cm at a 0.1 rad
#:   (5.7 deg) lean, 0.4 m/s of lateral velocity or 1 rad/s of roll rate: velocity 0-0.5 s, roll
#:   0-1 m/rad, roll rate 0-0.1 m s/rad, cross-slope 0-1 m/rad, levelling 0-0.4 m/rad.
GAIT_OPTION_LOW = (0.5, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0)
GAIT_OPTION_HIGH = (1.0, 30.0, 10.0, 0.5, 1.0, 0.1, 1.0, 0.4)
#: the gait options' contract (``HunterEnv.gait_option_contract()``): names and bounds
GAIT_OPTION_CONTRACT = ActionContract(GAIT_OPTION_NAMES, GAIT_OPTION_LOW, GAIT_OPTION_HIGH)

# -- observation -------------------------------------------------------------------------------
#: the observation's components, in order (the table in ``HunterEnv``'s docstring)
OBSERVATION_NAMES = (
    "roll",
    "pitch",
    "yaw",
    "gyro_x",
    "gyro_y",
    "gyro_z",
    "vel_x",
    "vel_y",
    "vel_z",
    "height_over_terrain",
    *(f"{j}_pos" for j in JOINT_NAMES),
    *(f"{j}_vel" for j in JOINT_NAMES),
    *(f"{leg}_contact" for leg in LEGS),
    *(f"{leg}_force_z" for leg in LEGS),
    "phase_sin",
    "phase_cos",
    "slope_estimate",
    "stage",
)
OBS_DIM = len(OBSERVATION_NAMES)

# -- the observation for learning (``observation_mode="cycle"``, hunter_env/interface/learning.py)
#: the body angles (rad) and rates (rad/s) summarized over the last env step's control steps
CYCLE_SIGNALS = ("roll", "pitch", "yaw", "gyro_x", "gyro_y", "gyro_z")
#: the learning observation's components, in order (the table in ``HunterEnv``'s docstring):
#: the last step's means and maxima of |.|, the state at its end, the cycle-average velocity,
#: the score's running maxima, the progress, the previous action (normalized), the stage one-hot
CYCLE_OBSERVATION_NAMES = (
    *(f"{s}_mean" for s in CYCLE_SIGNALS),
    *(f"{s}_absmax" for s in CYCLE_SIGNALS),
    "roll",
    "pitch",
    "yaw",
    "vel_x",
    "vel_y",
    "vel_z",
    "height_over_terrain",
    "slope_estimate",
    "cycle_velocity",
    "max_pitch",
    "max_roll",
    "max_yaw",
    "min_velocity",
    "max_velocity",
    "progress",
    "distance_to_goal",
    *(f"previous_{a}" for a in ACTION_NAMES),
    *(f"stage_{s}" for s in STAGES),
)

# -- the env's modes (HunterEnv arguments) -------------------------------------------------------
#: ``observation_mode``: the snapshot at the step's end (OBSERVATION_NAMES, the default), or the
#: observation for learning (CYCLE_OBSERVATION_NAMES)
OBSERVATION_MODES = ("snapshot", "cycle")
#: ``action_mode``: physical units (the default), or [-1, 1] with 0 the default gait
ACTION_MODES = ("physical", "normalized")
#: ``reward_mode``: the paper's score split over steps (the default), or progress terms
REWARD_MODES = ("score", "progress")
#: the terms of the progress reward, in the order they are summed (each in ``info``)
REWARD_TERMS = ("reward_progress", "reward_stability", "reward_fall", "reward_success")

# -- score -------------------------------------------------------------------------------------
#: the score keys of the env's ``info`` and of ``TrotTask.breakdown()``: the Eq (4) terms and their
#: inputs as read for the episode (P, R, Y in deg, V1, V2 in m/s; ``hunter_env/task/score.py``)
SCORE_KEYS = ("S_theta", "S_vmin", "S_vmax", "S_t", "P", "R", "Y", "V1", "V2")
#: the episode's measurements behind P, R, Y, V1, V2 (same info and breakdown, after SCORE_KEYS):
#: the maximum |pitch|, |roll|, |yaw| (deg), the minimum and maximum cycle-average velocity (m/s)
MEASURED_KEYS = (
    "max_pitch_deg",
    "max_roll_deg",
    "max_yaw_deg",
    "min_velocity_m_s",
    "max_velocity_m_s",
)
#: how an env step ended, the bools of the env's ``info`` (HunterEnv's Episode End)
OUTCOME_KEYS = ("sim_unstable", "is_success", "fell", "left_course", "stalled")
#: the fitness beyond the paper that ranks finishing first (hunter_env/task/score.py
#: finish_score), in the env's ``info`` at every reset and step
FINISH_KEY = "S_finish"
#: the env's ``info`` keys besides the score's, at every reset and step (HunterEnv's Info)
EPISODE_INFO_KEYS = ("distance_m", FINISH_KEY, "stage", *OUTCOME_KEYS, "gait", "pushes")
#: the terms of Eq (4): the total and its three parts
FITNESS_KEYS = ("S_t", "S_theta", "S_vmin", "S_vmax")
#: what a run's ``fitness`` may name: the terms of Eq (4), or S_finish (beyond the paper)
FITNESS_CHOICES = (*FITNESS_KEYS, FINISH_KEY)
#: no episode scores below this on any of FITNESS_CHOICES: every term of Eq (4) is >= 0
#: (hunter_env/task/score.py), so a failure's fitness must be below it
FITNESS_FLOOR = 0.0
