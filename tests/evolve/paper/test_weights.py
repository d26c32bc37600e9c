"""The study of Eq (4)'s weights: Spearman's rank correlation on hand-computed cases (ties
included), the grid and the pick's rule on hand-made rows, the episode table read back bit for
bit, real episodes re-scored offline to the env's own terms exactly (any weights, both readings,
a fall), and the quick report's study (``evolve reproduce --quick``) writing its table, grid,
figure and finite results, and ``--only weights --episodes`` re-scoring its table to the same
numbers."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import pytest
from evolve_testutil import numbers

from evolve import cli
from evolve.commands.evaluate import HeldOutSpec
from evolve.evaluation import fitness
from evolve.evaluation.scenarios import HELD_OUT_SEEDS, TUNING_SEEDS
from evolve.paper import weights_grid as wg
from evolve.paper import weights_sweep as ws
from hunter_env.names import ACTION_NAMES
from hunter_env.task.score import Measured, ScoreParams, fall_score
from hunter_env.task.trot import FALL_ANGLE_DEG


# -- Spearman ------------------------------------------------------------------------------------
def test_average_ranks_give_ties_the_mean_of_their_ranks():
    assert wg.average_ranks([10, 20, 10, 30, 20, 10]).tolist() == [2, 4.5, 2, 6, 4.5, 2]
    assert wg.average_ranks([3.0, 1.0, 2.0]).tolist() == [3, 1, 2]


def test_spearman_matches_hand_computed_values():
    # y's ranks 1, 2, 3.5, 5, 3.5: sum dx dy = 8, sum dx^2 = 10, sum dy^2 = 9.5
    assert wg.spearman([1, 2, 3, 4, 5], [5, 6, 7, 8, 7]) == pytest.approx(8 / math.sqrt(95))
    # ties in both: x ranks 1.5, 1.5, 3, 4; y ranks 1, 2.5, 2.5, 4
    # dx -1, -1, 0.5, 1.5; dy -1.5, 0, 0, 1.5: sum 1.5 + 2.25 = 3.75, 4.5, 4.5
    assert wg.spearman([0, 0, 1, 7], [2, 5, 5, 9]) == pytest.approx(3.75 / 4.5)
    assert wg.spearman([1, 2, 3], [30, 20, 10]) == pytest.approx(-1.0)
    assert wg.spearman([0.1, 5.0, 9.0], [1, 2, 300]) == pytest.approx(1.0)
    assert math.isnan(wg.spearman([1, 2, 3], [4, 4, 4]))
    with pytest.raises(ValueError, match="one length"):
        wg.spearman([1, 2], [1, 2, 3])


# -- the grid and the rule -------------------------------------------------------------------------
def test_grid_holds_every_combination_once_and_v_floor_only_where_it_matters():
    combos = list(wg.grid(ScoreParams()))
    per_w = len(wg.ALPHA2_GRID) * (1 + (len(wg.ALPHA1_GRID) - 1) * len(wg.V_FLOOR_GRID))
    assert len(combos) == len(wg.W_GRID) * len(wg.W3_RATIOS) * per_w == 1728
    assert len(set(combos)) == len(combos)
    assert {c.v_floor for c in combos if c.alpha1 == 0.0} == {wg.V_FLOOR_GRID[0]}
    assert all(c.w1 == c.w2 and c.score_reading == "monotone" for c in combos)
    assert ScoreParams() in combos  # the current defaults are a grid point


def row(rho, w=1.0, a1=0.001, a2=0.5, vf=0.01, shares=(0.3, 0.3, 0.4)):
    out = {"w1": w, "w2": w, "w3": w, "alpha1": a1, "alpha2": a2, "v_floor": vf, "rho": rho}
    out |= {f"share_{t}": s for t, s in zip(wg.TERMS, shares, strict=True)}
    return out


#: the reference of the hand cases: the gains before the study (the rule does not depend on them)
BEFORE = ScoreParams(alpha1=0.001, alpha2=0.5)


def test_log_distance_is_euclidean_in_log10():
    ref = BEFORE
    assert wg.log_distance(row(0.0), ref) == 0.0
    # w x10 on three fields, alpha2 / 10: sqrt(3 + 1)
    assert wg.log_distance(row(0.0, w=10.0, a2=0.05), ref) == pytest.approx(2.0)
    assert wg.log_distance(row(0.0, a1=0.0), ref) == math.inf


def test_the_pick_is_the_nearest_with_fair_shares_within_the_tolerance():
    ref = BEFORE
    far_best = row(0.90, w=0.01, a2=5.0)
    near_ok = row(0.897, a1=0.003)
    nearest_lopsided = row(0.899, a2=0.15, shares=(0.05, 0.15, 0.8))
    defaults_low = row(0.80)
    nan = row(math.nan)
    rows = [far_best, near_ok, nearest_lopsided, defaults_low, nan]
    pick, best = wg.select(rows, ref)
    assert best is far_best and pick is near_ok
    # a tighter tolerance leaves the largest alone
    assert wg.select(rows, ref, tolerance=0.001)[0] is far_best
    # no row of the tolerance has fair shares: the nearest of them anyway
    far_lopsided = row(0.90, w=0.01, a2=5.0, shares=(0.01, 0.01, 0.98))
    pick, _ = wg.select([far_lopsided, nearest_lopsided], ref)
    assert pick is nearest_lopsided
    # equal distances: the larger correlation
    a, b = row(0.896, w=10.0), row(0.898, w=0.1)
    assert wg.select([far_best, a, b], ref)[0] is b
    # equal largest correlations: the nearest is reported as the largest
    assert wg.select([row(0.9, w=0.01), row(0.9, w=3.0)], ref)[1]["w1"] == 3.0
    with pytest.raises(ValueError, match="finite"):
        wg.select([nan], ref)


def test_judge_reports_the_rank_correlation_and_the_terms_shares():
    m = Measured(5.0, 2.0, 3.0, 0.05, 0.3)
    episodes = [
        wg.Episode(0, m, fell=False, reached_end=True),
        wg.Episode(0, m, fell=True, reached_end=False),
        wg.Episode(1, m, fell=True, reached_end=False),
        wg.Episode(1, m, fell=True, reached_end=False),
    ]
    genomes = wg.Genomes(episodes)
    assert genomes.success.tolist() == [0.5, 0.0]
    params = BEFORE
    result, mean_s_t = wg.judge(episodes, genomes, params)
    finish = 100 / (10 + 1) + 100 * 0.001 / 0.01 + 100 * 0.5 * 0.3
    fall = fall_score(params, FALL_ANGLE_DEG)
    assert mean_s_t.tolist() == pytest.approx([(finish + fall) / 2, fall])
    assert result["rho"] == pytest.approx(1.0)
    total = finish + 3 * fall
    assert result["share_S_theta"] == pytest.approx((100 / 11 + 3 * fall) / total)
    assert result["share_S_vmin"] == pytest.approx(10.0 / total)
    assert result["share_S_vmax"] == pytest.approx(15.0 / total)


# -- the sweep's inputs and its table ------------------------------------------------------------
def test_genomes_are_seeded_within_their_bounds_and_courses_never_held_out():
    a, b = ws.genomes(5, 3), ws.genomes(5, 3)
    assert a == b and [g.index for g in a] == list(range(10))
    assert [g.family for g in a[:2]] == ["default", "paper"]
    low = dict(zip(ACTION_NAMES, (0.065, 0.03, 0.44, 0.11, 5.0, 1500.0), strict=True))
    high = dict(zip(ACTION_NAMES, (0.085, 0.06, 0.45, 0.14, 40.0, 4500.0), strict=True))
    for g in a[2:]:
        action = dict(zip(ACTION_NAMES, g.action, strict=True))
        assert all(low[n] <= action[n] <= high[n] for n in ACTION_NAMES)
        if g.family == "Table I":
            assert (action["mass_kg"], action["stiffness_n_per_m"]) == (18.0, 3000.0)
    assert [g.family for g in a[2:]].count("Table I") == 3
    assert len({g.action for g in a}) == len(a)
    seeds = ws.course_seeds()
    assert len(set(seeds)) == ws.COURSES
    assert all(TUNING_SEEDS[0] <= s < TUNING_SEEDS[1] <= HELD_OUT_SEEDS[0] for s in seeds)
    assert [sc.reset_seed for sc in ws.courses()] == seeds


def test_the_episode_table_reads_back_bit_for_bit(tmp_path):
    genome = ws.Genome(7, "Table I", (0.07, 0.04, 0.445, 0.12, 18.0, 3000.0))
    result = fitness.EvalResult(
        1.0 / 3.0,
        score={
            "S_t": 1.0 / 3.0,
            "is_success": True,
            "fell": False,
            "max_pitch_deg": 0.1 + 0.2,
            "min_velocity_m_s": -1e-17,
        },
        steps=12,
        seconds=0.25,
    )
    failed = fitness.EvalResult(-1.0, "error", "boom")
    scenario = ws.courses(1)[0]
    rows = [ws.episode_row(genome, 0, scenario, r) for r in (result, failed)]
    path = tmp_path / "episodes.csv"
    ws.write_episodes(rows, path)
    back = ws.read_episodes(path)
    assert back[0]["max_pitch_deg"] == 0.1 + 0.2 and back[0]["min_velocity_m_s"] == -1e-17
    assert back[0]["S_t"] == 1.0 / 3.0 and back[0]["reached_end"] is True
    assert back[0]["genome"] == 7 and back[0]["outcome"] == "reached_end"
    assert back[1]["status"] == "error" and back[1]["S_t"] is None
    path.write_text("genome,family\n1,x\n")
    with pytest.raises(Exception, match="columns missing"):
        ws.read_episodes(path)


#: without impedance control the paper's gait falls (Fig 13a's setting): the fall's reading
NO_IMPEDANCE = {"impedance": False}


@pytest.mark.parametrize(
    ("gait", "course", "env_score", "falls"),
    [
        (0, 1, {}, False),  # the default gait reaches the end
        (1, 2, {}, True),
        (1, 2, {"score_reading": "paper"}, True),
        (0, 1, {"w1": 0.3, "w3": 3.0, "alpha1": 0.003, "alpha2": 0.15, "v_floor": 0.03}, False),
        (0, 1, {"score_reading": "paper", "alpha1": 0.01}, False),
    ],
)
def test_offline_rescoring_gives_the_envs_own_terms_bit_for_bit(
    tmp_path, gait, course, env_score, falls
):
    genome = ws.genomes(0, 0)[gait]
    base = ws.courses()[course]
    extra = NO_IMPEDANCE if falls else {}
    scenario = replace(base, env_kwargs={**base.env_kwargs, **env_score, **extra})
    result = fitness.evaluate_action(HeldOutSpec((scenario,)), (list(genome.action), scenario))
    assert result.status == "ok"
    assert result.score["fell"] == falls and result.score["is_success"] == (not falls)
    path = tmp_path / "one.csv"
    ws.write_episodes([ws.episode_row(genome, course, scenario, result)], path)
    (episode,) = ws.study_episodes(ws.read_episodes(path))
    params = replace(ScoreParams(), **env_score)
    s_theta, s_vmin, s_vmax, s_t = wg.rescore([episode], params)[0]
    score = result.score
    assert (s_theta, s_vmin, s_vmax, s_t) == (
        score["S_theta"],
        score["S_vmin"],
        score["S_vmax"],
        score["S_t"],
    )


# -- the command ---------------------------------------------------------------------------------
@pytest.fixture
def quick_study(quick_report):
    """The weight study of the quick report (conftest.py): the section ``reproduce --only
    weights --quick`` runs alone (both call exp_weights, and both print the chosen weights
    last); the ``--only`` path is the next test's."""
    return quick_report


