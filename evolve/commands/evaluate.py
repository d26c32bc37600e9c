"""evolve evaluate RUN_DIR|best.json: the held-out test of a tuned gait.

The gait of best.json and, beside it on the same episodes, the controller's default gait and the
paper's Sec III.E gait (hunter_env.interface.actions) trot N randomized variants of each course
(default: 50 of slope1 and 50 of slope2). The variants are drawn by the env at reset from held-out
seeds, which no tuning scenario uses (evolve/evaluation/scenarios.py: tuning seeds lie in [0,
2**32), held-out ones in [2**32, 2**33)), with the run's evaluation.randomize, or, for a run without
one, slope jitter 5 deg, friction 0.5-0.9, trunk mass x0.9-1.1, reset noise 0.02.

Per course and gait: reached the end and fell (% of N), the mean over the episodes of the
measured maximum |pitch|, |roll|, |yaw| (deg), the slip (mean of min(0, the minimum cycle-average
forward velocity), m/s), S_t's mean and 5th percentile (an unstable or failed episode counts the
failure fitness). Writes evaluate.json (every episode), evaluate.md and evaluate.png into --out
(default RUN_DIR/evaluate/); --json prints evaluate.json's content. Runs on the run's backend
(or --backend), one task per episode, progress on stderr.

Each gait runs with its own reset options: best.json's with the gait options it was tuned with
(``gait.*`` genes or fixed values: its scenario records' ``gait``), the default and the paper's
gait with the env's (no options). evaluate.json lists them under ``gait_options``.

A policy (``--policy model.zip --trust-policy``: a Stable-Baselines3 model, the ``[rl]`` extra;
in Python any callable obs -> action, ``evaluate_gaits(best, request, policies=...)``,
evolve/evaluation/policy.py) runs beside them on the same scenarios, with ``--policy-env`` (a
JSON object) set on their env, and gets a row of the same table. A model file holds pickles,
which run code as it is loaded: without ``--trust-policy`` it is refused, not opened. Before
the episodes, each policy's env is built and the policy acts once on its first scenario's
observation, here: one that cannot be loaded or run is bad input (exit 2).
"""

from __future__ import annotations

import argparse
import json
import time
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from pydantic import Field

from evolve.commands.plots import plot_evaluate
from evolve.commands.tables import format_table
from evolve.config.envs import EnvLookupError, env_info, make_env, probe_env
from evolve.config.errors import EXIT_OK, ConfigError
from evolve.config.load import backend_fields, load_run_config
from evolve.config.schema import (
    RUN_CONFIG_FILE,
    Backend,
    Scheduler,
    Workers,
    scheduler_argument,
)
from evolve.config.validation import Int, argument_type, problem
from evolve.evaluation import backends, batch, fitness
from evolve.evaluation.policy import Policy, SB3Policy
from evolve.evaluation.scenarios import (
    DEFAULT_HELD_OUT_RANDOMIZE,
    HELD_OUT_SEEDS,
    OUTCOMES,
    Scenario,
    held_out_seeds,
    make_scenarios,
    outcome,
)
from evolve.evaluation.workers import env_key
from evolve.ga.best import read_best as read_best_file
from evolve.ga.outputs import BEST_FILE
from evolve.ga.progress import Meter
from evolve.records import streams
from evolve.records.atomicio import atomic_write, check_writable, jsonable, write_json
from evolve.records.safejson import TooDeep, parse_json
from evolve.records.streams import output
from hunter_env.interface.actions import default_action, paper_action
from hunter_env.names import ACTION_NAMES

DEFAULT_COURSES = ("slope1", "slope2")
DEFAULT_EPISODES = 50
#: the most variants per course --courses allows: each gait's episodes are held in memory (a
#: few kB each) and take about a second of a core each, so 10000 is hours of work on a cluster
MAX_EPISODES = 10_000
OUT_DIR = "evaluate"
JSON_FILE, MARKDOWN_FILE, FIGURE_FILE = "evaluate.json", "evaluate.md", "evaluate.png"
#: the score key of the table (Eq (4)'s total)
SCORE_KEY = "S_t"
#: the table's columns: (key in a summary, header, decimals)
COLUMNS = (
    ("reached_pct", "reached %", 1),
    ("fell_pct", "fell %", 1),
    ("max_pitch_deg", "|pitch| deg", 1),
    ("max_roll_deg", "|roll| deg", 1),
    ("max_yaw_deg", "|yaw| deg", 1),
    ("slip_m_s", "slip m/s", 3),
    ("S_t_mean", "S_t mean", 2),
    ("S_t_p5", "S_t p5", 2),
)
#: measured info key, and the score key read where an env does not report it
_MEASURED = (("max_pitch_deg", "P"), ("max_roll_deg", "R"), ("max_yaw_deg", "Y"))


