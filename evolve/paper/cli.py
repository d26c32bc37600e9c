"""``evolve reproduce``: the paper's simulations re-run in MuJoCo, side by side with the paper.

    evolve reproduce [--out DIR] [--quick] [--workers N] [--yaw-run DIR] [--impedance-run DIR]
                     [--robust-run DIR]
    evolve reproduce --only yaw [--out DIR] [--quick] [--workers N] [--yaw-run DIR]
    evolve reproduce --only weights [--out DIR] [--quick] [--workers N] [--episodes CSV]
    evolve reproduce --only convergence [--out DIR] [--quick] [--workers N]

Writes ``DIR/report.md`` (tables, and PNG figures captioned with the paper's figure numbers) and
``DIR/results.json`` (every number of the report). ``--quick`` shortens everything (tiny GA runs,
one seed, fewer sweep points) for CI; the full report runs the paper's GA searches and repeats
every simulation over several reset-noise seeds. ``--yaw-run`` / ``--impedance-run`` /
``--robust-run`` reuse a finished ``evolve run`` of configs/yaw.yaml / impedance.yaml /
robust.yaml instead of running it again.
``--only yaw`` runs section 1 alone: configs/yaw.yaml's search (or ``--yaw-run``'s) and Figs 4-5
on its best, with the two claims they decide.
``--only weights`` runs the study of Eq (4)'s weights alone (evolve/paper/weights.py); with
``--episodes`` it re-scores a recorded episode table (its ``weights_episodes.csv``) without
simulating. The weights the study chooses are printed last. ``--only convergence`` runs section 10
alone: the default gait at control periods 1-10 ms and physics timesteps 0.5-2 ms on slope 1 and
slope 2, and the paper's Sec III.E gait (evolve/paper/convergence.py).

Every run is seeded: the GA by its config's seed, each simulation by its reset-noise seed
(uniform noise on the joint angles and velocities at reset), so running the command twice gives
the same numbers. Nothing here is tuned toward the paper's outcome: each claim is decided by a
rule written in evolve/paper/claims.py, from the numbers measured.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from evolve.commands.tables import format_table
from evolve.config.errors import ConfigError
from evolve.config.schema import Workers
from evolve.config.validation import argument_type
from evolve.paper.jobs import Settings
from evolve.paper.reproduce import (
    reproduce,
    reproduce_convergence,
    reproduce_weights,
    reproduce_yaw,
)
from evolve.paper.weights import describe
from evolve.records.atomicio import check_writable
from evolve.records.streams import output


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``evolve reproduce``."""
    parser.add_argument("--out", help="output directory (default reproduce/<timestamp>)")
    parser.add_argument("--quick", action="store_true", help="short versions, for CI")
    parser.add_argument(
        "--workers", type=argument_type(Workers), default=2, help="worker processes (default 2)"
    )
    parser.add_argument("--yaw-run", help="reuse a finished run of configs/yaw.yaml")
    parser.add_argument("--impedance-run", help="reuse a finished run of configs/impedance.yaml")
    parser.add_argument("--robust-run", help="reuse a finished run of configs/robust.yaml")
    parser.add_argument(
        "--only",
        choices=("yaw", "weights", "convergence"),
        help="run one study alone: yaw (the paper's search and Figs 4-5), weights (Eq (4)'s "
        "weights) or convergence (control rate, physics timestep, the paper's gait)",
    )
    parser.add_argument(
        "--episodes",
        metavar="CSV",
        help="with --only weights: re-score this recorded weights_episodes.csv, no simulation",
    )


def main(args: argparse.Namespace) -> int:
    """Run the report; 0 on success (bad arguments raise ConfigError)."""
    if args.only and (args.impedance_run or args.robust_run):
        raise ConfigError(
            ["--impedance-run and --robust-run belong to the full report, not --only"],
            "evolve reproduce",
        )
    if args.yaw_run and args.only not in (None, "yaw"):
        raise ConfigError(
            ["--yaw-run belongs to the full report or --only yaw"], "evolve reproduce"
        )
    if args.episodes and args.only != "weights":
        raise ConfigError(["--episodes needs --only weights"], "evolve reproduce")
    if args.episodes and not Path(args.episodes).is_file():
        what = "not a regular file" if Path(args.episodes).exists() else "no such file"
        raise ConfigError([f"--episodes {args.episodes}: {what}"], "evolve reproduce")
    out = Path(args.out) if args.out else Path("reproduce") / time.strftime("%Y%m%d-%H%M%S")
    if out.exists() and any(out.iterdir()):
        raise ConfigError([f"--out {out}: exists and is not empty"], "evolve reproduce")
    check_writable(out)  # before the studies: a read-only or full --out fails now
    settings = Settings(quick=args.quick, workers=args.workers)
    if args.only == "yaw":
        results = reproduce_yaw(out, settings, args.yaw_run)
        output(
            f"reproduce: wrote {out / 'report.md'} and {out / 'results.json'} in "
            f"{results['meta']['wall_s'] / 60:.1f} min"
        )
        claims = [(claim["verdict"], claim["claim"]) for claim in results["claims"]]
        output(format_table(None, claims, align="rl", indent="  "))
        return 0
    if args.only == "convergence":
        results = reproduce_convergence(out, settings)
        output(
            f"reproduce: wrote {out / 'report.md'} and {out / 'results.json'} in "
            f"{results['meta']['wall_s'] / 60:.1f} min"
        )
        for course, verdict in results["convergence"]["verdicts"].items():
            state = "converged" if verdict["converged"] else "NOT converged"
            output(
                f"  {course}: fewest reached {verdict['min_reached_share']:.0%}, yaw spread "
                f"{verdict['yaw_spread_deg']:.1f} deg: {state}"
            )
        return 0
    if args.only == "weights":
        episodes = Path(args.episodes) if args.episodes else None
        results = reproduce_weights(out, settings, episodes)
        output(
            f"reproduce: wrote {out / 'report.md'} and {out / 'results.json'} in "
            f"{results['meta']['wall_s'] / 60:.1f} min"
        )
        _print_weights(results["weights"])
        return 0
    results = reproduce(out, settings, args.yaw_run, args.impedance_run, args.robust_run)
    output(
        f"reproduce: wrote {out / 'report.md'} and {out / 'results.json'} in "
        f"{results['meta']['wall_s'] / 60:.1f} min"
    )
    claims = [(claim["verdict"], claim["claim"]) for claim in results["claims"]]
    output(format_table(None, claims, align="rl", indent="  "))
    _print_weights(results["weights"])
    return 0


def _print_weights(study: dict) -> None:
    """The weights the study chose, beside the current defaults' correlation."""
    chosen, today = study["chosen"], study["defaults"]

    def rho(row: dict) -> str:
        return "-" if row["rho"] is None else f"{row['rho']:+.3f}"

    output(
        f"weights: chosen {describe(chosen)} (rho {rho(chosen)}; current defaults "
        f"{describe(today)}: rho {rho(today)})"
    )
