"""Every file under examples/ imports without side effects (nothing printed, no plotting backend
chosen), parses its default command line, and builds well-formed inputs for the library calls
it makes: the examples are not run here (a profile, pictures, half an hour of training), so
this is what catches an example that a change of the library broke."""

from __future__ import annotations

import importlib.util
import inspect
from pathlib import Path

import gymnasium as gym
import matplotlib
import numpy as np
import pytest

from evolve.commands.evaluate import HeldOutRequest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
#: each example's default command line: its required arguments only
ARGV = {
    "doc_pictures.py": [],
    "physics_profile.py": [],
    "ppo_slope.py": ["--best", "runs/robust/best.json"],
}


def load(name: str):
    """The example's module, imported by path (examples/ is not a package)."""
    spec = importlib.util.spec_from_file_location(f"example_{Path(name).stem}", EXAMPLES / name)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_example_is_checked_here():
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == sorted(ARGV)


@pytest.mark.parametrize("name", sorted(ARGV))
def test_an_example_imports_quietly_and_parses_its_default_command_line(name, capsys):
    backend = matplotlib.get_backend()
    module = load(name)
    assert capsys.readouterr() == ("", "")  # the work waits for main()
    assert matplotlib.get_backend() == backend
    assert list(inspect.signature(module.main).parameters) == ["argv"]
    args = module.parser().parse_args(ARGV[name])
    assert vars(args)  # every option has its default
    with pytest.raises(SystemExit):
        module.parser().parse_args([*ARGV[name], "--no-such-option"])


def test_ppo_slope_judges_with_a_valid_request_on_the_env_it_trains_on():
    ppo = load("ppo_slope.py")
    args = ppo.parser().parse_args(ARGV["ppo_slope.py"])
    assert ppo.held_out_request(args) == HeldOutRequest(
        courses=("slope1", "slope2"), episodes_per_course=30, seed=0, workers=2, backend="process"
    )
    args = ppo.parser().parse_args([*ARGV["ppo_slope.py"], "--episodes", "0"])
    with pytest.raises(ValueError, match="episodes_per_course: Input should be greater"):
        ppo.held_out_request(args)
    # the policy is judged on an env of the observation and action it was trained with
    train, judged = ppo.train_env(), gym.make(ppo.ENV_ID, **ppo.POLICY_ENV)
    assert train.observation_space == judged.observation_space
    assert train.action_space == judged.action_space
    obs, _ = train.reset(seed=0)
    assert train.observation_space.contains(obs)
    _, reward, *_ = train.step(np.zeros(train.action_space.shape, np.float32))  # the default gait
    assert np.isfinite(reward)
    train.close()
    judged.close()


def test_physics_profile_profiles_a_few_steps_of_each_anchor_model():
    profile = load("physics_profile.py")
    assert profile.parser().parse_args([]).steps == 10000
    name, model, data, ctrls = profile.ant(50)
    assert ctrls.shape == (50, model.nu)
    low, high = model.actuator_ctrlrange.T
    assert np.all((0.3 * low <= ctrls) & (ctrls <= 0.3 * high))
    row = profile.profile(name, model, data, ctrls)
    assert row["model"] == name and row["us_per_step"] > 0
    # shares of MuJoCo's step timer: each in [0, 100], "rest" what position and solver leave
    shares = {k: v for k, v in row.items() if k.endswith("%")}
    assert all(0.0 <= v <= 100.0 for v in shares.values()), shares
    parts = shares["kinematics+inertia %"] + shares["collision %"] + shares["constraints made %"]
    assert parts + shares["solver %"] + shares["rest %"] <= 100.0 + 1e-9


def test_doc_pictures_scenes_and_pushes_are_envs_the_registry_builds():
    pictures = load("doc_pictures.py")
    assert pictures.parser().parse_args([]).out == "docs"
    for course, *_ in pictures.SCENES.values():
        env = gym.make("HunterFlat-v1", course=course)
        env.reset(seed=0)
        env.close()
    push = {"impulse_n_s": max(pictures.IMPULSES), "direction_deg": 90.0, "time_s": 4.0}
    env = gym.make("HunterFlat-v1", pushes=[push])
    env.reset(seed=0)
    env.close()
