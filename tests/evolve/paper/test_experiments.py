"""The reproduction's experiment pieces on hand-made inputs: Fig 10's touchdown statistics, the
K sweep, the deviation studies' runs, the courses and facts in words, section 1's rows (Figs 4-5
under Sec II's conditions) and the condition configs/yaw.yaml tunes under."""

import numpy as np
import pytest

from evolve.config.bundled import directory as configs_directory
from evolve.config.load import load_config
from evolve.paper import claims, searches, weights_sweep
from evolve.paper.deviations import study_jobs
from evolve.paper.experiments import touchdown_stats
from evolve.paper.facts import PAPER_GAIT, SLOPE_RAD, UNTUNED, describe_course, slope_angles_deg
from evolve.paper.jobs import Settings
from evolve.paper.report import Report
from evolve.paper.searches import k_sweep
from hunter_env.control.gait import ControlSwitches


def test_touchdown_statistics_of_a_foot_that_slides_at_a_constant_acceleration():
    dt = 0.002
    t = np.arange(0.0, 6.0, dt)
    # every foot: in contact from 4.0 s to 5.0 s (one touchdown after 3 s, one lift-off);
    # x = a t^2 / 2 with a = 2 m/s^2 (the second difference is exact for a quadratic)
    contact = (t >= 4.0) & (t < 5.0)
    x = 0.5 * 2.0 * t**2
    run = {
        "feet": {
            "t": t.tolist(),
            "x": np.repeat(x[:, None], 4, axis=1).tolist(),
            "contact": np.repeat(contact[:, None], 4, axis=1).tolist(),
        }
    }
    stats = touchdown_stats(run)
    assert stats["touchdowns"] == 2  # the two fore feet
    assert stats["peak_acc_m_s2"] == pytest.approx(2.0)
    touch, lift = np.flatnonzero(contact)[0], np.flatnonzero(contact)[-1] + 1
    assert stats["slip_per_stance_m"] == pytest.approx(x[lift] - x[touch])


def test_a_touchdown_before_3_s_is_not_counted():
    t = np.arange(0.0, 4.0, 0.002)
    contact = (t >= 1.0) & (t < 2.0)
    run = {
        "feet": {
            "t": t.tolist(),
            "x": np.zeros((t.size, 4)).tolist(),
            "contact": np.repeat(contact[:, None], 4, axis=1).tolist(),
        }
    }
    assert touchdown_stats(run) == {"touchdowns": 0, "peak_acc_m_s2": 0.0, "slip_per_stance_m": 0.0}


def test_the_k_sweep_runs_the_papers_range_and_choice():
    assert k_sweep(quick=True) == (2600.0, PAPER_GAIT["stiffness_n_per_m"], 3400.0)
    full = k_sweep(quick=False)
    assert [float(k) for k in full] == [2600.0 + 100.0 * i for i in range(9)]


def test_the_deviation_studies_run_every_setting_on_every_seed():
    quick, full = study_jobs(Settings(quick=True)), study_jobs(Settings(quick=False))
    # quick: (2 T x 1 h_f + 2 rates + 2 damping ratios) x 2 courses + 1 timestep, 1 seed
    assert len(quick) == 13
    # full: (5 x 3 + 7 + 3) x 2 courses + the 4 timesteps that divide the 4 ms control period
    assert len(full) == 3 * 54
    assert len({j.label for j in full}) == 54


def test_the_courses_in_words():
    assert describe_course("slope2") == (
        "flat 1.5 m, 15 deg 1.0 m, -5 deg 1.0 m, 10 deg 1.0 m, flat 2.0 m"
    )
    assert slope_angles_deg("slope1") == [15.0]
    assert SLOPE_RAD == pytest.approx(0.2618, abs=1e-4)


# -- section 1: the paper's search, Figs 4-5 ------------------------------------------------------
class FakeRunner:
    """Section 1's runner on hand-made outcomes: every job under Sec II's conditions with the
    untuned trajectory stalls with a large yaw; every other one reaches the end."""

    def __init__(self) -> None:
        self.jobs = []

    def run(self, jobs):
        self.jobs += jobs
        out = []
        for job in jobs:
            stalls = dict(job.switches) == searches.SEC2_CONDITIONS and job.label.startswith("un")
            out.append(
                {
                    "label": job.label,
                    "outcome": "time" if stalls else "reached_end",
                    "reached_top": not stalls,
                    "reached_end": not stalls,
                    "distance_m": 1.5 if stalls else 3.7,
                    "max_pitch_deg": 10.0,
                    "max_roll_deg": 4.0,
                    "max_yaw_deg": 28.0 if stalls else 3.0 + job.seed / 10,
                    "slip_m_s": 0.1,
                    "S_t": 10.0 if stalls else 38.0,
                    "S_t_paper": 10.0,
                }
            )
        return out


