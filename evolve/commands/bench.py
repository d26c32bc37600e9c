"""``evolve bench``: how fast the product is on this machine, measured side by side in one run.

    evolve bench [--json] [--seconds S] [--evals N] [--rounds R]

The raw, env and limit measurements alternate over ``--rounds`` rounds (default :data:`ROUNDS`),
and so do the 1- and
2-worker evaluations with the one- and two-process replays; every figure is the median of its
rounds and every ratio (:data:`RATIOS`) the median of its rounds' ratios, so a burst of load from
elsewhere on a shared machine hits both sides of each. ``spread`` gives each ratio's median, min,
max and number of samples. Figures vary between machines.

The figures, in the order of the table and the JSON (:data:`FIGURES`, their one home):
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import tempfile
import textwrap
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Annotated

import gymnasium as gym
import mujoco
import numpy as np
from pydantic import Field

from evolve.commands.tables import format_table
from evolve.config.bundled import directory as configs_directory
from evolve.config.load import load_config
from evolve.config.validation import Int, PositiveReal, argument_type
from evolve.evaluation.batch import evaluate_genes
from evolve.evaluation.fitness import EvalSpec
from evolve.evaluation.scenarios import DEFAULT_HELD_OUT_RANDOMIZE, make_scenarios, tuning_seeds
from evolve.ga.progress import Meter
from evolve.records.provenance import versions
from evolve.records.streams import output
from hunter_env.interface.actions import default_action
from hunter_env.tools import timing
from hunter_env.world.model import build_model

#: the bench's rounds (``--rounds``): each interleaves both sides of every ratio once
ROUNDS = 3
#: --rounds at most: each round is at least a dozen episodes and three worker pools' start-ups
MAX_ROUNDS = 100
#: the ratios of the bench, each the median of its rounds' interleaved samples (their spread in
#: the JSON's "spread")
RATIOS = (
    "ratio",
    "limit_ratio",
    "world_limit_ratio",
    "speedup",
    "parallel_limit",
    "parallel_efficiency",
)
#: below this two-process replay throughput over one process's, a second core was not free:
#: no parallel efficiency can be measured (``parallel_efficiency`` is null, with the reason)
MIN_PARALLEL_LIMIT = 1.5
YAW_EVALUATIONS = 30 * 16


@dataclass(frozen=True)
class Figure:
    """One figure of the bench: its JSON key, its row in the table (label and format) and what
    it measures (the module docstring lists them)."""

    key: str
    label: str
    #: a format spec for a number (``format(value, spec)``)
    spec: str
    meaning: str
    #: why the figure can be null (None: it is always measured)
    missing: str | None = None

    def cell(self, value: float | None) -> str:
        """The figure as the table shows it; "n/a (why)" for one the bench could not measure."""
        return f"n/a ({self.missing})" if value is None else format(value, self.spec)


FIGURES = (
    Figure(
        "raw_steps_per_s",
        "raw mj_step (steps/s)",
        ",.0f",
        "bare ``mujoco.mj_step`` on the HUNTER model on course slope1 at the default physics "
        "timestep, called from Python one step at a time, the actuators held at the home pose",
    ),
    Figure(
        "env_steps_per_s",
        "env physics steps (steps/s)",
        ",.0f",
        "physics steps per second through ``HunterSlope-v1`` with every control on at the "
        "default control rate, over whole episodes of the default gait",
    ),
    Figure("ratio", "ratio env / raw", ".3f", "env_steps_per_s / raw_steps_per_s"),
    Figure(
        "realtime_factor",
        "real-time factor (sim s / wall s)",
        ".1f",
        "simulated seconds per wall second in the env",
    ),
    Figure(
        "evals_per_s_1",
        "evaluations/s, 1 worker",
        ".3f",
        "full-episode fitness evaluations per second through the evolve evaluation path "
        "(:func:`evolve.evaluation.batch.evaluate_genes`: the GA's fitness) with 1 worker, on "
        "genomes drawn from configs/yaw.yaml's Table I bounds with a fixed seed, worker "
        "start-up excluded",
    ),
    Figure("evals_per_s_2", "evaluations/s, 2 workers", ".3f", "the same with 2 workers"),
    Figure("speedup", "speedup 2 vs 1 worker", ".2f", "evals_per_s_2 / evals_per_s_1"),
    Figure(
        "yaw_run_projected_s",
        "configs/yaw.yaml projected (s)",
        ".0f",
        "30 x 16 evaluations at ``evals_per_s_2`` plus the 2-worker start-up",
    ),
    Figure(
        "limit_steps_per_s",
        "limit: open-loop replay (steps/s)",
        ",.0f",
        "the physical limit of the env's workload: its default-gait episode replayed open "
        "loop, the recorded ``ctrl`` fed to ``mj_step`` from the same start state (the same "
        "contacts and solver work, :meth:`hunter_env.tools.timing.Workload.replay_s`)",
    ),
    Figure(
        "limit_ratio",
        "limit ratio env / replay",
        ".3f",
        "the env's physics steps per second on that episode over the limit's, the median over "
        "pairs of runs (the episode through the env, then its replay)",
    ),
    Figure(
        "parallel_limit",
        "parallel limit, replay in 2 vs 1 process",
        ".2f",
        "the replay's total throughput in two processes at once over one process's",
    ),
    Figure(
        "parallel_efficiency",
        "parallel efficiency speedup / limit",
        ".3f",
        "``speedup`` / parallel_limit of the rounds whose parallel_limit is at least "
        "``MIN_PARALLEL_LIMIT`` (1.5; below it a second core was not free, and a speedup cannot "
        "be judged against a limit near 1), or null when no round's is, with the reason in "
        "``parallel_efficiency_reason`` (null when measured)",
        missing="a core was busy",
    ),
    Figure(
        "scenarios_per_s_2",
        "randomized scenarios/s, 2 workers",
        ".3f",
        "randomized-scenario episodes per second with 2 workers (the robust tuner's unit of "
        "work): the same genomes, each on ``SCENARIOS`` scenarios of HunterSlope-v1 with the "
        "held-out randomization (:data:`evolve.evaluation.scenarios.DEFAULT_HELD_OUT_RANDOMIZE`)",
    ),
    Figure(
        "controller_us",
        "control step: controller (us)",
        ".1f",
        "the mean cost of the controller in one control step of that episode, called from "
        "Python (:meth:`hunter_env.tools.timing.Workload.split`: what a loop with a listener "
        "of its own pays)",
    ),
    Figure("readout_us", "control step: read-out (us)", ".1f", "the same of the read-out"),
    Figure("physics_us", "control step: physics (us)", ".1f", "the same of the physics"),
    Figure("task_us", "control step: task (us)", ".1f", "the same of the task"),
    Figure(
        "loop_us",
        "episode loop without physics (us/step)",
        ".2f",
        "the controller, read-out and task together as the env runs them, in the compiled "
        "episode loop with the physics taken out "
        "(:meth:`hunter_env.tools.timing.Workload.loop_us`)",
        missing="no compiled loop here",
    ),
    Figure(
        "world_limit_ratio",
        "world: limit ratio env / replay",
        ".3f",
        "``limit_ratio`` on the world's workload (:data:`WORLD`: a heightfield course and a "
        "push schedule; its replay applies the recorded pushes too)",
    ),
    Figure(
        "world_loop_us",
        "world: episode loop without physics (us/step)",
        ".2f",
        "``loop_us`` on the world's workload",
        missing="no compiled loop here",
    ),
    Figure(
        "compile_s",
        "JIT compile, empty cache (s)",
        ".2f",
        "the controller's JIT compilation in a fresh process with an empty cache "
        "(:func:`hunter_env.tools.timing.compile_seconds`)",
    ),
    Figure(
        "compile_warm_s",
        "JIT compile, from the cache (s)",
        ".2f",
        "its loading from the cache in another fresh process",
    ),
)
KEYS = tuple(f.key for f in FIGURES)
__doc__ += "\n".join(
    textwrap.fill(
        f"- ``{f.key}``: {f.meaning}{';' if f is not FIGURES[-1] else '.'}",
        96,
        subsequent_indent="  ",
    )
    for f in FIGURES
)

#: the env of the limit, the split and the scenarios
ENV_ID = "HunterSlope-v1"
#: the world's workload: 2.5 m of rough ground (a heightfield) and three pushes
WORLD = (
    "HunterFlat-v1",
    {
        "course": {
            "kind": "rough",
            "amplitude_m": 0.02,
            "wavelength_m": 0.5,
            "base": [[2.5, 0.0]],
            "seed": 0,
        },
        "pushes": [
            {"impulse_n_s": 8.0, "direction_deg": 90.0, "time_s": 2.0},
            {"impulse_n_s": 8.0, "direction_deg": -90.0, "time_s": 3.5},
            {"impulse_n_s": 8.0, "direction_deg": 0.0, "time_s": 5.0},
        ],
    },
)
#: randomized scenarios per genome for scenarios_per_s_2
SCENARIOS = 4
#: the config whose run the bench projects, as shipped with evolve (evolve/config/bundled.py)
YAW_CONFIG = "yaw.yaml"
#: --evals at most: each is a full episode (about a second of a core), run once a round on 1 and
#: on 2 workers, and the genomes are drawn as one array first
MAX_EVALS = 1000
#: --seconds at most: each of the rounds runs five measurements of seconds / rounds
MAX_SECONDS = 600.0


def raw_steps_per_s(seconds: float) -> float:
    """Bare mj_step on the slope1 model at the default timestep, actuators at the home pose."""
    model = build_model("slope1")
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(
        model, data, mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home")
    )
    step = mujoco.mj_step
    n, start = 0, time.perf_counter()
    while True:
        for _ in range(1000):
            step(model, data)
        n += 1000
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return n / elapsed


def env_rates(seconds: float) -> tuple[float, float]:
    """(physics steps per wall second, simulated seconds per wall second) through
    HunterSlope-v1, whole episodes of the default gait, every control on."""
    env = gym.make(f"hunter_env:{ENV_ID}")
    sim_dt = env.unwrapped.sim.model.opt.timestep
    action = default_action()
    sim_seconds, wall = 0.0, 0.0
    episode = 0
    while wall < seconds or episode == 0:
        env.reset(seed=episode)
        start = time.perf_counter()
        done = False
        while not done:
            _, _, terminated, truncated, _ = env.step(action)
            done = terminated or truncated
        wall += time.perf_counter() - start
        sim_seconds += env.unwrapped.sim.time
        episode += 1
    env.close()
    return sim_seconds / sim_dt / wall, sim_seconds / wall


def bench_genes(n: int, seed: int = 0) -> tuple[object, list[list[float]]]:
    """The yaw config's evaluation spec and n genomes drawn uniformly in its gene bounds."""
    config = load_config(configs_directory() / YAW_CONFIG)
    spec = EvalSpec.from_config(config)
    rng = np.random.default_rng(seed)
    lows = np.array([g.low for g in config.genes.values()])
    highs = np.array([g.high for g in config.genes.values()])
    return spec, rng.uniform(lows, highs, size=(n, len(lows))).tolist()


