"""The Gymnasium env's contracts: registration, spaces, Gymnasium's checker, determinism,
pickling, vector envs. Episodes and arguments: test_env_episode.py; rendering: test_env_render.py.

No test asserts locomotion outcomes (distance, climbing): the gait is tuned elsewhere. Episodes
are kept short with max_episode_steps.
"""

import math
import pickle
import subprocess
import sys
import warnings
from copy import deepcopy

import gymnasium as gym
import numpy as np
import pytest
from env_testutil import (
    IDS,
    INFO_KEYS,
    bits,
    foot_forces_body,
    foot_friction,
    make,
    mj_state,
    random_actions,
    run,
)
from gymnasium.utils.env_checker import check_env

import hunter_env
from hunter_env import names
from hunter_env.env import HunterEnv
from hunter_env.interface.actions import default_action, paper_action
from hunter_env.names import (
    ACTION_HIGH,
    ACTION_LOW,
    ACTION_NAMES,
    JOINT_NAMES,
    OBS_DIM,
    OBSERVATION_NAMES,
    STAGES,
)


# -- registration ---------------------------------------------------------------------------------
@pytest.mark.parametrize("env_id, course", IDS.items())
def test_registered_with_course_and_time_limit(env_id, course):
    spec = gym.spec(env_id)
    assert spec.kwargs == {"course": course}
    assert spec.max_episode_steps is None  # the env truncates by its course's own limit
    env = HunterEnv(course)
    assert env.episode_steps is None  # the time limit decides, at each reset
    assert env._args.time_limit_s == hunter_env.ENV_IDS[env_id][1] >= 80.0
    assert spec.entry_point == "hunter_env.env:HunterEnv"


@pytest.mark.parametrize("env_id", sorted(IDS))
def test_a_v0_id_names_its_v1(env_id):
    old = env_id.replace("-v1", "-v0")
    with pytest.warns(DeprecationWarning), pytest.raises(gym.error.DeprecatedEnv, match=env_id):
        gym.make(old)


def python(code):
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True
    ).stdout.split()


def test_import_is_light():
    # registering the ids neither imports MuJoCo nor the env module (so builds no model)
    assert python(
        "import sys, hunter_env, gymnasium as gym; print(gym.spec('HunterFlat-v1').id,"
        " 'mujoco' in sys.modules, 'hunter_env.env' in sys.modules)"
    ) == ["HunterFlat-v1", "False", "False"]


def test_make_with_module_prefix_without_importing_first():
    assert python(
        "import gymnasium as gym; env = gym.make('hunter_env:HunterSlope-v1'); "
        "print(type(env.unwrapped).__name__, env.unwrapped.sim.course.name, "
        "env.unwrapped._args.time_limit_s)"
    ) == ["HunterEnv", "slope1", "80.0"]


# -- spaces ---------------------------------------------------------------------------------------
def test_action_space_is_the_documented_box():
    env = HunterEnv("flat")
    box = env.action_space
    # float32, as Gymnasium's MuJoCo envs (step takes float64 unrounded: test_env_episode.py)
    assert box.shape == (6,) and box.dtype == np.float32
    # h_f's lower bound 0.020 m is below Table I's 0.030 (hunter_env/assets/README.md "Deviations")
    np.testing.assert_array_equal(ACTION_LOW, [0.065, 0.020, 0.440, 0.110, 5.0, 1500.0])
    np.testing.assert_array_equal(ACTION_HIGH, [0.085, 0.080, 0.450, 0.140, 40.0, 4500.0])
    # the float32 bounds: the float64 box's, rounded outward by at most one float32 step
    assert np.all(box.low <= ACTION_LOW) and np.all(box.high >= ACTION_HIGH)
    assert np.all(np.nextafter(box.low, np.float32(np.inf)) > ACTION_LOW)
    assert np.all(np.nextafter(box.high, np.float32(-np.inf)) < ACTION_HIGH)
    for corner in (ACTION_LOW, ACTION_HIGH):
        assert corner.astype(np.float32) in box and list(corner) in box
    assert ACTION_NAMES == (
        "stride_m",
        "foot_height_m",
        "initial_position_m",
        "bending_m",
        "mass_kg",
        "stiffness_n_per_m",
    )
    # the paper's M 18.43 kg, K 2857.54 N/m and K 3000 N/m lie inside with room
    for name, value in (
        ("mass_kg", 18.43),
        ("stiffness_n_per_m", 2857.54),
        ("stiffness_n_per_m", 3000.0),
    ):
        i = ACTION_NAMES.index(name)
        assert ACTION_LOW[i] < 0.6 * value and ACTION_HIGH[i] > 1.4 * value
    np.testing.assert_array_equal(default_action(), [0.082, 0.030, 0.445, 0.134, 18.0, 3000.0])
    np.testing.assert_array_equal(paper_action(), [0.082, 0.080, 0.445, 0.134, 18.0, 3000.0])
    for action in (default_action(), paper_action()):
        assert action.astype(np.float32) in box
    with pytest.raises(ValueError):
        ACTION_LOW[0] = 0.0  # the module constants are read-only


