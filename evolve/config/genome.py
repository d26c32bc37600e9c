"""The genome: which action components and gait options are searched, within which bounds, and
what they make: the full action and the reset options.

A genome is a plain list of floats, one per gene, in the config's gene order. A gene or fixed
value names an action component (``stride_m``) or, written ``gait.<name>`` (``gait.period_s``), a
gait option of the env's reset (the env class's ``gait_option_contract()``: HunterEnv's Reset
options). The env's action is the action genes placed at their components' positions plus the
fixed components, in the env's ``ACTION_NAMES`` order (physical units); the gait options, if any
are named, go to every reset as ``options={"gait": {name: value}}``
(:meth:`GeneSpace.reset_options`).
"""

from __future__ import annotations

import random
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

#: the prefix of a gene or fixed value that names a gait option (``gait.period_s``)
GAIT_PREFIX = "gait."


def gait_option(name: str) -> str | None:
    """The gait option a gene name names (``"gait.period_s"`` -> ``"period_s"``), else None."""
    return name[len(GAIT_PREFIX) :] if name.startswith(GAIT_PREFIX) else None


@dataclass(frozen=True)
class GeneSpace:
    """Genes (name, low, high) and the fixed values, mapped onto an env's action vector and its
    reset's gait options."""

    names: tuple[str, ...]
    low: tuple[float, ...]
    high: tuple[float, ...]
    action_names: tuple[str, ...]
    fixed: tuple[tuple[str, float], ...]
    #: the env's gait options (its ``gait_option_contract()`` names; () for an env without)
    gait_names: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        every = list(self.names) + [n for n, _ in self.fixed]
        action = [n for n in every if gait_option(n) is None]
        gait = [gait_option(n) for n in every if gait_option(n) is not None]
        if len(set(action)) != len(action) or set(action) != set(self.action_names):
            raise ValueError(
                f"genes {self.names} and fixed {[n for n, _ in self.fixed]} must name each of the "
                f"action components {self.action_names} exactly once"
            )
        if len(set(gait)) != len(gait) or not set(gait) <= set(self.gait_names):
            raise ValueError(
                f"genes and fixed may name each of the gait options "
                f"{tuple(GAIT_PREFIX + n for n in self.gait_names)} at most once, got "
                f"{tuple(GAIT_PREFIX + n for n in gait)}"
            )
        if not all(lo < hi for lo, hi in zip(self.low, self.high, strict=True)):
            raise ValueError("every gene needs low < high")

    @classmethod
    def from_config(
        cls,
        genes: Mapping,
        fixed: Mapping[str, float],
        action_names: Sequence[str],
        gait_names: Sequence[str] = (),
    ) -> GeneSpace:
        """``genes``: name -> object with ``.low`` / ``.high`` (config.GeneBounds)."""
        return cls(
            names=tuple(genes),
            low=tuple(float(g.low) for g in genes.values()),
            high=tuple(float(g.high) for g in genes.values()),
            action_names=tuple(action_names),
            fixed=tuple((name, float(value)) for name, value in fixed.items()),
            gait_names=tuple(gait_names),
        )

    @property
    def size(self) -> int:
        return len(self.names)

    @property
    def has_gait(self) -> bool:
        """Whether a gene or fixed value names a gait option (the resets then get options)."""
        return any(gait_option(n) is not None for n in (*self.names, *dict(self.fixed)))

    def _values(self, genes: Sequence[float]) -> dict[str, float]:
        if len(genes) != self.size:
            raise ValueError(f"expected {self.size} genes {self.names}, got {len(genes)}")
        values = dict(self.fixed)
        values.update(zip(self.names, (float(g) for g in genes), strict=True))
        return values

    def action(self, genes: Sequence[float]) -> np.ndarray:
        """The full action vector (float64, the env's component order) for one genome."""
        values = self._values(genes)
        return np.array([values[name] for name in self.action_names], dtype=np.float64)

    def gait(self, genes: Sequence[float]) -> dict[str, float]:
        """The gait options of one genome, option name -> value in the env's order ({} if the
        space names none)."""
        values = self._values(genes)
        return {n: values[GAIT_PREFIX + n] for n in self.gait_names if GAIT_PREFIX + n in values}

    def reset_options(self, genes: Sequence[float]) -> dict[str, Any] | None:
        """The options of every reset of the genome's episodes: ``{"gait": self.gait(genes)}``,
        or None when the space names no gait option (the reset then is ``reset(seed=s)``)."""
        return {"gait": self.gait(genes)} if self.has_gait else None

    def gene_dict(self, genes: Sequence[float]) -> dict[str, float]:
        return {name: float(g) for name, g in zip(self.names, genes, strict=True)}

    def action_dict(self, genes: Sequence[float]) -> dict[str, float]:
        action = self.action(genes)
        return {name: float(v) for name, v in zip(self.action_names, action, strict=True)}


def random_genes(low: Sequence[float], high: Sequence[float]) -> list[float]:
    """A genome drawn uniformly within the bounds, from the ``random`` module's stream (the one
    DEAP's operators draw from, so that one seeded state drives the whole GA)."""
    return [random.uniform(lo, hi) for lo, hi in zip(low, high, strict=True)]


def derive_seed(seed: int, stream: str) -> int:
    """An independent 32-bit seed for a named random stream of a run.

    Every random stream of a run comes from the run's seed through this function, so one seed
    fixes the run and the streams do not overlap: "ga" (DEAP's operators), "evaluation" and
    "evaluation/1", "evaluation/2", ... (the reset seeds of the K scenarios), and, from
    ``evolve evaluate --seed``, "held-out" (:mod:`evolve.evaluation.scenarios`)."""
    key = zlib.crc32(stream.encode())
    return int(np.random.SeedSequence(seed, spawn_key=(key,)).generate_state(1, np.uint32)[0])
