"""The claim rules of evolve reproduce on hand-made numbers: each rule's thresholds, both sides."""

import copy
from fractions import Fraction
from pathlib import Path

import pytest

from evolve.paper import claims as C
from evolve.paper.facts import PAPER_IMPEDANCE, SLOPE_RAD


def setting(reached_end=4, runs=4, yaw=5.0, top=4, fell=0, slip=0.1, pitch=20.0):
    return {
        "reached_end": reached_end,
        "runs": runs,
        "Y_deg": yaw,
        "reached_top": top,
        "fell": fell,
        "slip_m_s": slip,
        "P_deg": pitch,
    }


def all_reproduced() -> dict:
    """Numbers under which every claim is reproduced."""
    above = [SLOPE_RAD + 0.05] * 5
    return {
        "yaw": {
            "settings": {
                "untuned, Sec II conditions": setting(reached_end=0, yaw=20.0),
                "GA-tuned, Sec II conditions": setting(yaw=5.0),
                "untuned, all controls": setting(yaw=3.0),
                "GA-tuned, all controls": setting(yaw=3.0),
            }
        },
        "impedance": {"found": {**PAPER_IMPEDANCE}, "best_k": 3000.0},
        "ablation": {
            "all controls": setting(slip=0.1, yaw=5.0),
            "no impedance": setting(reached_end=0, top=0, slip=0.3),
            "no position controls": setting(reached_end=0, top=0, fell=2),
            "fixed impedance": setting(reached_end=2, yaw=8.0),
        },
        "table2": {
            name: {"pitch_rad": above}
            for name in (
                "rotate at measured pitch (Fig 7)",
                "rotate at measured pitch, no posture change",
                "shared centre-point movement (adopted)",
            )
        },
        "fig10": {
            "with compensation (beta 10)": {"slip_per_stance_m": 0.009, "peak_acc_m_s2": 10.0},
            "without compensation": {"slip_per_stance_m": 0.010, "peak_acc_m_s2": 10.0},
        },
        "slope2": setting(reached_end=3, runs=4),
    }


def verdicts(results) -> list[str]:
    return [c.verdict for c in C.judge(results)]


def test_every_claim_is_reproduced_on_numbers_that_meet_every_rule():
    claims = C.judge(all_reproduced())
    assert len(claims) == 11 and all(c.verdict == C.REPRODUCED for c in claims)
    assert claims[2].claim == (
        "Sec III.A: the impedance GA finds M 18.43 kg, K 2857.54 N/m, B 458.97 N s/m"
    )
    assert claims[3].claim == "Sec III.A: the K sweep 2600-3400 N/m selects K = 3000 N/m"
    assert claims[8].claim.endswith("pitch above the slope (0.31-0.34 rad)")
    assert claims[10].claim.endswith("traverses slope 2 (15, -5, 10 deg)")


@pytest.mark.parametrize(
    ("path", "value", "index", "verdict"),
    [
        # Fig 4: half the runs reaching the end is "climbs"; yaw at the threshold does not "grow"
        (("yaw", "settings", "untuned, Sec II conditions", "reached_end"), 2, 0, C.PARTLY),
        (("yaw", "settings", "untuned, Sec II conditions", "Y_deg"), 10.0, 0, C.PARTLY),
        # Fig 5: yaw 0.8 x untuned is not "reduced"; it still reaches more than the untuned
        (("yaw", "settings", "GA-tuned, Sec II conditions", "Y_deg"), 16.0, 1, C.PARTLY),
        # ... and reaching less than half is still partly while it yaws less
        (("yaw", "settings", "GA-tuned, Sec II conditions", "reached_end"), 1, 1, C.PARTLY),
        # Sec III.A: 20 % off is outside, 19 % inside
        (("impedance", "found", "mass_kg"), 18.43 * 1.2, 2, C.PARTLY),
        (("impedance", "found", "mass_kg"), 18.43 * 1.19, 2, C.REPRODUCED),
        (("impedance", "best_k"), 2900.0, 3, C.NOT_REPRODUCED),
        # Fig 13c: 3 of 4 is "traverses", 2 of 4 partly, none not
        (("ablation", "all controls", "reached_end"), 3, 4, C.REPRODUCED),
        # ... which also makes the conclusion (index 7) only partly: yaw is still lower
        (("ablation", "all controls", "reached_end"), 0, {4: C.NOT_REPRODUCED, 7: C.PARTLY}, None),
        # Fig 13a: as much slip as with all controls is only partly
        (("ablation", "no impedance", "slip_m_s"), 0.1, 5, C.PARTLY),
        (("ablation", "no impedance", "reached_top"), 1, 5, C.NOT_REPRODUCED),
        # Fig 13b: no fall is only partly
        (("ablation", "no position controls", "fell"), 0, 6, C.PARTLY),
        # Conclusion: fixed impedance as good on both counts
        (("ablation", "fixed impedance", "reached_end"), 4, 7, C.PARTLY),
        # Table II: the pitch at the slope's angle is not above it
        (("table2", "rotate at measured pitch (Fig 7)", "pitch_rad"), [SLOPE_RAD] * 5, 8, C.PARTLY),
        # Fig 10: 5 % less slip is partly, 4 % not
        (("fig10", "with compensation (beta 10)", "slip_per_stance_m"), 0.0095, 9, C.PARTLY),
        (
            ("fig10", "with compensation (beta 10)", "slip_per_stance_m"),
            0.0096,
            9,
            C.NOT_REPRODUCED,
        ),
        (("slope2", "reached_end"), 1, 10, C.PARTLY),
    ],
)
def test_each_rule_at_its_threshold(path, value, index, verdict):
    results = copy.deepcopy(all_reproduced())
    node = results
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    expected = [C.REPRODUCED] * 11  # the other claims untouched
    for i, v in index.items() if isinstance(index, dict) else [(index, verdict)]:
        expected[i] = v
    assert verdicts(results) == expected


