"""The reproduction's simulations: the read-outs on a hand-made simulation, the summary of
repeated runs, and on HunterSim: listeners change nothing, the workers give what this process
gives, a seed gives the same numbers twice."""

from types import SimpleNamespace

import numpy as np
import pytest

from evolve.paper.jobs import ControlReadouts, Job, JobRunner, simulate, summarize
from hunter_env.names import LEGS


class FakeSim:
    """Four feet on sites 0-3 moving +1 mm in x per control step, FL and HR in contact."""

    def __init__(self) -> None:
        self.config = SimpleNamespace(control_dt=0.01)
        self.course = SimpleNamespace(
            x_breaks=np.array([0.0, 1.5, 3.0, 5.0]), segments=(1, 2, 3), end_x=5.0
        )
        self.model = SimpleNamespace(
            site=lambda name: SimpleNamespace(id=LEGS.index(name.removesuffix("_foot")))
        )
        self.data = SimpleNamespace(site_xpos=np.zeros((4, 3)))
        self.sensors = SimpleNamespace(
            contact_flags=lambda data: np.array([True, False, False, True])
        )
        self.trunk_x = 0.0

    def step(self) -> None:
        self.data.site_xpos[:, 0] += 0.001
        self.trunk_x += 0.5


def test_slip_is_the_feet_speed_in_contact_and_the_top_is_the_slopes_end():
    sim = FakeSim()
    readouts = ControlReadouts(sim, record=False)
    for _ in range(5):
        sim.step()
        readouts.on_control_step(sim)
    # two feet in contact, 1 mm each per 10 ms step: 10 mm over 0.1 s of stance
    assert readouts.slid_m == pytest.approx(0.010)
    assert readouts.stance_s == pytest.approx(0.10)
    assert readouts.slip_m_s == pytest.approx(0.1)
    assert readouts.slope_end_x == 3.0 and readouts.reached_top is False  # trunk at 2.5 m
    sim.step()
    readouts.on_control_step(sim)
    assert readouts.reached_top is True and readouts.trace is None


def test_summarize_counts_outcomes_and_averages():
    runs = [
        {
            "reached_top": True,
            "reached_end": True,
            "outcome": "reached_end",
            "distance_m": 4.0,
            "P": 10.0,
            "R": 2.0,
            "Y": 4.0,
            "max_pitch_deg": 10.0,
            "max_roll_deg": 2.0,
            "max_yaw_deg": 4.0,
            "slip_m_s": 0.1,
            "S_t": 20.0,
            "S_t_paper": 30.0,
        },
        {
            "reached_top": False,
            "reached_end": False,
            "outcome": "fell",
            "distance_m": 2.0,
            "P": 50.0,
            "R": 50.0,
            "Y": 180.0,
            "max_pitch_deg": 30.0,
            "max_roll_deg": 4.0,
            "max_yaw_deg": 8.0,
            "slip_m_s": 0.3,
            "S_t": 0.4,
            "S_t_paper": 10.0,
        },
    ]
    assert summarize(runs) == {
        "runs": 2,
        "reached_top": 1,
        "reached_end": 1,
        "fell": 1,
        "unstable": 0,
        "distance_m": 3.0,
        "P_deg": 20.0,
        "R_deg": 3.0,
        "Y_deg": 6.0,
        "slip_m_s": pytest.approx(0.2),
        "S_t": pytest.approx(10.2),
        "S_t_paper": 20.0,
    }


@pytest.mark.slow
def test_the_recording_listeners_change_nothing():
    bare = simulate(Job(label="x", seconds=2.0, seed=1))
    recorded = simulate(Job(label="x", seconds=2.0, seed=1, record=True, record_feet=True))
    for key in ("outcome", "seconds", "distance_m", "slip_m_s", "S_t", "S_theta", "P", "Y"):
        assert recorded[key] == bare[key], key
    # one trace sample per 4 ms control step, one foot sample per 2 ms physics step
    assert len(recorded["trace"]["t"]) == 500
    assert recorded["trace"]["t"][-1] == pytest.approx(2.0)
    assert len(recorded["feet"]["t"]) == 1000 and len(recorded["feet"]["x"][0]) == 4


@pytest.mark.slow
def test_the_workers_give_what_this_process_gives():
    jobs = [
        Job(label=f"s{s}", seconds=1.0, seed=s, course=c)
        for s, c in ((0, "slope1"), (1, "flat"), (2, "slope2"))
    ]
    with JobRunner(2) as runner:
        pooled = runner.run(jobs)
    with JobRunner(1) as runner:
        inline = runner.run(jobs)
    assert pooled == inline and [r["label"] for r in pooled] == ["s0", "s1", "s2"]


def test_a_seeded_simulation_gives_the_same_numbers_twice():
    job = Job(label="twice", seconds=3.0, seed=2, record=True, record_feet=True)
    first, second = simulate(job), simulate(job)
    assert first == second  # every number, every trace sample
    other = simulate(Job(label="twice", seconds=3.0, seed=3))
    assert other["distance_m"] != first["distance_m"]  # the seed matters
