"""The env's episodes: reward = score, the step length, termination (forced by moving the MuJoCo
state directly), argument checks, and actions."""

import inspect
import math

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from env_testutil import INFO_KEYS, RESET_INFO_KEYS, bits, foot_friction, make, run

from hunter_env.env import HunterEnv
from hunter_env.interface.actions import default_action
from hunter_env.names import ACTION_HIGH, ACTION_LOW, ACTION_NAMES, SCORE_KEYS, STAGES


# -- reward and info ----------------------------------------------------------------------------
def test_return_equals_the_final_score():
    env = make("HunterCourse-v1", steps=8)
    obs, rewards, infos, _ = run(env, [default_action()] * 8, seed=0)
    ret = 0.0
    for r in rewards:
        ret += r
    final = infos[-1]
    assert rewards[0] == infos[1]["S_t"]  # the first step's reward is S_t itself
    assert ret == pytest.approx(final["S_t"], rel=1e-14, abs=1e-14)
    assert RESET_INFO_KEYS | {"gait"} == set(infos[0])  # no score before the first step
    for info in infos[1:]:
        assert INFO_KEYS | {"gait"} == set(info)
        assert info["gait"] == {"period_s": 0.8, "beta": 10.0, "gamma": 4.0}  # the defaults
        assert info["S_t"] == info["S_theta"] + info["S_vmin"] + info["S_vmax"]
        assert info["stage"] in STAGES
        assert all(math.isfinite(info[k]) for k in SCORE_KEYS)
    # S_t is Eq (4) of the tracker's P, R, Y
    expected_theta = 100.0 / (final["P"] + final["R"] + final["Y"] + 1.0)
    assert final["S_theta"] == pytest.approx(expected_theta, rel=1e-12)
    assert all(np.isfinite(o).all() and o in env.observation_space for o in obs)


def test_one_step_is_cycles_per_step_gait_periods():
    for cycles in (1, 2):
        env = make("HunterFlat-v1", cycles_per_step=cycles)
        env.reset(seed=0)
        _, _, term, trunc, _ = env.step(default_action())
        sim = env.unwrapped.sim
        assert not term and not trunc
        assert sim.time == pytest.approx(cycles * sim.params.period_s, abs=1e-9)
        assert env.unwrapped.metadata["render_fps"] == pytest.approx(1.0 / sim.time, rel=1e-9)


def test_time_limit_truncates():
    env = make("HunterFlat-v1", steps=1)
    env.reset(seed=0)
    _, _, term, trunc, info = env.step(default_action())
    assert (term, trunc) == (False, True)
    assert (info["fell"], info["is_success"], info["sim_unstable"]) == (False, False, False)


# -- termination --------------------------------------------------------------------------------
def test_forced_fall_terminates():
    env = make()
    env.reset(seed=0)
    d = env.unwrapped.sim.data
    d.qpos[3:7] = [math.cos(math.radians(40)), math.sin(math.radians(40)), 0.0, 0.0]  # roll 80
    _, reward, term, trunc, info = env.step(default_action())
    assert (term, trunc) == (True, False)
    assert (info["fell"], info["sim_unstable"], info["is_success"]) == (True, False, False)
    assert math.isfinite(reward) and info["max_roll_deg"] > 50.0
    # read at the fall: P = R = 50, Y = 180 deg, S_vmin = S_vmax = 0 (hunter_env/task/score.py)
    assert (info["P"], info["R"], info["Y"], info["S_vmin"], info["S_vmax"]) == (50, 50, 180, 0, 0)
    assert info["S_t"] == reward == 100.0 / 281.0  # the first step: its reward is S_t
    # it stopped at the fall, well inside the gait cycle
    assert env.unwrapped.sim.time < 0.5 * env.unwrapped.sim.params.period_s