def evals_per_s(spec, genes: list[list[float]], workers: int) -> tuple[float, float]:
    """(evaluations per second, worker start-up seconds) through the GA's evaluation path."""
    batch = evaluate_genes(spec, genes, workers=workers)
    failed = [r for r in batch.results if not r.ok]
    if failed:
        raise RuntimeError(f"{len(failed)} bench evaluations failed: {failed[0].reason}")
    return len(genes) / batch.wall_s, batch.startup_s


def scenarios_per_s(spec, genes: list[list[float]], workers: int) -> float:
    """Randomized-scenario episodes per second: each genome on SCENARIOS scenarios of ENV_ID
    with the held-out randomization, through the GA's evaluation path."""
    scenarios = make_scenarios(
        ENV_ID, {}, None, DEFAULT_HELD_OUT_RANDOMIZE, [None], tuning_seeds(0, SCENARIOS)
    )
    spec = replace(spec, env_id=ENV_ID, env_kwargs={}, max_episode_steps=None, scenarios=scenarios)
    rate, _ = evals_per_s(spec, genes, workers)
    return rate * SCENARIOS


def limit_rates(workload: timing.Workload, seconds: float) -> tuple[float, list[float]]:
    """(open-loop replay physics steps per second, the env's over it per pair): pairs of the
    episode through the env and its replay, for at least ``seconds`` and three pairs."""
    replays, ratios = [], []
    start = time.perf_counter()
    while time.perf_counter() - start < seconds or len(ratios) < 3:
        closed = workload.closed_loop_s(check=not ratios)
        replay = workload.replay_s(check=not ratios)
        replays.append(replay)
        ratios.append(replay / closed)
    return workload.physics_steps / statistics.median(replays), ratios


