"""A policy judged like a gait: a callable observation -> action that ``evolve evaluate`` runs on
the same held-out scenarios as a best.json's gait (``evaluate_gaits(..., policies=...)``,
``evolve evaluate RUN --policy model.zip``).

A :class:`Policy` is what an episode needs: the callable (picklable: it goes to the worker
processes) and the env arguments it was made for (e.g. ``observation_mode="cycle"``,
``action_mode="normalized"``), set on top of each held-out scenario's. The episode is
:func:`evolve.evaluation.fitness.run_episode` with the policy in place of a constant action, and
its fitness the same ``info["S_t"]`` (the env's score does not depend on its reward mode).

:class:`SB3Policy` loads a Stable-Baselines3 ``.zip`` (the optional ``[rl]`` extra) once per
process and acts deterministically. Such a file is code: its ``data`` entry holds pickles
(the policy class, the learning-rate schedule, ...) that run as the file is loaded, so a caller
loads one only from a source it trusts (``evolve evaluate`` asks for ``--trust-policy``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from evolve.evaluation.scenarios import Scenario

#: SB3 models loaded in this process: (path, modification time) -> model
_LOADED: dict[tuple[str, float], Any] = {}


@dataclass(frozen=True)
class Policy:
    """A policy for the held-out test: ``act`` maps an observation to an action; ``env_kwargs``
    are set on each scenario's env; ``source`` says where it came from (reports)."""

    act: Callable[[np.ndarray], Any]
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    source: str = ""

    def scenario(self, scenario: Scenario) -> Scenario:
        """``scenario`` with this policy's env arguments on top of its own."""
        return replace(scenario, env_kwargs={**scenario.env_kwargs, **self.env_kwargs})

    def record(self) -> dict[str, Any]:
        """What evaluate.json lists of the policy."""
        return {"source": self.source, "env_kwargs": dict(self.env_kwargs)}


class Hold:
    """The policy that holds one action whatever it observes (a gait as a policy)."""

    def __init__(self, action: Any) -> None:
        self.action = np.asarray(action)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return self.action


def sb3_algorithm(stable_baselines3: Any, name: str) -> type:
    """The Stable-Baselines3 algorithm class called ``name`` (PPO, SAC, ...); ValueError naming
    the ones there are for any other name."""
    from stable_baselines3.common.base_class import BaseAlgorithm

    known = sorted(
        n
        for n, value in vars(stable_baselines3).items()
        if isinstance(value, type) and issubclass(value, BaseAlgorithm)
    )
    if name not in known:
        raise ValueError(
            f"{name!r} is not an algorithm of stable-baselines3; its algorithms: {', '.join(known)}"
        )
    return getattr(stable_baselines3, name)


class SB3Policy:
    """A Stable-Baselines3 model file as a policy: ``predict(obs, deterministic=True)`` of the
    model ``algorithm`` (an SB3 class name, "PPO" by default) saved. Pickles by its path and
    algorithm; the model is loaded at the first call in each process (one torch thread)."""

    def __init__(self, path: str | Path, algorithm: str = "PPO") -> None:
        self.path = str(Path(path).resolve())
        self.algorithm = algorithm
        if not Path(self.path).is_file():
            what = "is not a regular file" if Path(self.path).exists() else "does not exist"
            raise FileNotFoundError(f"policy file {self.path} {what}")

    def _model(self) -> Any:
        key = (self.path, Path(self.path).stat().st_mtime)
        if key not in _LOADED:
            try:
                import stable_baselines3
                import torch
            except ImportError as exc:  # the optional [rl] extra
                raise ImportError(
                    f"loading {self.path} needs stable-baselines3: pip install -e '.[rl]'"
                ) from exc
            torch.set_num_threads(1)
            _LOADED[key] = sb3_algorithm(stable_baselines3, self.algorithm).load(
                self.path, device="cpu"
            )
        return _LOADED[key]

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        action, _ = self._model().predict(obs, deterministic=True)
        return action
