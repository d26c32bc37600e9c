"""The reproduction's experiment pieces on hand-made inputs: Fig 10's touchdown statistics, the
K sweep, the deviation studies' runs, the courses and facts in words."""

import numpy as np
import pytest

from evolve.paper.deviations import study_jobs
from evolve.paper.experiments import touchdown_stats
from evolve.paper.facts import PAPER_GAIT, SLOPE_RAD, describe_course, slope_angles_deg
from evolve.paper.jobs import Settings
from evolve.paper.searches import k_sweep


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
