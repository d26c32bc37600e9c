"""The gait options of a reset, ``reset(options={"gait": {...}})``: the contract, what they change
(and that their defaults change nothing, bit for bit), the period's rounding to control periods,
the errors, and that determinism, pickling and vector envs keep working with them."""

import math
import pickle
import sys
from dataclasses import fields

import gymnasium as gym
import numpy as np
import pytest
from env_testutil import bits, make, random_actions

from hunter_env import names
from hunter_env.clock import whole_period
from hunter_env.control.gait import GaitParams
from hunter_env.env import HunterEnv
from hunter_env.interface.actions import default_action
from hunter_env.names import GAIT_OPTION_HIGH, GAIT_OPTION_LOW, GAIT_OPTION_NAMES
from hunter_env.sim.simulation import DEFAULT_CONTROL_DT

ROBUST = {"period_s": 0.64, "gamma": 3.5, "beta": 9.0}
DR = dict(reset_noise_scale=0.02, friction_range=(0.5, 0.9), slope_jitter_deg=2.0)


def episode(env, actions, seed, options=None):
    """(observations, rewards, infos) of an episode from reset(seed=seed, options=options)."""
    obs, info = env.reset(seed=seed, options=options)
    out = ([obs], [], [info])
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out[0].append(obs), out[1].append(r), out[2].append(info)
        if term or trunc:
            break
    return out