def test_action_contract_is_the_action_space():
    contract = HunterEnv.action_contract()  # a classmethod: nothing is built
    assert isinstance(contract, names.ActionContract)
    assert contract == (names.ACTION_NAMES, tuple(names.ACTION_LOW), tuple(names.ACTION_HIGH))
    assert all(type(v) is float for v in contract.low + contract.high)
    box = HunterEnv("flat").action_space
    assert contract.low == tuple(ACTION_LOW.tolist()) and contract.high == tuple(
        ACTION_HIGH.tolist()
    )
    np.testing.assert_allclose(box.low, contract.low, rtol=1e-7)  # float32 of the same box
    np.testing.assert_allclose(box.high, contract.high, rtol=1e-7)
    assert contract.names == ACTION_NAMES and len(contract.names) == box.shape[0]
    # the registry's entry point answers it (how evolve reads it)
    entry = gym.spec("HunterSlope-v1").entry_point
    module, _, attr = entry.partition(":")
    assert getattr(sys.modules[module], attr).action_contract() == contract


def test_observation_phase_and_force_are_the_controllers():
    env = HunterEnv("slope1")
    env.reset(seed=1)
    sim = env.sim
    ix = {n: i for i, n in enumerate(OBSERVATION_NAMES)}
    forces = slice(ix["FL_force_z"], ix["HR_force_z"] + 1)
    for _ in range(3):
        obs, *_ = env.step(default_action())
        st = sim.controller.state
        # the phase: what the controller reports, at the time the observation shows
        assert st.phase_rad == pytest.approx(2 * math.pi * sim.time / sim.params.period_s, abs=1e-9)
        assert (obs[ix["phase_sin"]], obs[ix["phase_cos"]]) == (
            math.sin(st.phase_rad),
            math.cos(st.phase_rad),
        )
        assert obs[ix["slope_estimate"]] == st.slope_estimate_rad
        assert obs[ix["stage"]] == st.stage
        # the force: the sim's one read-out, exactly what the controller gets at its next step
        assert obs[forces].tolist() == sim.foot_force_n
        sim.control_step()
        assert sim.controller.state.foot_force_n == obs[forces].tolist()


def test_observation_space_layout():
    env = HunterEnv("flat")
    box = env.observation_space
    assert box.shape == (OBS_DIM,) == (46,) and len(OBSERVATION_NAMES) == 46
    assert box.dtype == np.float64
    model = env.sim.model
    assert JOINT_NAMES == tuple(model.joint(i).name for i in range(1, model.njnt))
    ix = {n: i for i, n in enumerate(OBSERVATION_NAMES)}
    assert (box.low[ix["pitch"]], box.high[ix["pitch"]]) == (-math.pi / 2, math.pi / 2)
    assert (box.low[ix["FL_knee_pos"]], box.high[ix["FL_knee_pos"]]) == (-2.7, -0.2)
    assert (box.low[ix["HR_contact"]], box.high[ix["HR_contact"]]) == (0.0, 1.0)
    assert (box.low[ix["stage"]], box.high[ix["stage"]]) == (0.0, len(STAGES) - 1)
    assert np.isinf(box.high[ix["gyro_x"]]) and np.isinf(box.low[ix["FL_force_z"]])

    obs, _ = env.reset(seed=0)
    assert obs in box and np.isfinite(obs).all()
    sim = env.sim
    np.testing.assert_array_equal(
        obs[ix["FL_abduction_pos"] : ix["HR_knee_pos"] + 1], sim.data.qpos[7:19]
    )
    assert obs[ix["height_over_terrain"]] == sim.height_over_terrain()
    assert (obs[ix["phase_sin"]], obs[ix["phase_cos"]]) == (0.0, 1.0)  # t = 0
    assert obs[ix["stage"]] == 0.0  # flat
    obs, *_ = env.step(default_action())
    flags = obs[ix["FL_contact"] : ix["HR_contact"] + 1]
    assert set(flags.tolist()) <= {0.0, 1.0}
    np.testing.assert_array_equal(flags, sim.sensors.contact_flags(sim.data))
    np.testing.assert_array_equal(
        obs[ix["FL_force_z"] : ix["HR_force_z"] + 1], foot_forces_body(sim.sensors, sim.data)[:, 2]
    )
    np.testing.assert_array_equal(
        obs[ix["gyro_x"] : ix["gyro_z"] + 1], sim.sensors.angular_velocity(sim.data)
    )