def test_forced_instability_terminates_with_the_last_finite_observation(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo appends its warning to ./MUJOCO_LOG.TXT
    env = make()
    obs0, _ = env.reset(seed=0)
    info0 = env.unwrapped.task.breakdown()  # the score the env holds before the first step
    env.unwrapped.sim.data.qvel[0] = np.nan  # MuJoCo warns (bad qvel) on the next physics step
    obs, reward, term, trunc, info = env.step(default_action())
    assert (term, trunc, reward) == (True, False, 0.0)
    assert (info["sim_unstable"], info["fell"], info["is_success"]) == (True, False, False)
    assert np.isfinite(obs).all() and bits(obs) == bits(obs0)
    assert {k: info[k] for k in SCORE_KEYS} == {k: info0[k] for k in SCORE_KEYS}


def test_forced_instability_keeps_return_equal_to_score(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    env = make(steps=5)
    env.reset(seed=0)
    _, r1, *_ = env.step(default_action())
    env.unwrapped.sim.data.qacc_warmstart[:] = np.inf
    env.unwrapped.sim.data.qvel[:] = 1e30
    _, r2, term, _, info = env.step(default_action())
    assert term and info["sim_unstable"] and r2 == 0.0
    assert r1 + r2 == info["S_t"]
    assert "unstable" in (tmp_path / "MUJOCO_LOG.TXT").read_text()


def test_reaching_the_goal_terminates_with_success():
    env = make()
    env.reset(seed=0)
    sim = env.unwrapped.sim
    course, d = sim.course, sim.data
    x0, x1 = d.qpos[0], course.goal_x + 0.05  # teleport onto the final flat, past the goal
    d.qpos[2] += course.height(x1) - course.height(x0)
    d.qpos[0] = x1
    obs, reward, term, trunc, info = env.step(default_action())
    assert (term, trunc) == (True, False)
    assert (info["is_success"], info["fell"], info["sim_unstable"]) == (True, False, False)
    assert info["distance_m"] > 3.5 and math.isfinite(reward) and np.isfinite(obs).all()


# -- arguments ------------------------------------------------------------------------------------
@pytest.mark.filterwarnings("ignore:.*render_mode='vr'")  # gym.make's own warning, then ours
@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"course": "everest"}, "unknown course"),
        ({"course": [(2.0, 60.0)]}, "angle"),
        ({"course": [(1.0, 0.0)]}, "too short"),
        ({"impedance": "yes"}, "impedance"),
        ({"slope_recognition": 1}, "slope_recognition"),
        ({"physics_dt": -0.002}, "physics_dt"),
        ({"control_dt": 0.003}, "whole multiple"),
        ({"control_dt": 0.006}, "gait period"),
        ({"cycles_per_step": 0}, "cycles_per_step"),
        ({"cycles_per_step": 1.5}, "cycles_per_step"),
        ({"friction": 0.0}, "friction"),
        ({"w2": -1.0}, "w2"),
        ({"alpha1": "big"}, "alpha1"),
        ({"v_floor": 0.0}, "v_floor"),
        (
            {"score_reading": "floor"},
            "argument score: score parameter score_reading must be 'monotone' or 'paper'",
        ),
        ({"score_reading": 1}, "score_reading"),
        ({"reset_noise_scale": -0.1}, "reset_noise_scale"),
        ({"damping_n_s_per_m": -5.0}, "damping_n_s_per_m"),
        ({"friction_range": (0.9, 0.5)}, "friction_range"),
        ({"friction_range": 0.5}, "friction_range"),
        ({"trunk_mass_scale_range": (0.0, 1.1)}, "trunk_mass_scale_range"),
        ({"slope_jitter_deg": 30.0}, "slope_jitter_deg"),
        ({"slope_jitter_deg": math.inf}, "slope_jitter_deg"),
        ({"render_mode": "vr"}, "render_mode"),
        ({"width": 0}, "width"),
        ({"variable_impedence": False}, "unknown argument"),
        ({"observation_mode": "pixels"}, "observation_mode must be 'snapshot' or 'cycle'"),
        ({"action_mode": "unit"}, "action_mode must be 'physical' or 'normalized'"),
        ({"reward_mode": "sparse"}, "reward_mode must be 'score' or 'progress'"),
        ({"fall_penalty": -1.0}, "fall_penalty"),
        ({"progress_reward_weight": math.nan}, "progress_reward_weight"),
        ({"episode_steps": 0}, "episode_steps"),
    ],
)
def test_bad_arguments_raise_at_make(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make("HunterSlope-v1", **kwargs)


def test_signature_lists_the_arguments():

    names = list(inspect.signature(HunterEnv).parameters)
    assert names == list(inspect.signature(HunterEnv.__init__).parameters)[1:]
    assert names[:2] == ["course", "impedance"] and names[-3:] == ["render_mode", "width", "height"]
    assert len(names) == 38 and "unknown" not in names


def test_switches_and_damping_reach_the_controller():
    env = make(impedance=False, slope_recognition=False, damping_n_s_per_m=300.0).unwrapped
    assert (
        env.sim.controller.switches.impedance,
        env.sim.controller.switches.slope_recognition,
        env.sim.controller.switches.position_control,
    ) == (False, False, True)
    env.reset(seed=0)
    env.step(default_action())
    assert env.sim.params.damping == 300.0
    critical = make().unwrapped
    critical.reset(seed=0)
    critical.step(default_action())  # M 18, K 3000: B = 2 sqrt(M K)
    assert critical.sim.params.damping == pytest.approx(2.0 * math.sqrt(18.0 * 3000.0), rel=1e-12)


def test_domain_randomization_draws_at_reset():
    plain = make().unwrapped
    sim = plain.sim
    plain.reset(seed=0)
    assert plain.sim is sim and sim.config.contact.friction == 0.6  # off: nothing is rebuilt

    env = make(
        "HunterCourse-v1",
        friction_range=(0.4, 0.9),
        trunk_mass_scale_range=(0.8, 1.2),
        slope_jitter_deg=3.0,
    ).unwrapped
    base_trunk = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_BODY, "trunk")
    base_mass = sim.model.body_mass[base_trunk]
    base_angles = [s.angle_deg for s in env._args.course.segments]
    draws = []
    for seed in (0, 1, 0):
        env.reset(seed=seed)
        cfg, model = env.sim.config, env.sim.model
        f, m = cfg.contact.friction, cfg.trunk_mass_scale
        assert 0.4 <= f <= 0.9 and foot_friction(env.sim) == f
        assert 0.8 <= m <= 1.2 and model.body_mass[base_trunk] == pytest.approx(base_mass * m)
        angles = [s.angle_deg for s in env.sim.course.segments]
        for a, a0 in zip(angles, base_angles, strict=True):
            assert (a == 0.0) if a0 == 0.0 else (abs(a - a0) <= 3.0 and a != a0)
        draws.append((f, m, *angles))
    assert draws[0] == draws[2] and draws[0] != draws[1]


