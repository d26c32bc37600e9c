"""The env lookup: the action layout comes from the entry point's declared action contract
(``action_contract()``), read without building the env; an entry point that declares none, or a
malformed one, is a config error at env.id that says what to add."""

from __future__ import annotations

from typing import NamedTuple

import evolve_fake_env as fake
import gymnasium as gym
import pytest
from evolve_testutil import fake_config, requires_real_env

from evolve.config.envs import EnvLookupError, env_info
from evolve.config.errors import ConfigError
from evolve.config.load import validate_config


class _Contract(NamedTuple):
    names: tuple
    low: tuple
    high: tuple


class NoContractEnv(fake.FakeHunterEnv):
    """The fake env without a declared contract (what evolve read before: module constants)."""

    action_contract = None


class LopsidedEnv(fake.FakeHunterEnv):
    @classmethod
    def action_contract(cls):
        return _Contract(fake.ACTION_NAMES, (0.0,) * 6, (1.0,) * 5)


class BrokenEnv(fake.FakeHunterEnv):
    @classmethod
    def action_contract(cls):
        return {"names": fake.ACTION_NAMES}  # no attributes


for _id, _cls in (
    ("NoContract-v0", NoContractEnv),
    ("Lopsided-v0", LopsidedEnv),
    ("BrokenContract-v0", BrokenEnv),
):
    if _id not in gym.registry:
        gym.register(_id, entry_point=_cls, max_episode_steps=2)


def test_env_info_reads_the_action_contract_without_building():
    before = fake.FakeHunterEnv.instances
    info = env_info(fake.QUALIFIED_ID)
    assert fake.FakeHunterEnv.instances == before
    assert info.action_names == fake.ACTION_NAMES
    assert info.low == (0.065, 0.030, 0.440, 0.110, 5.0, 1500.0)
    assert info.high == (0.085, 0.080, 0.450, 0.140, 40.0, 4500.0)
    assert "noise" in info.kwarg_names and info.max_episode_steps == 2


@pytest.mark.parametrize(
    ("env_id", "words"),
    [
        (
            "NoContract-v0",
            [
                "declares no action contract",
                "classmethod action_contract()",
                ".names, .low and .high",
            ],
        ),
        ("Lopsided-v0", ["has 6 names, 6 lower and 5 upper bounds"]),
        (
            "BrokenContract-v0",
            ["must return an object with .names, .low and .high", "AttributeError"],
        ),
    ],
)
def test_an_entry_point_without_a_usable_contract_is_a_clear_error(env_id, words):
    with pytest.raises(EnvLookupError) as info:
        env_info(env_id)
    for word in words:
        assert word in str(info.value), str(info.value)
    with pytest.raises(ConfigError) as bad:
        validate_config(fake_config(env={"id": env_id}))
    issues = {i.path: i.message for i in bad.value.issues}
    assert set(issues) == {"env.id"} and words[0] in issues["env.id"]


@requires_real_env
def test_the_real_env_declares_its_contract():
    from hunter_env.env import HunterEnv
    from hunter_env.names import ACTION_HIGH, ACTION_LOW, ACTION_NAMES

    for env_id in ("HunterSlope-v1", "HunterFlat-v1", "HunterCourse-v1"):
        info = env_info(env_id)
        assert (info.action_names, info.low, info.high) == tuple(HunterEnv.action_contract())
        assert info.action_names == ACTION_NAMES
        assert info.low == tuple(ACTION_LOW) and info.high == tuple(ACTION_HIGH)
