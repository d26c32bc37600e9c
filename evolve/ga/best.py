"""best.json read back, checked: the one reader (replay, evaluate, show, the reproduction), whose
errors name the file and what is wrong with it: its size and nesting capped, its keys' types,
and for replay and evaluate its episode against its env (registered, never imported by a module
path the file names; the action's components, the gait options)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from evolve.config.envs import EnvInfo, EnvLookupError, check_file_env_id, env_info
from evolve.config.errors import ConfigError
from evolve.config.validation import Int, Real, issues_of
from evolve.ga.outputs import BEST_FILE
from evolve.records.safejson import MB, FileTooLarge, TooDeep, parse_json, read_capped

#: the largest best.json evolve reads (a smoke run's is 3 KB; each scenario record adds about 1 KB)
LIMIT_BYTES = 16 * MB


class _BestEnv(BaseModel):
    model_config = ConfigDict(extra="allow")

    id: str = Field(min_length=1)
    max_episode_steps: Int(1) | None = None
    kwargs: dict[str, Any] | None = None


class BestSummary(BaseModel):
    """What show reads from a best.json (other keys pass unchecked)."""

    model_config = ConfigDict(extra="allow")

    fitness_key: str
    #: null: a non-finite fitness (written as JSON null)
    fitness: Real | None
    action: dict[str, Real] = Field(min_length=1)
    genes: dict[str, Real]
    score: dict[str, Any] = Field(default_factory=dict)
    scenarios: list[dict[str, Any]] = Field(default_factory=list)


class BestFile(BestSummary):
    """What replay and evaluate read from a best.json: the episode to run again, too."""

    env: _BestEnv
    reset_seed: Int(0)
    failure_fitness: Real = -1.0


def _data(file: Path, source: str) -> Any:
    """The JSON data of best.json, capped (:mod:`evolve.records.safejson`)."""
    try:
        return parse_json(read_capped(file, LIMIT_BYTES, f"a {BEST_FILE}"))
    except OSError as exc:
        raise ConfigError([f"{file}: cannot be read ({exc.strerror or exc})"], source) from None
    except (FileTooLarge, TooDeep) as exc:
        raise ConfigError([f"{file}: not a {BEST_FILE} of evolve: {exc}"], source) from None
    except ValueError as exc:  # JSONDecodeError, UnicodeDecodeError
        raise ConfigError(
            [f"{file}: not a {BEST_FILE} of evolve, not valid JSON (truncated?): {exc}"], source
        ) from None


def _within(where: str, value: Any, low: float, high: float, env_id: str) -> list[str]:
    finite = (
        isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    )
    if finite and low <= value <= high:
        return []
    return [f"{where}: {value!r} is not a number in {env_id}'s bounds [{low:g}, {high:g}]"]


def _action_misfits(action: dict, info: EnvInfo) -> list[str]:
    names = info.action_names
    extra = [k for k in action if k not in names]
    missing = [n for n in names if n not in action]
    out = [
        f"action: {what} {', '.join(keys)}; {info.id}'s action is {', '.join(names)}"
        for what, keys in (("unknown component(s)", extra), ("no component", missing))
        if keys
    ]
    for name, low, high in zip(names, info.low, info.high, strict=True):
        if name in action:
            out += _within(f"action.{name}", action[name], low, high, info.id)
    return out


def _gait_misfits(best: dict, info: EnvInfo) -> list[str]:
    """The gait options best.json's episodes reset with (its ``gait``, its scenario records')
    against the env's gait-option contract."""
    records = [r for r in best.get("scenarios") or [] if "gait" in r]
    found = [("gait", best.get("gait"))] + [
        (f"scenarios.{r.get('scenario')}.gait", r["gait"]) for r in records
    ]
    contract = zip(info.gait_names or (), info.gait_low, info.gait_high, strict=True)
    bounds = {name: (low, high) for name, low, high in contract}
    allowed = ", ".join(f"{n} [{lo:g}, {hi:g}]" for n, (lo, hi) in bounds.items()) or "none"
    out = []
    for where, gait in found:
        if gait is None:
            continue
        if not isinstance(gait, dict):
            out.append(f"{where}: {gait!r} is not an object {{option: number}}")
            continue
        for key, value in gait.items():
            if key not in bounds:
                out.append(
                    f"{where}.{key}: not a gait option of {info.id} (its options: {allowed})"
                )
            else:
                out += _within(f"{where}.{key}", value, *bounds[key], info.id)
    return out


def fit_env(best: dict, file: Path, source: str) -> None:
    """Check best.json's episode against its env: the env id registered (a module the file names
    is never imported: :func:`~evolve.config.envs.check_file_env_id`) with an action contract,
    the action's components the env's and within its bounds, the gait options the env's and
    within theirs; ConfigError naming the file and key otherwise. Then ``best``'s action is in
    the env's order."""
    try:
        check_file_env_id(best["env"]["id"])
        info = env_info(best["env"]["id"])
    except EnvLookupError as exc:
        raise ConfigError([f"{file}: env.id: {exc}"], source) from None
    problems = _action_misfits(best["action"], info) + _gait_misfits(best, info)
    if problems:
        raise ConfigError([f"{file}: {p}" for p in problems], source)
    best["action"] = {name: best["action"][name] for name in info.action_names}


def read_best(
    path: str | Path, source: str, model: type[BestSummary] = BestFile
) -> tuple[dict, Path]:
    """best.json (of a run directory, or the file) -> (its data, its directory); ConfigError
    naming the file and what is wrong with it (larger than :data:`LIMIT_BYTES`, nested too
    deep, not JSON, e.g. truncated; a key that ``model`` needs missing or of the wrong type; for
    a :class:`BestFile`, an episode that does not fit its env: :func:`fit_env`)."""
    path = Path(path)
    file = path / BEST_FILE if path.is_dir() else path
    if not file.exists():  # what is not a regular file is refused as it is read
        raise ConfigError(
            [f"{file}: no such file (no {BEST_FILE} there: give a run directory or a {BEST_FILE})"],
            source,
        )
    data = _data(file, source)
    if not isinstance(data, dict):
        raise ConfigError(
            [f"{file}: not a {BEST_FILE} of evolve: a JSON {type(data).__name__}, not an object"],
            source,
        )
    try:
        model.model_validate(data)
    except ValidationError as exc:
        raise ConfigError([f"{file}: {issue}" for issue in issues_of(exc, model)], source) from None
    if issubclass(model, BestFile):
        fit_env(data, file, source)
    return data, file.parent