#: one or more course names
_COURSE_NAMES = Annotated[
    tuple[Annotated[str, Field(strict=True, min_length=1)], ...], Field(min_length=1)
]
#: each field of a :class:`HeldOutRequest`: the type its command-line option parses to
_REQUEST_TYPES = {
    "courses": _COURSE_NAMES,
    "episodes_per_course": Int(1, MAX_EPISODES),
    "seed": Int(0),
    "workers": Workers | None,
    "backend": Backend | None,
    "scheduler": Scheduler,
    "max_episode_steps": Int(1) | None,
}


@dataclass(frozen=True)
class HeldOutRequest:
    """What a held-out test runs (:func:`evaluate_gaits`): ``evolve evaluate``'s options but
    the file, the policies and the outputs. Validated as it is made, with the command line's
    types: a :class:`~evolve.config.errors.ConfigError` lists every field that is wrong."""

    #: the courses to test on, each once (``--course``)
    courses: tuple[str, ...] = DEFAULT_COURSES
    #: randomized variants per course (``--courses``)
    episodes_per_course: int = DEFAULT_EPISODES
    #: the seed of the held-out variants (``--seed``): 0 gives the same variants to every run
    seed: int = 0
    #: worker processes (``--workers``); None: the run's config.yaml's, else 2
    workers: int | None = None
    #: "process" or "dask" (``--backend``); None: the run's, else "process"
    backend: str | None = None
    #: a Dask scheduler's address or "local" (``--scheduler``; implies dask)
    scheduler: str | None = None
    #: episode length in env steps (``--max-episode-steps``); None: the course's registered limit
    max_episode_steps: int | None = None

    def __post_init__(self) -> None:
        problems = [
            f"{name}: {message}"
            for name, kind in _REQUEST_TYPES.items()
            if (message := problem(kind, getattr(self, name))) is not None
        ]
        if not problems:
            object.__setattr__(self, "courses", tuple(self.courses))
            given = Counter(self.courses)  # each would run every episode again (and hold them)
            problems = [
                f"--course {c}: given {n} times; give each course once"
                for c, n in given.items()
                if n > 1
            ]
        if problems:
            raise ConfigError(problems, "evaluate")

    @classmethod
    def from_args(cls, args: argparse.Namespace) -> HeldOutRequest:
        """The request of ``evolve evaluate``'s command line (:func:`add_arguments`)."""
        return cls(
            courses=tuple(args.course or DEFAULT_COURSES),
            episodes_per_course=args.courses,
            seed=args.seed,
            workers=args.workers,
            backend=args.backend,
            scheduler=args.scheduler,
            max_episode_steps=args.max_episode_steps,
        )


@dataclass(frozen=True)
class HeldOutSpec:
    """What the workers need: the scenarios (to build their envs once) and how to score."""

    scenarios: tuple[Scenario, ...]
    fitness_key: str = SCORE_KEY
    failure_fitness: float = -1.0


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("path", help="a run directory or a best.json")
    p.add_argument(
        "--courses",
        type=argument_type(Int(1, MAX_EPISODES)),
        default=DEFAULT_EPISODES,
        metavar="N",
        help=f"randomized variants per course (default {DEFAULT_EPISODES}, at most {MAX_EPISODES})",
    )
    p.add_argument(
        "--seed",
        type=argument_type(Int(0)),
        default=0,
        metavar="S",
        help="seed of the held-out variants (default 0: the same variants for every run)",
    )
    p.add_argument(
        "--course",
        action="append",
        metavar="NAME",
        help=f"a course to test on (repeatable; default: {' '.join(DEFAULT_COURSES)})",
    )
    p.add_argument(
        "--workers",
        type=argument_type(Workers),
        metavar="W",
        help="worker processes (default: the run's)",
    )
    p.add_argument("--backend", choices=tuple(backends.BACKENDS), help="default: the run's")
    p.add_argument(
        "--scheduler",
        type=scheduler_argument,
        metavar="ADDRESS",
        help="a Dask scheduler (implies dask; 'local': a LocalCluster here)",
    )
    p.add_argument(
        "--max-episode-steps",
        type=argument_type(Int(1)),
        metavar="N",
        help="episode length in env steps (default: the course's registered limit)",
    )
    add_policy_arguments(p)
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.add_argument("--out", metavar="DIR", help=f"output directory (default: RUN_DIR/{OUT_DIR}/)")


