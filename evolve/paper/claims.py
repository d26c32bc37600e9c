"""The paper's claims and the rules that decide them from the report's numbers.

Each claim is judged "reproduced", "partly" or "not reproduced" by a rule fixed here, with the
thresholds below, never tuned toward the paper. :func:`judge` reads results.json's content (the
sections' numbers) and returns one :class:`Claim` per claim; "reached" is the fraction of a
setting's seeds that reached the end of the course.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass
from typing import Any

from evolve.paper.experiments import (
    ALL_CONTROLS,
    FIXED_IMPEDANCE,
    NO_IMPEDANCE,
    NO_POSITION,
    PITCH_ROTATION,
    PITCH_ROTATION_FLAT,
    SHARED_MOVEMENT,
    WITH_COMPENSATION,
    WITHOUT_COMPENSATION,
)
from evolve.paper.facts import (
    K_SWEEP_N_PER_M,
    PAPER_GAIT,
    PAPER_IMPEDANCE,
    SLOPE_RAD,
    TABLE2_PAPER,
    slope_angles_deg,
)
from evolve.paper.report import md_table
from evolve.paper.searches import TUNED_ALL, TUNED_SEC2, UNTUNED_ALL, UNTUNED_SEC2

REPRODUCED, PARTLY, NOT_REPRODUCED = "reproduced", "partly", "not reproduced"

#: Figs 4-5: "cannot climb" is reached below this, "climbs" at least this
REACHED_HALF = 0.5
#: Fig 4: the untuned trajectory's yaw "grows": max |yaw| above this (deg)
YAW_GROWS_DEG = 10.0
#: Fig 5: the tuned trajectory "reduces yaw": max |yaw| below this fraction of the untuned one
YAW_REDUCED_FRACTION = 0.8
#: Sec III.A: M and K found within this relative distance of the paper's
IMPEDANCE_TOLERANCE = 0.2
#: Figs 13c, 15-18: "traverses" is reached at least this
REACHED_MOSTLY = 0.75
#: Fig 10: the compensation "reduces slip" by at least this fraction (partly: slip or peak
#: acceleration by PARTLY_LESS)
SLIP_LESS = 0.10
PARTLY_LESS = 0.05
#: Fig 5 on held-out courses: a tuned gait "climbs courses it was not tuned on" when it reaches
#: the end of at least this share of every course's held-out variants
HELD_OUT_TARGET = 0.9
#: the held-out section's gaits (evolve/paper/heldout.py GAITS)
ROBUST_TUNED, DEFAULT_GAIT, YAW_TUNED = "robust-tuned", "default", "yaw-tuned"


@dataclass(frozen=True)
class Claim:
    claim: str
    verdict: str
    numbers: str


def decide(full: bool, part: bool) -> str:
    """REPRODUCED if the full rule holds, else PARTLY if the partial one does."""
    return REPRODUCED if full else (PARTLY if part else NOT_REPRODUCED)


def reached(s: Mapping[str, Any]) -> float:
    """The fraction of a setting's runs that reached the end of the course."""
    return s["reached_end"] / s["runs"]


def _within(found: float, paper: float) -> bool:
    return abs(found - paper) / paper < IMPEDANCE_TOLERANCE


# -- the rules: one per claim, each reading the sections' numbers ``r`` --------------------------
def _all_controls(y: Mapping[str, Any], name: str) -> str:
    """A section-1 setting's reached count with all controls, beside a Sec II verdict."""
    s = y.get(name)
    return "" if s is None else f"; all controls {s['reached_end']}/{s['runs']}"


def fig4_untuned(r: Mapping[str, Any]) -> Claim:
    # judged under Sec II's conditions (docs/paper.md "The trajectory search (Sec II, Table I)"):
    # Fig 4 comes before Sec III.C's yaw control, the condition configs/yaw.yaml tunes under
    y = r["yaw"]["settings"]
    un = y[UNTUNED_SEC2]
    return Claim(
        "Fig 4: with the untuned 2-D trajectory the robot cannot climb; its yaw grows",
        decide(
            reached(un) < REACHED_HALF and un["Y_deg"] > YAW_GROWS_DEG,
            reached(un) < REACHED_HALF or un["Y_deg"] > YAW_GROWS_DEG,
        ),
        f"Sec II conditions: reached end {un['reached_end']}/{un['runs']}, max yaw "
        f"{un['Y_deg']:.1f} deg{_all_controls(y, UNTUNED_ALL)}",
    )


def fig5_tuned(r: Mapping[str, Any]) -> Claim:
    y = r["yaw"]["settings"]
    un, tu = y[UNTUNED_SEC2], y[TUNED_SEC2]
    less_yaw = tu["Y_deg"] < YAW_REDUCED_FRACTION * un["Y_deg"]
    return Claim(
        "Fig 5: the GA-tuned trajectory reduces yaw and climbs",
        decide(reached(tu) >= REACHED_HALF and less_yaw, reached(tu) > reached(un) or less_yaw),
        f"Sec II conditions: reached end {tu['reached_end']}/{tu['runs']} (untuned "
        f"{un['reached_end']}/{un['runs']}), max yaw {tu['Y_deg']:.1f} deg (untuned "
        f"{un['Y_deg']:.1f}){_all_controls(y, TUNED_ALL)}",
    )


