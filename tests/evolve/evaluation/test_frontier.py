"""The frontier's rules on hand-made inputs: the Wilson interval against published values, the
ladder's stopping rule, the frontier, the seeds apart from every other seed range, the families'
episodes."""

import pytest

from evolve.evaluation import frontier as fr
from evolve.evaluation.scenarios import HELD_OUT_SEEDS, TUNING_SEEDS


@pytest.mark.parametrize(
    "k, n, low, high",
    [
        # Wilson score intervals at 95 % (e.g. Brown, Cai & DasGupta 2001; Newcombe 1998)
        (9, 10, 0.5958, 0.9821),
        (10, 10, 0.7225, 1.0),
        (0, 10, 0.0, 0.2775),
        (5, 10, 0.2366, 0.7634),
        (81, 263, 0.2553, 0.3662),  # Newcombe's example 81/263
    ],
)
def test_wilson_intervals_are_the_published_ones(k, n, low, high):
    lo, hi = fr.wilson(k, n)
    assert lo == pytest.approx(low, abs=5e-5) and hi == pytest.approx(high, abs=5e-5)
    assert lo <= k / n <= hi


def test_wilson_of_no_episodes_is_everything():
    assert fr.wilson(0, 0) == (0.0, 1.0)


def ladder(rates_per_level, episodes=10):
    family = fr.with_levels(fr.FAMILIES["slope_up"], [10.0 + 2.5 * i for i in range(9)])
    lad = fr.Ladder(family)
    for rate in rates_per_level:
        level = lad.next_level()
        if level is None:
            break
        k = round(rate * episodes)
        lad.record(level, ["reached_end"] * k + ["fell"] * (episodes - k))
    return lad


def test_a_ladder_stops_after_two_consecutive_levels_below_half():
    lad = ladder([1.0, 1.0, 0.9, 0.4, 0.6, 0.3, 0.2, 1.0, 1.0])
    # 0.4 then 0.6: goes on; 0.3 then 0.2: stops, the rest are not run
    assert lad.n == [10, 10, 10, 10, 10, 10, 10, 0, 0]
    assert lad.stopped and lad.next_level() is None
    assert lad.frontier() == 15.0  # the hardest level at >= 90 %: the third
    record = lad.result()
    assert record["reached"] == [10, 10, 9, 4, 6, 3, 2, 0, 0]
    assert record["fell"] == [0, 0, 1, 6, 4, 7, 8, 0, 0]
    assert record["wilson95"][7] == [0.0, 1.0]


def test_a_ladder_that_never_fails_runs_every_level():
    lad = ladder([1.0] * 9)
    assert lad.stopped and lad.n == [10] * 9 and lad.frontier() == 30.0


def test_a_ladder_that_fails_at_once_stops_after_two_and_has_no_frontier():
    lad = ladder([0.0, 0.2, 1.0])
    assert lad.n[:3] == [10, 10, 0] and lad.frontier() is None


def test_the_frontier_is_the_hardest_passing_level_even_past_a_dip():
    lad = ladder([1.0, 0.8, 0.9, 0.0, 0.0])
    assert lad.frontier() == 15.0


def test_the_frontier_seeds_are_apart_from_tuning_and_held_out_seeds():
    seeds = fr.frontier_seeds(0, 200)
    assert len(set(seeds)) == 200
    assert all(fr.FRONTIER_SEEDS[0] <= s < fr.FRONTIER_SEEDS[1] for s in seeds)
    assert TUNING_SEEDS[1] <= HELD_OUT_SEEDS[0] < HELD_OUT_SEEDS[1] <= fr.FRONTIER_SEEDS[0]
    assert fr.frontier_seeds(0, 5) == seeds[:5]  # more episodes keep the first ones
    assert fr.frontier_seeds(1, 5) != seeds[:5]


def test_each_family_randomizes_mildly_all_but_its_own_factor():
    friction = fr.FAMILIES["friction"].env_kwargs(0.4, 0)
    assert friction["friction"] == 0.4 and "friction_range" not in friction
    assert friction["trunk_mass_scale_range"] == [0.95, 1.05]
    payload = fr.FAMILIES["payload"].env_kwargs(1.6, 3)
    assert payload["trunk_mass_scale_range"] == [1.6, 1.6] and payload["friction_range"]
    slope = fr.FAMILIES["slope_up"].env_kwargs(22.5, 0)
    assert slope["course"] == [[1.5, 0.0], [1.5, 22.5], [2.0, 0.0]]
    assert "slope_jitter_deg" not in slope and slope["reset_noise_scale"] == 0.02
    left, right = (fr.FAMILIES["push"].env_kwargs(24.0, e)["pushes"][0] for e in (0, 1))
    assert (left["direction_deg"], right["direction_deg"]) == (90.0, -90.0)
    assert left["impulse_n_s"] == 24.0 and left["phase"] == [0.0, 1.0]
    assert fr.FAMILIES["push"].env_kwargs(0.0, 0)["pushes"] is None
    combined = fr.FAMILIES["combined"].env_kwargs(1.0, 0)
    assert combined["friction"] == 0.5 and combined["trunk_mass_scale_range"] == [1.2, 1.2]


def test_every_family_climbs_from_easy_to_hard_and_the_quick_ones_are_two_levels():
    assert list(fr.FAMILIES) == [
        "slope_up", "slope_down", "friction", "payload", "step", "cross_slope",
        "cross_slope_slope1", "push", "rough", "combined",
    ]  # fmt: skip
    for family in fr.FAMILIES.values():
        quick = fr.quick(family).levels
        assert quick[0] == family.levels[0] and len(quick) == min(2, len(family.levels))
    assert fr.level_label("mu", 0.35) == "mu 0.35" and fr.level_label("x", 1.2) == "x1.2"
    assert fr.level_label("N s", 24.0) == "24 N s" and fr.level_label("", 1.0, "all") == "all"


def test_a_ladder_counts_every_outcome_per_level():
    lad = fr.Ladder(fr.with_levels(fr.FAMILIES["push"], [0.0, 10.0]))
    lad.record(0, ["reached_end"] * 3)
    lad.record(1, ["reached_end", "fell", "left_course", "stalled", "stalled"])
    out = lad.result()
    assert out["n"] == [3, 5] and out["reached"] == [3, 1] and out["fell"] == [0, 1]
    assert out["outcomes"]["stalled"] == [0, 2] and out["outcomes"]["left_course"] == [0, 1]
    assert [sum(c[i] for c in out["outcomes"].values()) for i in (0, 1)] == out["n"]