def add_policy_arguments(p: argparse.ArgumentParser) -> None:
    """``--policy``, ``--trust-policy``, ``--policy-algorithm`` and ``--policy-env``
    (:func:`command_line_policies` reads them): evaluate's and the frontier's."""
    p.add_argument(
        "--policy",
        metavar="ZIP",
        help="also a Stable-Baselines3 model (needs the [rl] extra and --trust-policy), row "
        "'policy'",
    )
    p.add_argument(
        "--trust-policy",
        action="store_true",
        help="load --policy: a model file holds pickles that run code as it is loaded, so "
        "only for a file you made or trust",
    )
    p.add_argument(
        "--policy-algorithm", default="PPO", metavar="NAME", help="its SB3 class (default PPO)"
    )
    p.add_argument(
        "--policy-env",
        type=env_arguments,
        default={},
        metavar="JSON",
        help='env arguments for the policy, e.g. \'{"observation_mode": "cycle"}\'',
    )


# -- inputs ----------------------------------------------------------------------------------------
def env_arguments(text: str) -> dict[str, Any]:
    """argparse ``type=`` of ``--policy-env``: a JSON object of env arguments."""
    try:
        value = parse_json(text.encode())
    except (ValueError, TooDeep) as exc:  # JSONDecodeError, UnicodeDecodeError
        raise argparse.ArgumentTypeError(f"not JSON: {exc} (got {text!r})") from None
    if not isinstance(value, dict):
        raise argparse.ArgumentTypeError(
            'not a JSON object of env arguments, e.g. \'{"observation_mode": "cycle"}\' '
            f"(got {text!r})"
        )
    return value


def read_best(path: Path) -> dict:
    """best.json (of a run directory, or the file), or ConfigError naming the file and what is
    wrong with it (:func:`evolve.ga.best.read_best`)."""
    best, folder = read_best_file(path, "evaluate")
    file = folder / BEST_FILE if Path(path).is_dir() else Path(path)
    action = {str(k): float(v) for k, v in best["action"].items()}
    return {**best, "file": str(file), "env_id": best["env"]["id"], "action": action}


def randomization(best: Mapping[str, Any]) -> tuple[dict[str, Any], str]:
    """The run's ``evaluation.randomize`` (its keys set), or the default; and which it is."""
    randomize = ((best.get("evaluation") or {}).get("randomize")) or {}
    randomize = {k: v for k, v in randomize.items() if v is not None}
    return (randomize, "run") if randomize else (dict(DEFAULT_HELD_OUT_RANDOMIZE), "default")


def gaits(best: Mapping[str, Any], action_names: Sequence[str]) -> dict[str, list[float]]:
    """gait name -> full action in the env's order: best.json's, the default, the paper's (the
    two only for an env with HunterEnv's action components)."""
    missing = [n for n in action_names if n not in best["action"]]
    if missing:
        raise ConfigError([f"{best['file']}: its action lacks {', '.join(missing)}"], "evaluate")
    out = {"best": [best["action"][n] for n in action_names]}
    if set(action_names) == set(ACTION_NAMES):
        for name, action in (("default", default_action()), ("paper", paper_action())):
            values = dict(zip(ACTION_NAMES, action.tolist(), strict=True))
            out[name] = [values[n] for n in action_names]
    return out


def reset_options(best: Mapping[str, Any], names: Sequence[str]) -> dict[str, dict | None]:
    """gait name -> the options of its resets: best.json's gait options (if it was tuned with
    any, :func:`evolve.evaluation.fitness.recorded_gait`), None (the env's defaults) for the
    others."""
    gait = fitness.recorded_gait(best)
    return {n: ({"gait": gait} if n == "best" and gait is not None else None) for n in names}