#: the claims section 1 alone decides (``evolve reproduce --only yaw``)
YAW_RULES = (fig4_untuned, fig5_tuned)


def impedance_found(r: Mapping[str, Any]) -> Claim:
    f, p = r["impedance"]["found"], PAPER_IMPEDANCE
    close = [
        _within(f["mass_kg"], p["mass_kg"]),
        _within(f["stiffness_n_per_m"], p["stiffness_n_per_m"]),
    ]
    return Claim(
        f"Sec III.A: the impedance GA finds M {p['mass_kg']:g} kg, K "
        f"{p['stiffness_n_per_m']:g} N/m, B {p['damping_n_s_per_m']:g} N s/m",
        decide(all(close), any(close)),
        f"found M {f['mass_kg']:.2f} kg, K {f['stiffness_n_per_m']:.0f} N/m, B "
        f"{f['damping_n_s_per_m']:.0f} N s/m (within {100 * IMPEDANCE_TOLERANCE:.0f} % counts)",
    )


def k_sweep(r: Mapping[str, Any]) -> Claim:
    low, high = K_SWEEP_N_PER_M
    paper_k, best_k = PAPER_GAIT["stiffness_n_per_m"], r["impedance"]["best_k"]
    return Claim(
        f"Sec III.A: the K sweep {low:.0f}-{high:.0f} N/m selects K = {paper_k:.0f} N/m",
        decide(best_k == paper_k, False),
        f"best S_theta at K = {best_k:.0f} N/m",
    )


def fig13c_all_controls(r: Mapping[str, Any]) -> Claim:
    allc = r["ablation"][ALL_CONTROLS]
    return Claim(
        "Fig 13c: with all controls the robot trots flat -> slope -> flat",
        decide(reached(allc) >= REACHED_MOSTLY, reached(allc) > 0),
        f"reached end {allc['reached_end']}/{allc['runs']}",
    )


def fig13a_no_impedance(r: Mapping[str, Any]) -> Claim:
    allc, noimp = r["ablation"][ALL_CONTROLS], r["ablation"][NO_IMPEDANCE]
    return Claim(
        "Fig 13a: without impedance control it cannot climb, because of slip",
        decide(
            noimp["reached_top"] == 0 and noimp["slip_m_s"] > allc["slip_m_s"],
            noimp["reached_top"] == 0,
        ),
        f"reached top {noimp['reached_top']}/{noimp['runs']}; slip {noimp['slip_m_s']:.3f} vs "
        f"{allc['slip_m_s']:.3f} m/s with all controls",
    )


def fig13b_no_position(r: Mapping[str, Any]) -> Claim:
    nopos = r["ablation"][NO_POSITION]
    return Claim(
        "Fig 13b: without position controls it collapses on the slope",
        decide(nopos["reached_top"] == 0 and nopos["fell"] > 0, nopos["reached_top"] == 0),
        f"reached top {nopos['reached_top']}/{nopos['runs']}, fell "
        f"{nopos['fell']}/{nopos['runs']}, max pitch {nopos['P_deg']:.1f} deg",
    )


def variable_impedance(r: Mapping[str, Any]) -> Claim:
    allc, fixed = r["ablation"][ALL_CONTROLS], r["ablation"][FIXED_IMPEDANCE]
    more, steadier = reached(allc) > reached(fixed), allc["Y_deg"] < fixed["Y_deg"]
    return Claim(
        "Conclusion: variable impedance is better than fixed impedance",
        decide(more and steadier, more or steadier),
        f"reached end {allc['reached_end']}/{allc['runs']} vs {fixed['reached_end']}/"
        f"{fixed['runs']}; max yaw {allc['Y_deg']:.1f} vs {fixed['Y_deg']:.1f} deg",
    )


def table2_pitch(r: Mapping[str, Any]) -> Claim:
    t2 = r["table2"]

    def pitches(name: str) -> list[float]:
        return [v for v in t2[name]["pitch_rad"] if v is not None]

    def fmt(values: list[float]) -> str:
        return ", ".join(f"{v:.3f}" for v in values) or "-"

    pitch_mode, pitch_flat = pitches(PITCH_ROTATION), pitches(PITCH_ROTATION_FLAT)
    shared = pitches(SHARED_MOVEMENT)
    above = bool(pitch_mode) and min(pitch_mode) > SLOPE_RAD
    above_flat = bool(pitch_flat) and min(pitch_flat) > SLOPE_RAD
    return Claim(
        "Table II: rotating at the measured pitch gives pitch above the slope "
        f"({min(TABLE2_PAPER):.2f}-{max(TABLE2_PAPER):.2f} rad)",
        decide(above, above_flat),
        f"pitch 8-10 s (rad): {fmt(pitch_mode)} with the posture change, {fmt(pitch_flat)} "
        f"without it; shared {fmt(shared)}",
    )