def test_figs_4_5_are_judged_under_sec_2_conditions_with_all_controls_beside():
    # the all-controls rows (every run reaching the end, little yaw) decide nothing
    results = all_reproduced()
    fig4, fig5 = C.judge(results, C.YAW_RULES)
    assert (fig4.verdict, fig5.verdict) == (C.REPRODUCED, C.REPRODUCED)
    assert fig4.numbers == (
        "Sec II conditions: reached end 0/4, max yaw 20.0 deg; all controls 4/4"
    )
    assert fig5.numbers == (
        "Sec II conditions: reached end 4/4 (untuned 0/4), max yaw 5.0 deg (untuned 20.0); "
        "all controls 4/4"
    )
    # the Sec II rows decide: an untuned trajectory that climbs there with little yaw is
    # neither Fig 4 nor, the tuned one doing no better, Fig 5
    results["yaw"]["settings"]["untuned, Sec II conditions"] = setting(yaw=3.0)
    assert [c.verdict for c in C.judge(results, C.YAW_RULES)] == [C.NOT_REPRODUCED] * 2
    # a report without the comparison rows is judged the same, without their counts
    del results["yaw"]["settings"]["untuned, all controls"]
    assert C.fig4_untuned(results).numbers.endswith("max yaw 3.0 deg")


def test_the_claims_section_is_a_markdown_table_of_every_claim():
    claims = C.judge(all_reproduced())
    text = C.claims_section(claims)
    assert text.count("\n| ") == 1 + len(claims) and "`evolve/paper/claims.py`" in text
    assert C.as_results(claims)[0] == {
        "claim": claims[0].claim,
        "verdict": C.REPRODUCED,
        "numbers": claims[0].numbers,
    }


def test_the_documented_rules_carry_the_thresholds_of_the_code():
    # docs/paper.md restates the rules for readers: this catches a threshold changed on one side
    doc = (Path(__file__).resolve().parents[3] / "docs" / "paper.md").read_text()

    def frac(x: float) -> str:
        return str(Fraction(x).limit_denominator(10))

    for text in (
        f"reached < {frac(C.REACHED_HALF)} and max yaw > {C.YAW_GROWS_DEG:g} deg",
        f"reached >= {frac(C.REACHED_HALF)} and yaw < {C.YAW_REDUCED_FRACTION:g} x",
        f"within {100 * C.IMPEDANCE_TOLERANCE:.0f} % of {PAPER_IMPEDANCE['mass_kg']:g} "
        f"kg, {PAPER_IMPEDANCE['stiffness_n_per_m']:g} N/m",
        f"reached >= {frac(C.REACHED_MOSTLY)}",
        f"every pitch > {SLOPE_RAD:.4f} rad",
        f"slip per stance >= {100 * C.SLIP_LESS:.0f} % less",
        f">= {100 * C.PARTLY_LESS:.0f} % less",
        f"robust-tuned reached >= {frac(C.HELD_OUT_TARGET)} of every course",
    ):
        assert text in doc, text


def _held_out(robust: tuple[float, float], default: tuple[float, float]) -> dict:
    courses = ("slope1", "slope2")
    return {
        c: {
            C.ROBUST_TUNED: {"reached_pct": robust[i]},
            C.DEFAULT_GAIT: {"reached_pct": default[i]},
            C.YAW_TUNED: {"reached_pct": 50.0},
        }
        for i, c in enumerate(courses)
    }


def test_held_out_fig5_rule_on_both_sides_of_its_thresholds():
    judge = C.judge_held_out
    assert judge(_held_out((90.0, 92.0), (80.0, 82.0))).verdict == C.REPRODUCED
    # on target on one course only, better on both: partly
    assert judge(_held_out((88.0, 92.0), (80.0, 82.0))).verdict == C.PARTLY
    # on target on both but not better than the default on one: partly is not met either
    assert judge(_held_out((90.0, 92.0), (90.0, 82.0))).verdict == C.NOT_REPRODUCED
    assert judge(_held_out((70.0, 70.0), (80.0, 82.0))).verdict == C.NOT_REPRODUCED
    numbers = judge(_held_out((90.0, 92.0), (80.0, 82.0))).numbers
    assert "slope1: 90 % (default 80 %, yaw-tuned 50 %)" in numbers


def test_a_reduction_reads_as_less_and_an_increase_as_more():
    assert C.relative_change(0.19) == "19 % less"
    assert C.relative_change(-0.19) == "19 % more"
    assert C.relative_change(0.0) == "0 % less"