# -- the contract -------------------------------------------------------------------------------
def test_the_contract_is_names_py_and_builds_nothing():
    contract = HunterEnv.gait_option_contract()  # a classmethod
    assert isinstance(contract, names.ActionContract)
    assert contract == (GAIT_OPTION_NAMES, GAIT_OPTION_LOW, GAIT_OPTION_HIGH)
    assert contract.names[:3] == ("period_s", "beta", "gamma")
    assert contract.names[3:] == names.BALANCE_OPTION_NAMES
    assert contract.low == (0.5, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert contract.high == (1.0, 30.0, 10.0, 0.5, 1.0, 0.1, 1.0, 0.4)
    assert all(type(v) is float for v in contract.low + contract.high)
    # GaitParams fields, whose defaults lie inside the bounds
    gait = GaitParams()
    assert set(contract.names) <= {f.name for f in fields(GaitParams)}
    for name, low, high in zip(*contract, strict=True):
        if name in names.BALANCE_OPTION_NAMES:  # 0 turns a term off
            assert low <= getattr(gait, name) < high
        else:
            assert low < getattr(gait, name) < high
    # the registry's entry point answers it, as for the action
    module, _, attr = gym.spec("HunterSlope-v1").entry_point.partition(":")
    assert getattr(sys.modules[module], attr).gait_option_contract() == contract


# -- the defaults change nothing ------------------------------------------------------------------
@pytest.mark.parametrize(
    "options",
    [
        {},
        {"gait": None},
        {"gait": {}},
        {"gait": {"period_s": 0.8}},
        {"gait": {"period_s": 0.8, "beta": 10.0, "gamma": 4.0}},
        {"gait": {"period_s": 0.8004, "beta": 10, "gamma": np.float32(4.0)}},  # rounds to 0.8
    ],
)
def test_the_defaults_given_explicitly_are_the_default_episode_bit_for_bit(options):
    actions = random_actions(3, seed=5)
    plain = episode(make(steps=3, **DR), actions, seed=4)
    env = make(steps=3, **DR)
    assert bits(episode(env, actions, seed=4, options=options)) == bits(plain)
    env.reset(seed=4, options=options)
    assert env.unwrapped.sim.params == GaitParams()  # the default action in the default gait


# -- the options change the episode ---------------------------------------------------------------
def test_a_period_sets_the_gait_the_step_length_and_the_score_window():
    env = make(steps=3)
    _, info = env.reset(seed=0, options={"gait": ROBUST})
    sim, task = env.unwrapped.sim, env.unwrapped.task
    assert sim.params == GaitParams(period_s=0.64, beta=9.0, gamma=3.5)
    assert info["gait"] == {"period_s": 0.64, "beta": 9.0, "gamma": 3.5}
    assert all(type(v) is float for v in info["gait"].values())
    assert (
        task.tracker.window == round(0.64 / DEFAULT_CONTROL_DT) and sim.listeners.count(task) == 1
    )
    assert env.unwrapped.metadata["render_fps"] == 1.0 / 0.64
    _, _, _, _, info = env.step(default_action())
    assert sim.time == pytest.approx(0.64, abs=1e-12)  # one step = one gait cycle of 0.64 s
    assert sim.params.period_s == 0.64 and info["gait"]["period_s"] == 0.64
    # the next reset without options is the env's default again
    _, info = env.reset(seed=0)
    assert env.unwrapped.sim.params == GaitParams() and info["gait"]["period_s"] == 0.8
    assert env.unwrapped.task.tracker.window == round(0.8 / DEFAULT_CONTROL_DT)
    assert env.unwrapped.metadata["render_fps"] == 1.0 / 0.8


def test_a_different_period_gives_a_different_trajectory():
    actions = [default_action()] * 2
    slow = episode(make(steps=2), actions, seed=0)
    fast = episode(make(steps=2), actions, seed=0, options={"gait": {"period_s": 0.64}})
    assert bits(slow[0][0]) == bits(fast[0][0])  # the same start
    assert not np.array_equal(slow[0][1], fast[0][1])
    assert slow[2][1]["distance_m"] != fast[2][1]["distance_m"]


@pytest.mark.parametrize("gait", [{"gamma": 2.0}, {"beta": 3.0}])
def test_beta_and_gamma_act_through_the_centre_point_movement_only(gait):
    # Eq (7)-(9) scale p(t), which stays 0 while the controller sees flat ground: the episodes
    # are bit-identical until the slope is recognised, and differ after
    actions = [default_action()] * 11
    base = episode(make(steps=11), actions, seed=0)
    other = episode(make(steps=11), actions, seed=0, options={"gait": gait})
    flat = [i for i, info in enumerate(base[2]) if info["stage"] == "flat"]
    assert len(flat) >= 5 and flat == list(range(len(flat)))
    for i in flat:
        assert bits(other[0][i]) == bits(base[0][i]), i
    assert base[2][-1]["stage"] != "flat"
    assert not np.array_equal(other[0][-1], base[0][-1])


# -- the period's rounding ------------------------------------------------------------------------
@pytest.mark.parametrize(
    "period, control_dt, expected",
    [
        (0.643, 0.01, 0.64),
        (0.647, 0.01, 0.65),
        (0.7, 0.01, 0.7),  # not 70 * 0.01 = 0.7000000000000001
        (0.57, 0.01, 0.57),  # not 57 * 0.01 = 0.5700000000000001
        (0.655, 0.02, 0.66),
        (0.5, 0.01, 0.5),
        (1.0, 0.01, 1.0),
    ],
)
def test_the_period_is_rounded_to_whole_control_periods(period, control_dt, expected):
    assert whole_period(period, control_dt) == expected
    env = make(steps=1, control_dt=control_dt)
    _, info = env.reset(seed=0, options={"gait": {"period_s": period}})
    assert info["gait"]["period_s"] == expected == env.unwrapped.sim.params.period_s
    n = round(expected / control_dt)
    assert env.unwrapped.task.tracker.window == n
    env.step(default_action())
    assert env.unwrapped.sim.time == pytest.approx(n * control_dt, abs=1e-12)


def test_the_step_is_cycles_per_step_periods_of_the_option():
    env = make(steps=1, cycles_per_step=2)
    env.reset(seed=0, options={"gait": {"period_s": 0.5}})
    env.step(default_action())
    assert env.unwrapped.sim.time == pytest.approx(1.0, abs=1e-12)


# -- errors ---------------------------------------------------------------------------------------
ALLOWED = "period_s [0.5, 1] s, beta [1, 30], gamma [1, 10]"


@pytest.mark.parametrize(
    "options, match",
    [
        ([("gait", {})], "reset options must be None or a mapping with the key(s) ['gait']"),
        ({"gate": {}}, "unknown key(s) 'gate'; the keys are ['gait']"),
        ({"gait": 0.64}, "gait must be a mapping {name: number}; the gait options are " + ALLOWED),
        ({"gait": {"period": 0.6}}, "unknown key(s) 'period'; the gait options are " + ALLOWED),
        ({"gait": {"stride_m": 0.07}}, "unknown key(s) 'stride_m'"),  # an action, not an option
        ({"gait": {"period_s": 0.49}}, "gait.period_s must be a finite number in [0.5, 1] s"),
        ({"gait": {"period_s": 1.01}}, "gait.period_s must be a finite number in [0.5, 1] s"),
        ({"gait": {"beta": 0.5}}, "gait.beta must be a finite number in [1, 30], got 0.5"),
        ({"gait": {"beta": 31}}, "gait.beta must be a finite number in [1, 30], got 31"),
        ({"gait": {"gamma": 0.9}}, "gait.gamma must be a finite number in [1, 10], got 0.9"),
        ({"gait": {"gamma": math.nan}}, "gait.gamma must be a finite number in [1, 10], got nan"),
        ({"gait": {"beta": math.inf}}, "gait.beta must be a finite number in [1, 30], got inf"),
        ({"gait": {"gamma": True}}, "gait.gamma must be a finite number in [1, 10], got True"),
        ({"gait": {"beta": "9"}}, "gait.beta must be a finite number in [1, 30], got '9'"),
        # an int beyond the float range: not an OverflowError
        ({"gait": {"beta": 10**400}}, "gait.beta must be a finite number in [1, 30], got an "),
        ({"gait": {"beta": 10**400}}, "got an integer of about 10**400;"),
        ({"gait": {"gamma": -(10**5000)}}, "got an integer of about 10**5000;"),
    ],
)
def test_bad_options_raise_naming_the_key_and_what_is_allowed(options, match):
    env = make(steps=1)
    env.reset(seed=1)
    before = env.unwrapped.np_random.bit_generator.state
    with pytest.raises(ValueError, match=r"^HunterEnv reset option") as err:
        env.reset(seed=2, options=options)
    assert match in str(err.value)
    # raised before anything moved: the seed generator and the gait are the previous episode's
    assert env.unwrapped.np_random.bit_generator.state == before
    assert env.unwrapped.sim.params == GaitParams()


# -- determinism, pickling, vector envs -----------------------------------------------------------
def test_same_seed_and_options_give_bit_identical_episodes():
    actions = random_actions(4, seed=3)
    options = {"gait": ROBUST}
    a = episode(make(steps=4, **DR), actions, seed=11, options=options)
    b = episode(make(steps=4, **DR), actions, seed=11, options=options)
    assert len(a[1]) >= 1 and bits(a) == bits(b)
    # the same env again, after an episode with other options in between
    env = make(steps=4, **DR)
    episode(env, actions[:2], seed=12, options={"gait": {"period_s": 0.9, "beta": 20.0}})
    assert bits(episode(env, actions, seed=11, options=options)) == bits(a)


def test_pickled_env_runs_the_same_episode_with_options():
    env = make(steps=3, friction=0.8)
    env.reset(seed=3, options={"gait": ROBUST})
    env.step(default_action())
    clone = pickle.loads(pickle.dumps(env))
    assert clone.unwrapped._ezpickle_kwargs == env.unwrapped._ezpickle_kwargs
    assert "options" not in clone.unwrapped._ezpickle_kwargs  # an episode's, not the env's
    actions = random_actions(3, seed=2)
    options = {"gait": ROBUST}
    assert bits(episode(clone, actions, 9, options)) == bits(episode(env, actions, 9, options))


def test_a_listener_of_the_sim_survives_a_new_period():
    env = make(steps=2)
    env.reset(seed=0)
    sim = env.unwrapped.sim

    class Counter:
        calls = 0

        def on_control_step(self, sim):
            self.calls += 1

    counter = Counter()
    sim.add_listener(counter)
    env.reset(seed=0, options={"gait": {"period_s": 0.5}})
    assert env.unwrapped.sim is sim and counter in sim.listeners
    assert sim.listeners.count(env.unwrapped.task) == 1
    env.step(default_action())
    assert counter.calls == round(0.5 / DEFAULT_CONTROL_DT)


def test_sync_vector_env_passes_the_options_to_every_env():
    envs = gym.make_vec(
        "hunter_env:HunterFlat-v1", num_envs=2, vectorization_mode="sync", max_episode_steps=1
    )
    try:
        _, info = envs.reset(seed=[1, 2], options={"gait": {"period_s": 0.6431}})
        assert info["gait"]["period_s"].tolist() == [0.644, 0.644]  # 161 control steps
        assert info["gait"]["gamma"].tolist() == [4.0, 4.0]
        _, _, _, _, info = envs.step(np.stack([default_action()] * 2))
        assert info["gait"]["period_s"].tolist() == [0.644, 0.644]
    finally:
        envs.close()


def test_the_balance_gains_are_options_only_with_the_balance_on():
    off = gym.make("HunterSlope-v1")
    with pytest.raises(ValueError, match=r"gait\.balance_velocity_gain_s: a gain of the lateral"):
        off.reset(seed=0, options={"gait": {"balance_velocity_gain_s": 0.2}})
    _, info = off.reset(seed=0)
    assert set(info["gait"]) == {"period_s", "beta", "gamma"}  # the gains that act
    on = gym.make("HunterSlope-v1", lateral_balance=True)
    _, info = on.reset(seed=0, options={"gait": {"balance_velocity_gain_s": 0.2}})
    assert info["gait"]["balance_velocity_gain_s"] == 0.2
    assert on.unwrapped.sim.params.balance_velocity_gain_s == 0.2
    assert set(info["gait"]) == set(GAIT_OPTION_NAMES)
    with pytest.raises(ValueError, match=r"gait\.level_roll_gain_m_per_rad"):
        on.reset(seed=0, options={"gait": {"level_roll_gain_m_per_rad": 0.5}})
    off.close(), on.close()