@pytest.fixture
def fake_yaw_run(monkeypatch):
    genes = {"stride_m": 0.0787, "foot_height_m": 0.0415, "initial_position_m": 0.4473}
    best = {
        "fitness": 38.65,
        "generation": 2,
        "action": {**genes, "bending_m": 0.1312, "mass_kg": 18.0, "stiffness_n_per_m": 3000.0},
        "env": {"id": "HunterSlope-v1", "kwargs": {"variable_impedance": False}},
    }
    logbook = [{"gen": 1, "max": 37.03, "mean": 21.0}, {"gen": 2, "max": 38.65, "mean": 30.0}]
    monkeypatch.setattr(searches, "best_of", lambda run: {"best": best, "logbook": logbook})
    monkeypatch.setattr(searches, "plot_angles", lambda *a, **k: None)
    monkeypatch.setattr(searches, "plot_fitness", lambda *a, **k: None)


@pytest.mark.parametrize(("quick", "seeds"), [(True, 1), (False, 40)])
def test_section_1_runs_figs_4_5_under_sec_2_conditions_and_all_controls_beside(
    tmp_path, fake_yaw_run, quick, seeds
):
    report, runner = Report(tmp_path), FakeRunner()
    searches.exp_yaw(report, Settings(quick=quick), runner, tmp_path)
    assert len(runner.jobs) == 4 * seeds
    switches = {j.label: dict(j.switches) for j in runner.jobs}
    assert switches == {
        searches.UNTUNED_SEC2: {"variable_impedance": False},
        searches.TUNED_SEC2: {"variable_impedance": False},
        searches.UNTUNED_ALL: {},
        searches.TUNED_ALL: {},
    }
    # the untuned rows trot Sec II.C's trajectory, the tuned rows the run's four genes
    gaits = {j.label: dict(j.gait) for j in runner.jobs}
    assert gaits[searches.UNTUNED_SEC2] == UNTUNED == gaits[searches.UNTUNED_ALL]
    assert (
        gaits[searches.TUNED_SEC2]["bending_m"] == 0.1312
        and "mass_kg" not in gaits[searches.TUNED_SEC2]
    )
    y = report.results["yaw"]
    assert y["seeds"] == list(range(seeds)) and y["tuned_under"] == {"variable_impedance": False}
    sec2 = y["settings"][searches.UNTUNED_SEC2]
    assert (sec2["reached_end"], sec2["runs"], sec2["Y_deg"]) == (0, seeds, 28.0)
    assert y["settings"][searches.TUNED_SEC2]["Y_deg"] == pytest.approx(3.0 + (seeds - 1) / 20)
    assert [c.verdict for c in claims.judge(report.results, claims.YAW_RULES)] == [
        claims.REPRODUCED
    ] * 2
    text = report.sections[0]
    assert "generation 1's best S_t 37.03, the run's best 38.65 in generation 2" in text
    assert f"{seeds} reset-noise seed(s)" in text and "variable_impedance=False" in text


def test_yaw_yaml_tunes_under_the_sec_2_conditions_section_1_judges():
    yaw = load_config(configs_directory() / "yaw.yaml")
    assert yaw.env.kwargs == searches.SEC2_CONDITIONS
    assert set(searches.SEC2_CONDITIONS) <= set(ControlSwitches.names())
    # the admittance stays on, at the impedance Sec III.A chose
    assert yaw.fixed == {"mass_kg": 18.0, "stiffness_n_per_m": 3000.0}
    assert "impedance" not in yaw.env.kwargs


def test_the_weight_study_trots_slope_1_with_every_control_on():
    (course, *_) = weights_sweep.courses(1)
    assert course.env_id == "HunterSlope-v1" and course.max_episode_steps is None
    assert {k: v for k, v in course.env_kwargs.items() if k in ControlSwitches.names()} == {}