def parallel_limit_once(recording: timing.Recording, seconds: float) -> float:
    """The open-loop replay in two processes at once: total throughput over one process's."""
    one = timing.replay_rate(recording, seconds)
    return sum(timing.parallel_replay_rates(recording, seconds, processes=2)) / one


def summary(samples: list[float]) -> dict[str, float | int]:
    """The median of one quantity's samples, and their spread."""
    return {
        "median": statistics.median(samples),
        "min": min(samples),
        "max": max(samples),
        "n": len(samples),
    }


def efficiency(speedups: list[float], limits: list[float]) -> tuple[list[float], str | None]:
    """The parallel efficiency (speedup / parallel limit) of each round whose limit shows two
    free cores (>= MIN_PARALLEL_LIMIT), or no samples and the reason when no round does."""
    kept = [s / lim for s, lim in zip(speedups, limits, strict=True) if lim >= MIN_PARALLEL_LIMIT]
    if kept:
        return kept, None
    return [], (
        f"not measurable: two replaying processes ran {statistics.median(limits):.2f} times one's "
        f"throughput (< {MIN_PARALLEL_LIMIT} in every round), so a second core was not free; "
        "the speedup of 2 workers cannot be judged against it"
    )


def compile_times() -> tuple[float, float]:
    """(cold, warm) seconds of the controller's compilation in fresh processes: an empty numba
    cache, then the one the first filled."""
    with tempfile.TemporaryDirectory(prefix="hunter-bench-numba-") as cache:
        return timing.compile_seconds(cache), timing.compile_seconds(cache)


def cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def measurements(rounds: int = ROUNDS) -> int:
    """The measurements of a bench, for its progress line: per round raw, env, limit, split and
    loop, the world's limit and loop, then 1 worker, 2 workers, parallel limit; then the
    compilations and the scenarios."""
    return 5 * rounds + 3 * rounds + 2


def run_bench(
    seconds: float = 6.0, evals: int = 16, meter: Meter | None = None, rounds: int = ROUNDS
) -> dict:
    """Every figure of the bench, measured in this process (workers for the evals); each ratio
    from ``rounds`` rounds that interleave its two sides. ``meter``: shown the measurements
    done (of :func:`measurements`)."""
    done = 0

    def measured() -> None:
        nonlocal done
        done += 1
        if meter is not None:
            meter.update(done)

    recording = timing.record_episode(ENV_ID, seed=0, action=default_action())
    workload = timing.Workload(recording)
    world_env, world_kwargs = WORLD
    world = timing.Workload(timing.record_episode(world_env, 0, default_action(), world_kwargs))
    samples: dict[str, list[float]] = {k: [] for k in KEYS}
    for _ in range(rounds):
        raw = raw_steps_per_s(seconds / rounds)
        measured()
        steps, factor = env_rates(seconds / rounds)
        measured()
        limit, ratios = limit_rates(workload, seconds / rounds)
        measured()
        samples["raw_steps_per_s"].append(raw)
        samples["env_steps_per_s"].append(steps)
        samples["ratio"].append(steps / raw)
        samples["realtime_factor"].append(factor)
        samples["limit_steps_per_s"].append(limit)
        samples["limit_ratio"].extend(ratios)
        for key, value in workload.split().items():
            samples[key].append(value)
        loop = workload.loop_us()  # None without MuJoCo's C library: the JSON says null
        samples["loop_us"] += [] if loop is None else [loop]
        measured()
        samples["world_limit_ratio"].extend(limit_rates(world, seconds / rounds)[1])
        loop = world.loop_us()
        samples["world_loop_us"] += [] if loop is None else [loop]
        measured()
    workload.close()
    world.close()
    spec, genes = bench_genes(evals)
    startups = []
    for _ in range(rounds):
        e1, _ = evals_per_s(spec, genes, workers=1)
        measured()
        e2, startup2 = evals_per_s(spec, genes, workers=2)
        measured()
        startups.append(startup2)
        samples["evals_per_s_1"].append(e1)
        samples["evals_per_s_2"].append(e2)
        samples["speedup"].append(e2 / e1)
        samples["parallel_limit"].append(parallel_limit_once(recording, seconds / rounds))
        measured()
    samples["parallel_efficiency"], why_not = efficiency(
        samples["speedup"], samples["parallel_limit"]
    )
    scenario_genes = genes[: max(2, evals // SCENARIOS)]
    cold, warm = compile_times()
    measured()
    values = {k: statistics.median(v) for k, v in samples.items() if v}
    for key in ("parallel_efficiency", "loop_us", "world_loop_us"):
        values[key] = values.get(key)  # None: not measurable here
    values["yaw_run_projected_s"] = YAW_EVALUATIONS / values["evals_per_s_2"] + statistics.median(
        startups
    )
    values["scenarios_per_s_2"] = scenarios_per_s(spec, scenario_genes, workers=2)
    measured()
    values["compile_s"], values["compile_warm_s"] = cold, warm
    return {
        **{k: values[k] for k in KEYS},
        "parallel_efficiency_reason": why_not,
        "spread": {k: summary(samples[k]) for k in RATIOS if samples[k]},
        "versions": versions(),
        "cpu": f"{cpu_name()} ({os.cpu_count()} logical CPUs)",
    }


def format_result(result: dict) -> str:
    rows = [(f.label, f.cell(result[f.key])) for f in FIGURES]
    lines = [format_table(None, rows, align="lr")]
    if result["parallel_efficiency_reason"]:
        lines.append(f"parallel efficiency {result['parallel_efficiency_reason']}")
    spreads = ", ".join(
        f"{k} {v['min']:.3f}-{v['max']:.3f} ({v['n']})" for k, v in result["spread"].items()
    )
    lines.append(f"spread (min-max of the samples, their number): {spreads}")
    lines.append(f"cpu: {result['cpu']}")
    return "\n".join(lines)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``evolve bench``."""
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument(
        "--seconds",
        type=argument_type(Annotated[PositiveReal, Field(le=MAX_SECONDS)]),
        default=6.0,
        help="wall seconds for each of the raw, env, replay and two-process replay "
        f"measurements, shared by the rounds (default 6, at most {MAX_SECONDS:g})",
    )
    parser.add_argument(
        "--evals",
        type=argument_type(Int(2, MAX_EVALS)),  # at least 2: two workers need work
        default=16,
        help="full episodes evaluated with 1 and with 2 workers (default 16, one "
        "generation of configs/yaw.yaml, at least 2, at most "
        f"{MAX_EVALS}); a quarter of them, 4 scenarios each, for the randomized scenarios",
    )
    parser.add_argument(
        "--rounds",
        type=argument_type(Int(1, MAX_ROUNDS)),
        default=ROUNDS,
        help=f"rounds that interleave both sides of each ratio, its samples (default {ROUNDS}, "
        f"at most {MAX_ROUNDS}); 1 gives each figure once, with no spread to judge it by",
    )


def main(args: argparse.Namespace) -> int:
    """Measure and print; 0 on success (bad arguments are refused by the parser)."""
    meter = Meter("bench", measurements(args.rounds), "measurements", every_s=5.0)
    result = run_bench(args.seconds, args.evals, meter, args.rounds)
    output(json.dumps(result) if args.json else format_result(result))
    return 0