# -- Gymnasium's checker ------------------------------------------------------------------------
EXPECTED_CHECKER_WARNINGS = (
    "symmetric and normalized space",  # the action is in physical units, on purpose
    "minimum value is -infinity",
    "maximum value is infinity",  # velocities, forces
)


@pytest.mark.parametrize("env_id", IDS)
def test_check_env(env_id):
    env = gym.make(env_id)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        # skip_render_check: it opens every render mode, "human" too (a window); the rgb_array
        # frame is checked by Gymnasium's render checker in test_rgb_array_frame
        check_env(env.unwrapped, skip_render_check=True)
    unexpected = [
        str(w.message)
        for w in caught
        if not any(s in str(w.message) for s in EXPECTED_CHECKER_WARNINGS)
    ]
    assert unexpected == []
    env.close()


# -- determinism ----------------------------------------------------------------------------------
def test_same_seed_and_actions_give_bit_identical_episodes():
    # reset noise and domain randomization on, so that the seed matters
    kwargs = dict(
        reset_noise_scale=0.02,
        friction_range=(0.5, 0.9),
        slope_jitter_deg=2.0,
        trunk_mass_scale_range=(0.9, 1.1),
    )
    actions = random_actions(5, seed=7)
    a = run(make(steps=5, **kwargs), actions, seed=11)
    b = run(make(steps=5, **kwargs), actions, seed=11)
    assert len(a[1]) >= 1 and bits(a) == bits(b)
    # the same env again from the same seed, after an episode with another seed in between
    env = make(steps=5, **kwargs)
    run(env, actions[:2], seed=12)
    assert bits(run(env, actions, seed=11)) == bits(a)
    # and another seed gives another start
    c = run(make(steps=5, **kwargs), actions, seed=13)
    assert bits(c[0][0]) != bits(a[0][0])


def test_reset_with_seed_restores_the_mujoco_state():
    env = make(reset_noise_scale=0.02)
    env.reset(seed=5)
    first = mj_state(env)
    for a in random_actions(3, seed=1):
        env.step(a)
    assert mj_state(env)["time"] > 0.0
    env.reset(seed=5)
    again = mj_state(env)
    assert again.keys() == first.keys()
    for k in first:
        assert bits(again[k]) == bits(first[k]), k


# -- pickling and vector envs ------------------------------------------------------------------
def test_env_pickles_and_the_copy_behaves_the_same():
    env = make(steps=3, course=[(2.0, 0.0), (1.0, 5.0)], friction=0.8, cycles_per_step=1)
    env.reset(seed=3)
    env.step(default_action())
    clone = pickle.loads(pickle.dumps(env))
    assert type(clone.unwrapped) is HunterEnv
    assert clone.unwrapped._ezpickle_kwargs == env.unwrapped._ezpickle_kwargs
    assert clone.unwrapped._ezpickle_kwargs["friction"] == 0.8
    assert foot_friction(clone.unwrapped.sim) == 0.8
    assert clone.spec.max_episode_steps == 3
    actions = random_actions(3, seed=2)
    assert bits(run(clone, actions, seed=9)) == bits(run(env, actions, seed=9))
    assert bits(run(deepcopy(env.unwrapped), actions, seed=9)) == bits(
        run(env.unwrapped, actions, seed=9)
    )


def test_async_vector_env_with_two_envs_steps():
    envs = gym.make_vec(
        "hunter_env:HunterFlat-v1", num_envs=2, vectorization_mode="async", max_episode_steps=2
    )
    try:
        obs, info = envs.reset(seed=[1, 2])
        assert obs.shape == (2, OBS_DIM)
        for _ in range(2):
            obs, rew, term, trunc, info = envs.step(np.stack([default_action()] * 2))
        assert obs.shape == (2, OBS_DIM) and np.isfinite(obs).all() and rew.shape == (2,)
        assert INFO_KEYS <= set(info) and info["S_t"].shape == (2,)
        assert np.isfinite(info["S_t"]).all() and info["stage"].tolist()[0] in STAGES
        assert (term | trunc).all()  # 2 steps: the time limit (or an earlier end) for both
    finally:
        envs.close()