def relative_change(less: float) -> str:
    """A reduction as words: 0.19 -> "19 % less", -0.19 -> "19 % more" (with the
    compensation than without it)."""
    return f"{100 * abs(less):.0f} % {'less' if less >= 0.0 else 'more'}"


def fig10_compensation(r: Mapping[str, Any]) -> Claim:
    w, wo = r["fig10"][WITH_COMPENSATION], r["fig10"][WITHOUT_COMPENSATION]
    less_slip = 1.0 - w["slip_per_stance_m"] / wo["slip_per_stance_m"]
    less_acc = 1.0 - w["peak_acc_m_s2"] / wo["peak_acc_m_s2"]
    return Claim(
        "Fig 10: the foot-height compensation reduces slip at touchdown",
        decide(less_slip >= SLIP_LESS, max(less_slip, less_acc) >= PARTLY_LESS),
        f"slip per stance {w['slip_per_stance_m'] * 1e3:.2f} vs "
        f"{wo['slip_per_stance_m'] * 1e3:.2f} mm ({relative_change(less_slip)}); peak |a_x| "
        f"{w['peak_acc_m_s2']:.1f} vs {wo['peak_acc_m_s2']:.1f} m/s^2 "
        f"({relative_change(less_acc)}); a {100 * SLIP_LESS:.0f} % reduction of slip counts",
    )


def slope2(r: Mapping[str, Any]) -> Claim:
    s2 = r["slope2"]
    angles = ", ".join(f"{a:g}" for a in slope_angles_deg("slope2"))
    return Claim(
        f"Figs 15-18: with all controls it traverses slope 2 ({angles} deg)",
        decide(reached(s2) >= REACHED_MOSTLY, reached(s2) > 0),
        f"reached end {s2['reached_end']}/{s2['runs']}, max yaw {s2['Y_deg']:.1f} deg",
    )


def held_out(r: Mapping[str, Any]) -> Claim | None:
    """Fig 5 on held-out courses, when the report has that section."""
    return judge_held_out(r["heldout"]["summary"]) if "heldout" in r else None


#: the claims in the report's order, one rule each
RULES: tuple[Callable[[Mapping[str, Any]], Claim | None], ...] = (
    fig4_untuned,
    fig5_tuned,
    impedance_found,
    k_sweep,
    fig13c_all_controls,
    fig13a_no_impedance,
    fig13b_no_position,
    variable_impedance,
    table2_pitch,
    fig10_compensation,
    slope2,
    held_out,
)


def judge(
    r: Mapping[str, Any], rules: tuple[Callable[[Mapping[str, Any]], Claim | None], ...] = RULES
) -> list[Claim]:
    """Every claim (or those of ``rules``), decided from the sections' numbers ``r``
    (results.json's content)."""
    return [claim for rule in rules if (claim := rule(r)) is not None]


def judge_held_out(summary: Mapping[str, Mapping[str, Mapping[str, Any]]]) -> Claim:
    """Fig 5 re-judged on held-out courses (section 9): ``summary`` is course -> gait ->
    evaluate's numbers (reached_pct in %)."""

    def share(course: str, gait: str) -> float:
        return summary[course][gait]["reached_pct"] / 100.0

    courses = list(summary)
    on_target = all(share(c, ROBUST_TUNED) >= HELD_OUT_TARGET for c in courses)
    better = all(share(c, ROBUST_TUNED) > share(c, DEFAULT_GAIT) for c in courses)
    numbers = "; ".join(
        f"{c}: {100 * share(c, ROBUST_TUNED):.0f} % (default {100 * share(c, DEFAULT_GAIT):.0f} "
        f"%, yaw-tuned {100 * share(c, YAW_TUNED):.0f} %)"
        for c in courses
    )
    return Claim(
        "Fig 5 (held out): a GA-tuned gait climbs randomized courses it was not tuned on",
        decide(on_target and better, better),
        f"robust-tuned reached {numbers}",
    )


def claims_section(claims: list[Claim]) -> str:
    """The report's opening section: one row per claim."""
    return (
        "## Claims\n\nEach claim of the paper, the outcome in MuJoCo, and the numbers that "
        "decide it (rules in `evolve/paper/claims.py`).\n\n"
        + md_table(
            ["claim (paper)", "MuJoCo", "numbers"],
            [[c.claim, c.verdict, c.numbers] for c in claims],
        )
        + "\n"
    )


def as_results(claims: list[Claim]) -> list[dict[str, str]]:
    """The claims as results.json holds them."""
    return [asdict(c) for c in claims]
