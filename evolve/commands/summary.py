"""What ``evolve show`` prints about a run directory: its status, the per-generation table of
logbook.csv, the best genome, its Eq (4) score breakdown and its outcome on each scenario."""

from __future__ import annotations

import csv
import io
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from evolve.commands.tables import format_records, format_table
from evolve.config.errors import ConfigError
from evolve.config.schema import RUN_CONFIG_FILE
from evolve.config.yamlio import read_config_file
from evolve.evaluation.scenarios import outcome_counts
from evolve.ga.best import BestSummary, read_best
from evolve.ga.outputs import BEST_FILE, LOGBOOK_FILE
from evolve.records.safejson import MB, FileTooLarge, read_capped

#: the largest logbook.csv show reads (a generation's row is about 200 bytes)
LOGBOOK_LIMIT_BYTES = 64 * MB
#: the logbook's column that every row fills with a number
_NUMERIC = ("gen",)


def read_logbook(path: Path, source: str = "show") -> list[dict[str, Any]]:
    """logbook.csv -> rows with numbers as numbers (an empty cell is None); ConfigError naming
    the file and line of a row that is not the logbook's (truncated, or another file's)."""
    path = Path(path)
    try:
        data = read_capped(path, LOGBOOK_LIMIT_BYTES, f"a {LOGBOOK_FILE}")
        lines = list(csv.reader(io.StringIO(data.decode("utf-8"), newline="")))
    except OSError as exc:
        raise ConfigError([f"{path}: cannot be read ({exc.strerror or exc})"], source) from None
    except (UnicodeDecodeError, csv.Error, FileTooLarge) as exc:
        raise ConfigError([f"{path}: not a logbook.csv of evolve ({exc})"], source) from None
    if data and not data.endswith(b"\n"):  # evolve ends every line, the last too
        raise ConfigError([f"{path}: ends in the middle of line {len(lines)} (truncated)"], source)
    header = lines[0] if lines else []
    missing = [k for k in _NUMERIC if k not in header]
    if missing:
        raise ConfigError(
            [f"{path}: not a logbook.csv of evolve: no column {', '.join(missing)}"], source
        )
    rows, problems = [], []
    for number, cells in enumerate(lines[1:], start=2):
        row = dict(zip(header, map(_number, cells), strict=False))
        if len(cells) != len(header):
            problems.append(f"line {number}: {len(cells)} fields, the header has {len(header)}")
        elif not all(isinstance(row[k], (int, float)) for k in _NUMERIC):
            problems.append(f"line {number}: gen must be a number")
        rows.append(row)
    if problems:
        raise ConfigError(
            [f"{path}: {p} (truncated, or not a logbook.csv of evolve)" for p in problems], source
        )
    return rows


def _number(text: str) -> Any:
    if text == "":
        return None
    try:
        return int(text)
    except ValueError:
        try:
            return float(text)
        except ValueError:
            return text


def summary(run_dir: Path) -> str:
    """The text of ``evolve show``: status, per-generation table, best genes and score."""
    run_dir = Path(run_dir)
    config = read_config_file(run_dir / RUN_CONFIG_FILE)
    if not isinstance(config, Mapping) or not isinstance(config.get("ga", {}), Mapping):
        raise ConfigError([f"{run_dir / RUN_CONFIG_FILE}: not a run's config"], "show")
    total = config.get("ga", {}).get("generations", "?")
    logbook = run_dir / LOGBOOK_FILE
    rows = read_logbook(logbook) if logbook.is_file() else []
    done = rows[-1]["gen"] if rows else 0
    state = "complete" if done == total else f"incomplete (resume with: evolve resume {run_dir})"
    cma = " (CMA-ES)" if config.get("ga", {}).get("strategy") == "cma" else ""
    out = [
        f"run {run_dir}: {config.get('env', {}).get('id')}, fitness {config.get('fitness')}, "
        f"seed {config.get('seed')}, {done}/{total} generations{cma}, {state}",
        "",
    ]
    if rows:
        out.append(format_records(rows, list(rows[0])))  # the logbook's columns, in its order
        out.append("")
        walls = sum(r.get("wall_s") or 0.0 for r in rows)
        evals = sum(r.get("evals") or 0 for r in rows)
        out.append(
            f"{evals} evaluations in {walls:.1f} s of generations "
            f"({evals / walls if walls else 0:.2f} evals/s)"
        )
    if (run_dir / BEST_FILE).is_file():
        best, _ = read_best(run_dir, "show", BestSummary)
        fitness = "null" if best["fitness"] is None else f"{best['fitness']:.6g}"
        out += [
            "",
            f"best: {best['fitness_key']} = {fitness} (generation {best.get('generation')})",
        ]
        out.append(
            format_records(
                [
                    {"component": k, "value": v, "gene": "yes" if k in best["genes"] else "fixed"}
                    for k, v in best["action"].items()
                ],
                ["component", "value", "gene"],
            )
        )
        scenarios = best.get("scenarios") or []
        what = f" (mean over its {len(scenarios)} scenarios)" if len(scenarios) > 1 else ""
        out += ["", f"score breakdown{what}:", format_score(best.get("score", {}))]
        if scenarios:
            out += ["", scenario_table(scenarios, best["fitness_key"])]
    return "\n".join(out)


def scenario_table(scenarios: Sequence[Mapping[str, Any]], fitness_key: str) -> str:
    """The best's outcome per scenario: course, reset seed, reached the end, fell, fitness."""
    reached, fell = outcome_counts(scenarios)
    k = len(scenarios)
    rows = [
        {
            "scenario": r.get("scenario"),
            "course": r.get("course") or "-",
            "seed": r.get("reset_seed"),
            "reached": "yes" if r.get("outcome") == "reached_end" else "no",
            "fell": "yes" if r.get("outcome") == "fell" else "no",
            fitness_key: r.get("fitness"),
            "outcome": r.get("outcome"),
        }
        for r in scenarios
    ]
    head = f"on its {k} scenario(s): reached the end {reached}/{k}, fell {fell}/{k}"
    columns = ["scenario", "course", "seed", "reached", "fell", fitness_key, "outcome"]
    return head + "\n" + format_records(rows, columns)


def format_score(score: Mapping[str, Any]) -> str:
    """An Eq (4) breakdown, one indented "name value" line per term (None terms left out), the
    values right-aligned in one column however long the names."""
    rows = [(k, v) for k, v in score.items() if v is not None]
    return format_table(None, rows, align="lr", indent="  ")