@pytest.mark.slow
def test_the_quick_study_writes_the_table_grid_figure_and_finite_results(quick_study):
    out, stdout = quick_study
    rows = ws.read_episodes(out / ws.EPISODES_FILE)
    assert len(rows) == (2 + sum(ws.QUICK_GENOMES)) * ws.COURSES
    png = (out / "weights.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5000
    grid = (out / "weights_grid.csv").read_text().splitlines()
    assert len(grid) == 1 + 1728
    study = json.loads((out / "results.json").read_text())["weights"]
    values = numbers(study)
    assert len(values) > 20 and all(math.isfinite(v) for v in values)
    for key in ("defaults", "defaults_paper", "best", "chosen"):
        assert -1.0 <= study[key]["rho"] <= 1.0
        shares = [study[key][f"share_{t}"] for t in wg.TERMS]
        assert sum(shares) == pytest.approx(1.0)
    assert study["defaults_paper"]["score_reading"] == "paper"
    assert study["chosen"]["rho"] >= study["best"]["rho"] - wg.RHO_TOLERANCE
    for gait in ("default", "paper"):
        assert set(study["ranks"][gait].values()) <= set(range(1, study["genomes"] + 1))
    report = (out / "report.md").read_text()
    assert "![weights](weights.png)" in report and "| **chosen** |" in report
    chosen = study["chosen"]
    assert (
        stdout.strip()
        .splitlines()[-1]
        .startswith(f"weights: chosen w1 {chosen['w1']:g}, w2 {chosen['w2']:g}")
    )


@pytest.mark.slow
def test_episodes_rescores_a_recorded_table_to_the_same_numbers(quick_study, tmp_path):
    out, _ = quick_study
    again = tmp_path / "again"
    argv = ["reproduce", "--only", "weights", "--out", str(again)]
    assert cli.main([*argv, "--episodes", str(out / ws.EPISODES_FILE)]) == 0
    first = json.loads((out / "results.json").read_text())["weights"]
    second = json.loads((again / "results.json").read_text())["weights"]
    for key in ("defaults", "defaults_paper", "best", "chosen", "success_levels", "episodes"):
        assert second[key] == first[key]
    assert (again / "weights_grid.csv").read_text() == (out / "weights_grid.csv").read_text()


def test_bad_combinations_of_options_exit_2(tmp_path, capsys):
    csv = tmp_path / "e.csv"
    csv.write_text("x\n")
    assert cli.main(["reproduce", "--episodes", str(csv), "--out", str(tmp_path / "a")]) == 2
    assert "--episodes needs --only weights" in capsys.readouterr().err
    argv = ["reproduce", "--only", "weights", "--out", str(tmp_path / "b")]
    assert cli.main([*argv, "--yaw-run", str(tmp_path)]) == 2
    assert cli.main([*argv, "--episodes", str(tmp_path / "missing.csv")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert cli.main([*argv, "--episodes", str(csv)]) == 2
    assert "not a weight study's episode table" in capsys.readouterr().err


def test_the_tables_are_written_whole_or_not_at_all(tmp_path):
    path = tmp_path / ws.EPISODES_FILE
    path.write_text("the table of an earlier study\n")

    def rows():  # the second row cannot be written: the study stops mid-table
        yield {c: 1 for c in ws.COLUMNS}
        raise RuntimeError("interrupted")

    with pytest.raises(RuntimeError, match="interrupted"):
        ws.write_episodes(rows(), path)
    assert path.read_text() == "the table of an earlier study\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == [ws.EPISODES_FILE]  # no temporary
