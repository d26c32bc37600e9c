"""CMA-ES as a run's strategy (``ga.strategy: cma``), beyond the paper: DEAP's ``cma.Strategy``
(Hansen and Ostermeier 2001) searching the gene box scaled to the unit cube.

One generation::

    x_1 .. x_lambda = strategy.generate()      # lambda = ga.population, in the unit cube's frame
    genes_i = low + clip(x_i, 0, 1) (high - low)
    evaluate genes_i; x_i gets genes_i's fitness
    strategy.update(x_1 .. x_lambda)           # centroid, step size, covariance, paths

The first generation samples around the cube's centre with step size ``ga.cma_sigma`` (in units
of each gene's range, so a gene's scale does not matter). A sample outside the cube is evaluated
at its nearest point in the box and keeps its own coordinates for the update (the box's bounds
are the genes' only constraint; a clipped sample scores as the box's edge). Elitism, crossover,
mutation and tournaments are the GA's and do not apply; the hall of fame, the logbook, reuse of
known genomes and every output are as for the GA.

The strategy's state is plain data (:func:`initial_state`; a checkpoint holds it, see
:mod:`evolve.ga.checkpoint_format`), rebuilt into a DEAP strategy at every generation, so a
resumed run continues bit for bit: the centroid, ``sigma``, the covariance ``C``, its
eigenvectors ``B`` and root eigenvalues ``diagD``, its condition ``cond``, the evolution paths
``pc`` and ``ps``, ``update_count``, and ``numpy_random``, the state of the numpy generator
``generate`` draws from. DEAP draws from numpy's global generator; :func:`generate` swaps the
run's own state in and out around the draw, so nothing else in the process moves the run's
stream or is moved by it. The stream is seeded from the run's seed ("cma",
:func:`evolve.config.genome.derive_seed`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from deap import cma, creator

from evolve.config.genome import GeneSpace, derive_seed

#: the name of the strategy in ``ga.strategy`` and in a checkpoint
NAME = "cma"
#: the state's array fields (vectors and matrices of float64), as DEAP's Strategy names them
VECTORS = ("centroid", "pc", "ps", "diagD")
MATRICES = ("C", "B")
#: the largest step size and centroid coordinate a state may hold (the first generation starts
#: at sigma <= 1 around 0.5; larger ones are a forged or broken state)
SIGMA_CEILING = CENTROID_BOUND = 1e6
#: the largest condition number of C a state may have (pycma's default limit, "conditioncov",
#: is 1e14): past it the eigendecomposition is float64's rounding
COND_CEILING = 1e14
#: the memory order of B as DEAP's update makes it (eigh's eigenvectors, columns sorted):
#: column-major under numpy 2
_B_ORDER = "F" if np.linalg.eigh(np.eye(2))[1][:, [1, 0]].flags.f_contiguous else "C"


def _numpy_state(legacy: tuple) -> dict:
    """A state of numpy's legacy generator (``np.random.get_state()``) as plain data."""
    name, key, pos, has_gauss, cached = legacy
    return {
        "bit_generator": name,
        "key": [int(k) for k in key],
        "pos": int(pos),
        "has_gauss": int(has_gauss),
        "cached_gaussian": float(cached),
    }


def _legacy(data: dict) -> tuple:
    """:func:`_numpy_state`'s data as the tuple ``np.random.set_state`` takes."""
    keys = ("bit_generator", "key", "pos", "has_gauss", "cached_gaussian")
    name, key, *rest = (data[k] for k in keys)
    return (name, np.array(key, dtype=np.uint32), *rest)


def numpy_generator(data: dict) -> np.random.RandomState:
    """The numpy generator a state's ``numpy_random`` describes; ValueError (or TypeError) if it
    is not one."""
    rng = np.random.RandomState()
    rng.set_state(_legacy(data))
    return rng


def _strategy(state: dict, population: int) -> cma.Strategy:
    """DEAP's strategy in ``state`` (its constants, which depend on the dimension and lambda
    only, computed by DEAP)."""
    strategy = cma.Strategy(centroid=state["centroid"], sigma=state["sigma"], lambda_=population)
    for name in (*VECTORS, *MATRICES):
        setattr(strategy, name, np.array(state[name], dtype=np.float64))
    # B in the memory order DEAP's own update leaves it: the products with it then sum in the
    # order they do in an uninterrupted DEAP strategy, to the last bit
    strategy.B = np.asarray(strategy.B, order=_B_ORDER)
    strategy.cond = float(state["cond"])
    strategy.update_count = int(state["update_count"])
    strategy.BD = strategy.B * strategy.diagD  # as DEAP derives it after an update
    return strategy


def _data(strategy: cma.Strategy, numpy_random: dict) -> dict:
    return {
        "name": NAME,
        **{name: getattr(strategy, name).tolist() for name in (*VECTORS, *MATRICES)},
        "sigma": float(strategy.sigma),
        "cond": float(strategy.cond),
        "update_count": int(strategy.update_count),
        "numpy_random": numpy_random,
    }


