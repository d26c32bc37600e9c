"""Pickling an env by its constructor arguments (``gymnasium.utils.EzPickle``): the copy is made
again from the arguments (the MuJoCo objects are rebuilt), the seed generator and the spec come
along."""

from __future__ import annotations

from typing import Any

from gymnasium.utils import EzPickle


class PicklesByArguments(EzPickle):
    """Pickling by arguments (``gymnasium.utils.EzPickle``): the copy is made again from the
    constructor's arguments (the MuJoCo objects are rebuilt), the seed generator and the spec
    come along. Call ``PicklesByArguments.__init__(self, **arguments)`` in ``__init__``."""

    def __getstate__(self) -> dict[str, Any]:
        return {
            **EzPickle.__getstate__(self),
            "spec": self.spec,
            "np_random": self._np_random,
            "np_random_seed": self._np_random_seed,
        }

    def __setstate__(self, state: dict[str, Any]) -> None:
        EzPickle.__setstate__(self, state)
        self.spec = state["spec"]
        self._np_random, self._np_random_seed = state["np_random"], state["np_random_seed"]