def env_info_of(best: Mapping[str, Any]):
    """The registered env of a best.json (its action names, its step limit): a ConfigError
    naming the file if its env id is not registered."""
    try:
        return env_info(best["env_id"])
    except EnvLookupError as exc:
        raise ConfigError([f"{best['file']}: {exc}"], "evaluate") from None


def _run_settings(best: Mapping[str, Any], request: HeldOutRequest) -> tuple[str, int, dict]:
    """(backend, workers, options): the request's, else those of the run's config.yaml
    (validated: a run directory may come from anyone), else the defaults."""
    folder = Path(best["file"]).parent
    given = backend_fields(request.backend, request.scheduler)
    if (folder / RUN_CONFIG_FILE).is_file():
        run = load_run_config(folder, workers=request.workers, **given)
        backend, workers = run.backend, run.workers
        scheduler, start_method = run.scheduler, run.start_method
    else:  # a best.json alone
        backend, workers = given["backend"] or "process", request.workers or 2
        scheduler, start_method = given["scheduler"], None
    if backend == "dask":
        return backend, workers, {"scheduler": None if scheduler == "local" else scheduler}
    return backend, workers, {"start_method": start_method}


# -- results ---------------------------------------------------------------------------------------
def episode_row(gait: str, scenario: Scenario, result: fitness.EvalResult) -> dict[str, Any]:
    """One held-out episode as evaluate.json lists it."""
    score = result.score
    row: dict[str, Any] = {
        "gait": gait,
        "course": scenario.course,
        "reset_seed": scenario.reset_seed,
        "status": result.status,
        "outcome": outcome(result.status, score),
        SCORE_KEY: result.fitness,
        "steps": result.steps,
    }
    for key, fallback in _MEASURED:
        row[key] = score.get(key, score.get(fallback))
    low = score.get("min_velocity_m_s", score.get("V1"))
    row["slip_m_s"] = None if low is None else min(0.0, float(low))
    if result.reason:
        row["reason"] = result.reason
    row["score"] = score
    return row


def _mean(values: Sequence[Any]) -> float | None:
    values = [float(v) for v in values if v is not None]
    return float(np.mean(values)) if values else None