def initial_state(space: GeneSpace, population: int, sigma: float, seed: int) -> dict:
    """The state before generation 1: the unit cube's centre, step size ``sigma``, identity
    covariance, the numpy stream seeded from the run's ``seed``."""
    strategy = cma.Strategy(centroid=[0.5] * len(space.names), sigma=sigma, lambda_=population)
    return _data(strategy, _numpy_state(np.random.RandomState(derive_seed(seed, NAME)).get_state()))


def _genes(x: Sequence[float], low: np.ndarray, high: np.ndarray) -> list[float]:
    """A sample's genes: its point in the box, clipped twice: into the cube, and into the box
    after scaling, which can round one ulp past ``high`` (low 5.1, high 21.2 and x 1 give
    21.200000000000003, a genome the run's checks refuse)."""
    genes = low + np.clip(np.asarray(x, dtype=np.float64), 0.0, 1.0) * (high - low)
    return np.clip(genes, low, high).tolist()


def generate(state: dict, space: GeneSpace, population: int) -> tuple[dict, list, list]:
    """One generation's samples: (the state with its numpy stream past the draw, the samples'
    coordinates in the unit cube, unclipped, and the individuals to evaluate: ``creator.Gait``
    of their genes in the box). ``state`` is not changed, and numpy's global generator is left
    as it was."""
    strategy = _strategy(state, population)
    # DEAP's generate draws from numpy's legacy global generator: the run's stream is swapped in
    # for the draw and the caller's put back (hence the legacy calls)
    outside = np.random.get_state()  # noqa: NPY002
    np.random.set_state(_legacy(state["numpy_random"]))  # noqa: NPY002
    try:
        samples = [[float(v) for v in x] for x in strategy.generate(list)]
        after = np.random.get_state()  # noqa: NPY002
    finally:
        np.random.set_state(outside)  # noqa: NPY002
    low, high = np.array(space.low), np.array(space.high)
    drawn = {**state, "numpy_random": _numpy_state(after)}
    return drawn, samples, [creator.Gait(_genes(x, low, high)) for x in samples]


def update(drawn: dict, samples: list[list[float]], evaluated: Sequence) -> dict:
    """The state after a generation: DEAP's update of ``drawn`` (:func:`generate`'s state) from
    its ``samples`` with the fitness of the ``evaluated`` individuals made from them, in order.

    Where the update would leave no distribution to sample from (its numbers not finite, C not
    positive definite, or C's condition number past :data:`COND_CEILING`: the search has
    converged to float64's precision), ``drawn`` is returned as it is, its ``update_count``
    unchanged: the run goes on sampling the last distribution (DEAP would go on into NaN)."""
    strategy = _strategy(drawn, len(samples))
    scored = []
    for x, ind in zip(samples, evaluated, strict=True):
        point = creator.Gait(x)
        point.fitness.values = ind.fitness.values
        scored.append(point)
    with np.errstate(all="ignore"):
        try:
            strategy.update(scored)
        except (np.linalg.LinAlgError, ArithmeticError):
            return drawn
    data = _data(strategy, drawn["numpy_random"])
    return drawn if inconsistencies(data) else data


def inconsistencies(state: dict, tolerance: float = 1e-6) -> list[str]:
    """What is wrong with a state's numbers ([] if nothing): finite, bounded, ``diagD`` positive,
    ``B`` orthonormal, ``C = B diag(diagD^2) B^T`` and ``cond`` its condition number (within
    ``tolerance``, relative) and at most COND_CEILING, the step size in (0, SIGMA_CEILING], the
    centroid within CENTROID_BOUND of the cube, and a finite cached normal draw. The arrays
    must already have the genes' count (:mod:`evolve.ga.checkpoint_fit` checks that first)."""
    out = []
    arrays = {name: np.array(state[name], dtype=np.float64) for name in (*VECTORS, *MATRICES)}
    if not all(np.isfinite(a).all() for a in arrays.values()):
        return ["its vectors and matrices are not all finite"]
    sigma, cond = state["sigma"], state["cond"]
    if not (np.isfinite(sigma) and 0.0 < sigma <= SIGMA_CEILING):
        out.append(f"sigma {sigma!r} is not in (0, {SIGMA_CEILING:g}]")
    if np.abs(arrays["centroid"]).max() > CENTROID_BOUND:
        out.append(f"the centroid is more than {CENTROID_BOUND:g} from the unit cube")
    d, b, c = arrays["diagD"], arrays["B"], arrays["C"]
    if (d <= 0).any():
        return [*out, "diagD is not positive (the root eigenvalues of C)"]
    scale = float(d.max() ** 2)
    if np.abs(b.T @ b - np.eye(len(d))).max() > tolerance:
        out.append("B is not orthonormal (the eigenvectors of C)")
    elif np.abs(b @ np.diag(d**2) @ b.T - c).max() > tolerance * scale:
        out.append("C is not B diag(diagD^2) B^T")
    if not (np.isfinite(cond) and abs(cond - scale / d.min() ** 2) <= tolerance * abs(cond)):
        out.append(f"cond {cond!r} is not C's condition number")
    elif cond > COND_CEILING:
        out.append(f"cond {cond:g} is past {COND_CEILING:g}")
    cached = state["numpy_random"]["cached_gaussian"]
    if not np.isfinite(cached):
        out.append(f"numpy_random.cached_gaussian {cached!r} is not finite")
    return out
