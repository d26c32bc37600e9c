"""evolve frontier [GAIT ...] --out DIR: where each gait stops working, family by family.

Every gait climbs the ladder of every family (evolve/evaluation/frontier.py: steeper slopes up
and down, lower friction, more payload, a higher step, cross-slopes on flat ground and on slope
1, harder lateral pushes, rougher ground, and one combined course), N held-out episodes per
level, the same reset seeds for every gait and level, until two consecutive levels go below
50 %; its frontier in a family is the hardest level it passes at >= 90 %, each rate with its
Wilson 95 % interval. A GAIT is a run directory, a best.json (its gait with the gait options it
was tuned with, on its env's switches), ``default`` (the controller's default gait) or ``paper``
(the paper's Sec III.E gait), a word optionally with ``+balance`` (the lateral balance on,
beyond the paper: ``default+balance``) and ``@T``, a gait period in s (``paper@1.0``: the
paper's own period); ``--policy`` adds a Stable-Baselines3 model as ``evolve evaluate``
takes it. Writes into --out: frontier.json (every rate and interval), frontier.md (the
frontier per gait and family, and the ladders), one frontier_<family>.png per family.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from evolve.commands import evaluate
from evolve.commands.plots import plot_ladder
from evolve.commands.tables import format_table
from evolve.config import bundled
from evolve.config.errors import EXIT_OK, ConfigError
from evolve.config.load import backend_fields
from evolve.config.schema import Backend, Scheduler, Workers, scheduler_argument
from evolve.config.validation import Int, argument_type, problem
from evolve.evaluation import backends, batch
from evolve.evaluation import frontier as fr
from evolve.evaluation.policy import Policy
from evolve.evaluation.scenarios import Scenario, outcome
from evolve.ga.progress import Meter
from evolve.records import streams
from evolve.records.atomicio import atomic_write, check_writable, jsonable, write_json
from evolve.records.provenance import versions
from evolve.records.streams import output
from hunter_env.interface.actions import default_action, paper_action

JSON_FILE, MARKDOWN_FILE = "frontier.json", "frontier.md"
#: the most episodes per level --episodes allows
MAX_EPISODES = 1000
DEFAULT_EPISODES = 10
QUICK_EPISODES = 2
#: the words a GAIT may be, and their actions
WORD_GAITS = {"default": default_action, "paper": paper_action}
#: a best.json's env arguments the frontier sets itself (the family's course and randomization)
FAMILY_KEYS = (
    "course",
    "friction",
    "friction_range",
    "trunk_mass_scale_range",
    "slope_jitter_deg",
    "reset_noise_scale",
    "pushes",
    "random_pushes",
    "episode_steps",
    "max_episode_s",
)


@dataclass(frozen=True)
class Gait:
    """A gait the frontier judges: its action (a full action, or a policy's callable), its reset
    options, the env arguments it runs with (its run's switches, a policy's modes)."""

    name: str
    action: Any
    options: Mapping[str, Any] | None = None
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    env_id: str = fr.ENV_ID
    source: str = ""


@dataclass(frozen=True)
class FrontierRequest:
    """What a frontier run is: the families (names of :data:`evolve.evaluation.frontier.FAMILIES`,
    in that order), episodes per level, the seed of the held-out reset seeds, the quick ladders,
    and where the episodes run."""

    families: tuple[str, ...] = tuple(fr.FAMILIES)
    episodes: int = DEFAULT_EPISODES
    seed: int = 0
    quick: bool = False
    workers: int = 2
    backend: str = "process"
    scheduler: str | None = None

    def __post_init__(self) -> None:
        """Checked as it is made, with the command line's types (evaluate's HeldOutRequest
        does the same): a ConfigError lists every field that is wrong."""
        problems = [
            f"{name}: {message}"
            for name, kind in _REQUEST_TYPES.items()
            if (message := problem(kind, getattr(self, name))) is not None
        ]
        if not_families(self.families):
            problems.append(f"families {self.families!r}: {FAMILIES_ALLOWED}")
        if problems:
            raise ConfigError(problems, "frontier")


#: each numeric field of a :class:`FrontierRequest`: the type its command-line option parses to
_REQUEST_TYPES = {
    "episodes": Int(1, MAX_EPISODES),
    "seed": Int(0),
    "workers": Workers,
    "backend": Backend,
    "scheduler": Scheduler,
}
FAMILIES_ALLOWED = f"give distinct names from {', '.join(fr.FAMILIES)}"


def not_families(names: Sequence[str]) -> bool:
    """True unless ``names`` are one or more distinct family names."""
    return not names or len(set(names)) != len(names) or any(n not in fr.FAMILIES for n in names)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "gaits",
        nargs="*",
        metavar="GAIT",
        help="run directories, best.json files, 'default' or 'paper' (optionally +balance, the "
        "lateral balance on, and @T, a period in s); default: default paper",
    )
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument(
        "--families",
        metavar="A,B,...",
        help=f"families to run (default: all): {', '.join(fr.FAMILIES)}",
    )
    p.add_argument(
        "--episodes",
        type=argument_type(Int(1, MAX_EPISODES)),
        metavar="N",
        help=f"episodes per level (default {DEFAULT_EPISODES}; {QUICK_EPISODES} with --quick)",
    )
    p.add_argument(
        "--seed",
        type=argument_type(Int(0)),
        default=0,
        metavar="S",
        help="seed of the held-out reset seeds (default 0: the same episodes for every run)",
    )
    p.add_argument(
        "--quick", action="store_true", help="two levels per family, 2 episodes each (a check)"
    )
    p.add_argument("--workers", type=argument_type(Workers), metavar="W", help="default 2")
    p.add_argument("--backend", choices=tuple(backends.BACKENDS), help="default: process")
    p.add_argument(
        "--scheduler",
        type=scheduler_argument,
        metavar="ADDRESS",
        help="a Dask scheduler (implies dask; 'local': a LocalCluster here)",
    )
    evaluate.add_policy_arguments(p)
    p.add_argument("--json", action="store_true", help="print frontier.json's content")


# -- inputs ----------------------------------------------------------------------------------------
def family_names(text: str | None) -> tuple[str, ...]:
    """--families, checked: every name known, none twice."""
    if text is None:
        return tuple(fr.FAMILIES)
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    if not_families(names):
        raise ConfigError([f"--families {text!r}: {FAMILIES_ALLOWED}"], "frontier")
    return names


def word_gait(word: str) -> Gait | None:
    """``default`` or ``paper``, each optionally with ``+balance`` (hunter_env's lateral
    balance on: ``lateral_balance=True``, beyond the paper) and ``@T`` (a gait period in s);
    None for another word (a path)."""
    name, _, period = word.partition("@")
    base, plus, extra = name.partition("+")
    if base not in WORD_GAITS:
        return None
    if plus and extra != "balance":
        raise ConfigError(
            [f"gait {word!r}: after + only 'balance' (the lateral balance on)"], "frontier"
        )
    options = None
    if period:
        try:
            seconds = float(period)
        except ValueError:
            seconds = float("nan")
        if not 0.5 <= seconds <= 1.0:
            raise ConfigError([f"gait {word!r}: the period after @ is 0.5-1.0 s"], "frontier")
        options = {"gait": {"period_s": seconds}}
    kwargs = {"lateral_balance": True} if plus else {}
    return Gait(word, WORD_GAITS[base]().tolist(), options, kwargs, source=base)


def file_gait(path: str) -> Gait:
    """A run directory's or a best.json's gait (``evolve evaluate``'s ``best`` row); a bundled
    best by name (``hard_best``: configs/hard_best.json)."""
    try:
        best = evaluate.read_best(bundled.best_path(path))
        info = evaluate.env_info_of(best)
    except ConfigError as exc:  # the frontier's input, though evaluate's reader found it
        raise ConfigError(exc.issues, "frontier") from None
    action = evaluate.gaits(best, info.action_names)["best"]
    options = evaluate.reset_options(best, ["best"])["best"]
    kwargs = {k: v for k, v in (best["env"].get("kwargs") or {}).items() if k not in FAMILY_KEYS}
    folder = Path(best["file"]).parent
    name = folder.name if Path(best["file"]).name == "best.json" else Path(best["file"]).stem
    return Gait(name, action, options, kwargs, best["env_id"], best["file"])


def resolve_gaits(words: Sequence[str], policies: Mapping[str, Policy]) -> list[Gait]:
    """The GAIT words and the policies as gaits; distinct names (a repeated one gets #2, #3)."""
    gaits = [word_gait(w) or file_gait(w) for w in (words or ("default", "paper"))]
    gaits += [
        Gait(name, p.act, None, dict(p.env_kwargs), source=p.source) for name, p in policies.items()
    ]
    seen: dict[str, int] = {}
    out = []
    for g in gaits:
        seen[g.name] = seen.get(g.name, 0) + 1
        name = g.name if seen[g.name] == 1 else f"{g.name}#{seen[g.name]}"
        out.append(replace(g, name=name))
    return out


# -- the run ---------------------------------------------------------------------------------------
def level_items(gait: Gait, family: fr.Family, level: float, seeds: Sequence[int]) -> list:
    """The episodes of one gait at one level: (action, scenario, options) items."""
    label = f"{family.name} {fr.level_label(family.unit, level, family.describe)}"
    items = []
    for episode, seed in enumerate(seeds):
        kwargs = fr.scenario_kwargs(family, level, episode, gait.env_kwargs)
        scenario = Scenario(gait.env_id, kwargs, None, int(seed), label)
        items.append((gait.action, scenario, gait.options))
    return items


def run_frontier(gaits: Sequence[Gait], request: FrontierRequest, progress=None) -> dict[str, Any]:
    """Every gait's ladder in every family of ``request``; what frontier.json holds. Each round
    runs the next level of every ladder still climbing, all gaits and families at once, on one
    backend; ``progress``: a :class:`~evolve.ga.progress.Meter` sink (the episodes, and those the
    ladders still may run)."""
    families = [fr.FAMILIES[name] for name in request.families]
    if request.quick:
        families = [fr.quick(f) for f in families]
    seeds = fr.frontier_seeds(request.seed, request.episodes)
    ladders = {(g.name, f.name): fr.Ladder(f) for g in gaits for f in families}
    spec = evaluate.HeldOutSpec(())
    by_name = {g.name: g for g in gaits}

    def remaining() -> int:
        return sum(
            (len(lad.family.levels) - lad.done) * request.episodes
            for lad in ladders.values()
            if not lad.stopped
        )

    meter = Meter("frontier", remaining(), "episodes", every_s=5.0, sink=progress)
    done, start = 0, time.perf_counter()
    local = request.scheduler in (None, "local")
    settings = (
        {"scheduler": None if local else request.scheduler} if request.backend == "dask" else {}
    )
    with backends.make_backend(request.backend, None, request.workers, **settings) as engine:
        where = engine.description
        while True:
            todo = [(key, lad.next_level()) for key, lad in ladders.items() if not lad.stopped]
            if not todo:
                break
            items = []
            for key, level in todo:  # key: (gait, family)
                family = ladders[key].family
                items += level_items(by_name[key[0]], family, family.levels[level], seeds)
            before = done

            def chunk(k: int, before: int = before) -> None:
                meter.update(before + k)

            results = batch.run_episodes(engine, spec, items, chunk if progress else None)
            done += len(results)
            n = request.episodes
            for i, (key, level) in enumerate(todo):
                part = results[i * n : (i + 1) * n]
                ladders[key].record(level, [outcome(r.status, r.score) for r in part])
            meter.total = done + remaining()
    return {
        "families": {
            f.name: {
                "unit": f.unit,
                "describe": f.describe,
                "levels": list(f.levels),
                "gaits": {g.name: ladders[(g.name, f.name)].result() for g in gaits},
            }
            for f in families
        },
        "gaits": {
            g.name: {
                "source": g.source,
                "env_id": g.env_id,
                "env_kwargs": dict(g.env_kwargs),
                "options": g.options,
            }
            for g in gaits
        },  # fmt: skip
        "episodes_per_level": request.episodes,
        "seeds": (
            f"evolve.evaluation.frontier.frontier_seeds({request.seed}, {request.episodes}): "
            f"{request.episodes} reset seeds in [2**33, 2**34), the same for every gait and level"
        ),
        "quick": request.quick,
        "stop_below": fr.STOP_BELOW,
        "frontier_rate": fr.FRONTIER_RATE,
        "randomize": dict(fr.MILD),
        "backend": where,
        "episodes": done,
        "wall_s": time.perf_counter() - start,
        "versions": versions(),
    }


# -- outputs ---------------------------------------------------------------------------------------
def frontier_cell(family: Mapping[str, Any], ladder: Mapping[str, Any]) -> str:
    """A gait's frontier in a family as the table writes it ("none": no level passed)."""
    level = ladder["frontier"]
    return "none" if level is None else fr.level_label(family["unit"], level, "passed")


def markdown(result: Mapping[str, Any]) -> str:
    """frontier.md: the frontier table (a row per gait, a column per family), then each family's
    ladder (success k/n and the Wilson interval per level and gait)."""
    families = result["families"]
    gaits = list(result["gaits"])
    header = ["gait", *families]
    rows = []
    for g in gaits:
        row = [g]
        for fam in families.values():
            row.append(frontier_cell(fam, fam["gaits"][g]))
        rows.append(row)
    parts = [
        f"Frontier: the hardest level reached at >= {100 * result['frontier_rate']:g} % of "
        f"{result['episodes_per_level']} episodes (none: no level); a ladder stops after two "
        f"consecutive levels below {100 * result['stop_below']:g} %.",
        "",
        format_table(header, rows, markdown=True),
    ]
    for name, fam in families.items():
        parts += ["", f"### {name}: {fam['describe']}", ""]
        levels = fam["levels"]
        header = ["level", *gaits]
        rows = []
        for i, level in enumerate(levels):
            row = [fr.level_label(fam["unit"], level, "the course")]
            for g in gaits:
                lad = fam["gaits"][g]
                if lad["n"][i]:
                    low, high = lad["wilson95"][i]
                    row.append(f"{lad['reached'][i]}/{lad['n'][i]} [{low:.2f}, {high:.2f}]")
                else:
                    row.append("-")
            rows.append(row)
        parts.append(format_table(header, rows, markdown=True))
    return "\n".join(parts) + "\n"


def write_outputs(result: Mapping[str, Any], out: Path) -> list[Path]:
    """frontier.json, frontier.md and a ladder plot per family, each written whole."""
    paths = [out / JSON_FILE, out / MARKDOWN_FILE]
    write_json(paths[0], result)
    atomic_write(paths[1], markdown(result))
    for name, fam in result["families"].items():
        path = out / f"frontier_{name}.png"
        title = f"{name}: {fam['describe']}"
        plot_ladder(title, fam["unit"], fam["levels"], fam["gaits"], path, result["frontier_rate"])
        paths.append(path)
    return paths


def main(args: argparse.Namespace) -> int:
    fields = backend_fields(args.backend, args.scheduler)  # evaluate's rule: a scheduler is dask
    request = FrontierRequest(
        families=family_names(args.families),
        episodes=args.episodes or (QUICK_EPISODES if args.quick else DEFAULT_EPISODES),
        seed=args.seed,
        quick=args.quick,
        workers=args.workers or 2,
        backend=fields["backend"] or "process",
        scheduler=fields["scheduler"],
    )
    out = Path(args.out)
    check_writable(out)  # before the episodes: a read-only or full --out fails now
    gaits = resolve_gaits(args.gaits, evaluate.command_line_policies(args))
    result = run_frontier(gaits, request, progress=streams.problem)
    paths = write_outputs(result, out)
    if args.json:
        output(json.dumps(jsonable(result), indent=2, allow_nan=False))
    else:
        output(markdown(result))
        for path in paths:
            output(f"wrote {path}")
    return EXIT_OK