def summarize(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The table's numbers of one gait on one course, from its episodes' rows."""
    n = len(rows)
    outcomes = [r["outcome"] for r in rows]
    scores = np.array([r[SCORE_KEY] for r in rows], dtype=np.float64)
    out: dict[str, Any] = {
        "episodes": n,
        **{o: outcomes.count(o) for o in OUTCOMES},
    }
    out["reached_pct"] = 100.0 * out["reached_end"] / n
    out["fell_pct"] = 100.0 * out["fell"] / n
    for key, _ in _MEASURED:
        out[key] = _mean([r[key] for r in rows])
    out["slip_m_s"] = _mean([r["slip_m_s"] for r in rows])
    out["S_t_mean"] = float(np.mean(scores))
    out["S_t_p5"] = float(np.percentile(scores, 5))
    return out


def tables(summary: Mapping[str, Mapping[str, Mapping[str, Any]]], markdown: bool) -> str:
    """One table per course: a row per gait."""
    parts = []
    for course, by_gait in summary.items():
        n = next(iter(by_gait.values()))["episodes"]
        title = f"{course}: {n} held-out variants"
        parts.append(f"### {title}" if markdown else title)
        rows = [
            [gait] + ["-" if s[key] is None else f"{s[key]:.{d}f}" for key, _, d in COLUMNS]
            for gait, s in by_gait.items()
        ]
        header = ["gait"] + [h for _, h, _ in COLUMNS]
        parts += [format_table(header, rows, markdown=markdown, align="l" + "r" * len(COLUMNS))]
        parts.append("")
    return "\n".join(parts).rstrip() + "\n"


# -- the command -----------------------------------------------------------------------------------
def held_out(
    best: Mapping[str, Any],
    randomize: Mapping[str, Any],
    courses: Sequence[str],
    n: int,
    seed: int,
    steps: int | None,
) -> tuple[Scenario, ...]:
    """N variants of each course, the held-out seeds, the run's env, ``randomize`` (the DR
    arguments, :func:`randomization`)."""
    kwargs = {k: v for k, v in (best["env"].get("kwargs") or {}).items() if k != "course"}
    seeds = held_out_seeds(seed, n)
    return tuple(
        sc
        for course in courses
        for sc in make_scenarios(best["env_id"], kwargs, steps, randomize, [course], seeds)
    )


def _probe(scenarios: Sequence[Scenario]) -> None:
    """Build each distinct env once: a bad course or randomization is bad input (exit 2)."""
    seen, problems = set(), []
    for sc in scenarios:
        key = env_key(sc)  # the course is one of the kwargs
        if key not in seen:
            seen.add(key)
            error = probe_env(sc.env_id, sc.env_kwargs, sc.max_episode_steps)
            if error:
                problems.append(f"course {sc.course}: gym.make({sc.env_id!r}, ...) failed: {error}")
    if problems:
        raise ConfigError(problems, "evaluate")


def _try_policies(policies: Mapping[str, Policy], scenario: Scenario) -> None:
    """Each policy's env on ``scenario`` (with its env arguments) and its first action there,
    in this process: a policy whose env arguments the env refuses, or that cannot be loaded (a
    missing package, an unknown algorithm) or run (an observation or action of another shape),
    is bad input, found before the episodes (exit 2)."""
    problems = []
    for name, policy in policies.items():
        sc = policy.scenario(scenario)
        where = f"policy {name!r} ({policy.source or type(policy.act).__name__})"
        try:
            env = make_env(sc.env_id, sc.env_kwargs, sc.max_episode_steps)
        except Exception as exc:  # noqa: BLE001 - the env's own words for what it refuses
            problems.append(
                f"{where}: gym.make({sc.env_id!r}, ...) with its env arguments "
                f"{json.dumps(dict(policy.env_kwargs))} failed: {type(exc).__name__}: {exc}"
            )
            continue
        try:
            obs, _ = env.reset(seed=sc.reset_seed)
            action = np.shape(policy.act(obs))
        except Exception as exc:  # noqa: BLE001 - whatever loading or running it raises
            problems.append(f"{where}: cannot be run: {type(exc).__name__}: {exc}")
            continue
        finally:
            env.close()
        if action != env.action_space.shape:
            problems.append(
                f"{where}: its action has shape {action}, {sc.env_id}'s action space "
                f"{env.action_space.shape}"
            )
    if problems:
        raise ConfigError(problems, "evaluate")


def run_episodes(
    backend: backends.Backend, spec: HeldOutSpec, items: list, progress=None
) -> list[fitness.EvalResult]:
    """The items' episodes on ``backend`` (:func:`evolve.evaluation.batch.run_episodes`), their
    progress to ``progress`` (a :class:`~evolve.ga.progress.Meter` sink) as they complete."""
    meter = Meter("evaluate", len(items), "episodes", sink=progress)
    return batch.run_episodes(backend, spec, items, meter.update if progress else None)


def evaluate_gaits(
    best: Mapping[str, Any],
    request: HeldOutRequest | None = None,
    progress=None,
    only: Sequence[str] | None = None,
    policies: Mapping[str, Policy] | None = None,
) -> dict:
    """Everything evaluate.json holds, of the held-out test ``request`` asks for (None: the
    defaults, :class:`HeldOutRequest`); ``only``: just these of :func:`gaits`' gaits (default:
    all three); ``policies``: name -> policy, each run on the same scenarios (a row each)."""
    request = HeldOutRequest() if request is None else request
    info = env_info_of(best)
    courses = list(request.courses)
    randomize, source = randomization(best)
    scenarios = held_out(
        best,
        randomize,
        courses,
        request.episodes_per_course,
        request.seed,
        request.max_episode_steps,
    )
    tuning = sorted({int(r["reset_seed"]) for r in best.get("scenarios") or []})
    if best.get("reset_seed") is not None:
        tuning = sorted(set(tuning) | {int(best["reset_seed"])})
    assert not set(tuning) & {sc.reset_seed for sc in scenarios}  # by construction
    policies = dict(policies or {})
    _probe(scenarios)
    _try_policies(policies, scenarios[0])
    actions = gaits(best, info.action_names)
    if only is not None:
        actions = {g: a for g, a in actions.items() if g in only}
    spec = HeldOutSpec(scenarios, SCORE_KEY, float(best.get("failure_fitness", -1.0)))
    options = reset_options(best, actions)
    items = [(action, sc, options[g]) for g, action in actions.items() for sc in scenarios]
    labels = [(gait, sc) for gait in actions for sc in scenarios]
    items += [(p.act, p.scenario(sc), None) for p in policies.values() for sc in scenarios]
    labels += [(name, sc) for name in policies for sc in scenarios]
    name, workers, settings = _run_settings(best, request)
    start = time.perf_counter()
    with backends.make_backend(name, spec, workers, **settings) as engine:
        where = engine.description
        results = run_episodes(engine, spec, items, progress)
    wall = time.perf_counter() - start
    rows = [episode_row(g, sc, r) for (g, sc), r in zip(labels, results, strict=True)]
    summary = {
        course: {
            gait: summarize([r for r in rows if r["course"] == course and r["gait"] == gait])
            for gait in [*actions, *policies]
        }
        for course in courses
    }
    return {
        "source": best["file"],
        "run": best.get("run"),
        "env": {"id": best["env_id"], "kwargs": best["env"].get("kwargs") or {}},
        "courses": courses,
        "episodes_per_course": request.episodes_per_course,
        "seed": request.seed,
        "held_out_seed_range": list(HELD_OUT_SEEDS),
        "tuning_seeds": tuning,
        "randomize": randomize,
        "randomize_from": source,
        "gaits": {g: dict(zip(info.action_names, a, strict=True)) for g, a in actions.items()},
        "gait_options": {g: (o or {}).get("gait") for g, o in options.items()},
        "policies": {name: p.record() for name, p in policies.items()},
        "summary": summary,
        "backend": where,
        "wall_s": wall,
        "episodes": rows,
    }


def command_line_policies(args: argparse.Namespace) -> dict[str, Policy]:
    """The ``--policy`` of the command line, as :func:`evaluate_gaits` takes it: refused unless
    ``--trust-policy`` says to load it (:mod:`evolve.evaluation.policy`: the file is code)."""
    if not getattr(args, "policy", None):
        return {}
    try:
        act = SB3Policy(args.policy, args.policy_algorithm)
    except FileNotFoundError as exc:
        raise ConfigError([str(exc)], "evaluate") from None
    if not args.trust_policy:
        raise ConfigError(
            [
                f"--policy {args.policy}: a Stable-Baselines3 model file holds pickles, which "
                "run code as the file is loaded; evolve loads one only when told to: add "
                "--trust-policy if you made the file or trust where it came from"
            ],
            "evaluate",
        )
    return {"policy": Policy(act, args.policy_env, args.policy)}


def main(args: argparse.Namespace) -> int:
    request = HeldOutRequest.from_args(args)
    policies = command_line_policies(args)
    best = read_best(Path(args.path))
    out_dir = Path(args.out) if args.out else Path(best["file"]).parent / OUT_DIR
    check_writable(out_dir)  # before the episodes: a read-only or full --out fails now
    result = evaluate_gaits(best, request, progress=streams.problem, policies=policies)
    write_json(out_dir / JSON_FILE, result)
    text = tables(result["summary"], markdown=False)
    source = "the run's" if result["randomize_from"] == "run" else "the default"
    about = (
        f"held-out test of {result['source']}: {result['episodes_per_course']} variants per "
        f"course, seed {result['seed']}, {source} randomization "
        f"{json.dumps(result['randomize'])}; {len(result['episodes'])} episodes in "
        f"{result['wall_s']:.1f} s on {result['backend']}"
    )
    atomic_write(out_dir / MARKDOWN_FILE, f"{about}\n\n{tables(result['summary'], True)}")
    plot_evaluate(result["summary"], result["episodes"], out_dir / FIGURE_FILE)
    if args.json:
        output(json.dumps(jsonable(result), indent=2, allow_nan=False))  # evaluate.json's text
    else:
        output(f"{about}\n\n{text}")
        for name in (JSON_FILE, MARKDOWN_FILE, FIGURE_FILE):
            output(f"wrote {out_dir / name}")
    return EXIT_OK