# -- actions --------------------------------------------------------------------------------------
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_action_raises_naming_the_component(bad):
    env = make()
    env.reset(seed=0)
    action = default_action()
    action[ACTION_NAMES.index("foot_height_m")] = bad
    with pytest.raises(ValueError, match="foot_height_m"):
        env.step(action)


@pytest.mark.parametrize(
    ("action", "dtype"),
    [
        (default_action() + 0j, "complex128"),  # its imaginary part would be dropped
        (np.ones(6, dtype=bool), "bool"),
        (np.array(["0.07"] * 6), "<U4"),
    ],
)
def test_an_action_that_is_not_real_numbers_raises_naming_its_dtype(action, dtype):
    env = make()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=rf"must be real numbers .*; got dtype {dtype}$"):
        env.step(action)


def test_float64_actions_are_used_unrounded_float32_ones_exactly():
    action = default_action()
    action[ACTION_NAMES.index("stride_m")] = 0.0812345678901234  # not a float32
    rounded = action.astype(np.float32)
    assert rounded.astype(np.float64)[0] != action[0]
    env = make()
    env.reset(seed=0)
    env.step(action)
    assert env.unwrapped.sim.params.stride_m == action[0]  # what the controller runs
    env.reset(seed=0)
    env.step(rounded)
    assert env.unwrapped.sim.params.stride_m == float(rounded[0])
    env.step(np.arange(6))  # integers are real numbers (clipped into the box)


def test_wrong_action_shape_raises():
    env = make()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(5))


def test_out_of_bounds_action_is_clipped():
    env, ref = make(), make()
    env.reset(seed=0), ref.reset(seed=0)
    wild = np.array([1.0, -1.0, 0.5, 0.0, 1e6, 10.0])
    a = env.step(wild)
    clipped = np.array(
        [
            ACTION_HIGH[0],
            ACTION_LOW[1],
            ACTION_HIGH[2],
            ACTION_LOW[3],
            ACTION_HIGH[4],
            ACTION_LOW[5],
        ]
    )
    params = env.unwrapped.sim.params
    assert [getattr(params, n) for n in ACTION_NAMES] == clipped.tolist()
    assert bits(a) == bits(ref.step(clipped))
