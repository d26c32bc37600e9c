"""One seeded simulation of the report (:class:`Job`), what it reads out (:func:`simulate`), and
many of them on the shared worker processes (:class:`JobRunner`).

Every simulation starts from the home pose with uniform reset noise of ``NOISE_RAD`` on the joint
angles and velocities, drawn from its seed, so a job gives the same numbers every time and in any
process.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np

from evolve.evaluation.backends import Backend, make_backend
from hunter_env import loop
from hunter_env.control.gait import ControlSwitches, GaitParams
from hunter_env.names import LEGS, MEASURED_KEYS, SCORE_KEYS
from hunter_env.sim.simulation import HunterSim, SimConfig
from hunter_env.task.score import read_episode, score_terms
from hunter_env.task.trot import REACHED_END, TrotTask
from hunter_env.world.model import ContactParams

#: reset noise of every repeated simulation (rad, rad/s), as in the model card's studies
NOISE_RAD = 0.02
#: the outcome of a simulation that no event ended (the task's events name the others)
TIME = "time"
#: the per-control-step trace of a recorded job
TRACE_KEYS = ("t", "x", "roll", "pitch", "yaw", "stage", "p", "stiffness", "feet", "slope_estimate")


@dataclass(frozen=True)
class Settings:
    """How much to run: the full report, or the quick one for CI."""

    quick: bool = False
    workers: int = 2

    @property
    def seeds(self) -> tuple[int, ...]:
        return (0,) if self.quick else (0, 1, 2)

    @property
    def yaw_seeds(self) -> tuple[int, ...]:
        """Section 1's seeds (Figs 4-5): 40. Each of its two verdicts came out as on 60 measured
        seeds in 97 % of 40-seed resamples of them, 90 % of 20-seed and 70 % of 3-seed ones
        (docs/results.md "The paper's search")."""
        return (0,) if self.quick else tuple(range(40))

    @property
    def ablation_seeds(self) -> tuple[int, ...]:
        return (0,) if self.quick else (0, 1, 2, 3)

    @property
    def convergence_seeds(self) -> tuple[int, ...]:
        return (0,) if self.quick else tuple(range(10))


@dataclass(frozen=True)
class Job:
    """One seeded simulation: course, controller settings, gait, how long, what to record."""

    label: str
    course: str = "slope1"
    seconds: float = 40.0
    seed: int = 0
    noise: float = NOISE_RAD
    gait: tuple = ()  # GaitParams overrides, as (name, value) pairs
    switches: tuple = ()  # ControlSwitches overrides
    sim: tuple = ()  # SimConfig overrides (physics_dt, control_dt)
    contact: tuple = ()  # ContactParams overrides
    record: bool = False  # per-control-step trace
    record_feet: bool = False  # per-physics-step foot positions and contacts


def pairs(**kwargs: Any) -> tuple:
    """Keyword overrides as the sorted (name, value) pairs a frozen :class:`Job` holds."""
    return tuple(sorted(kwargs.items()))


class ControlReadouts:
    """A simulation listener, after every control step: the feet's slip while in contact,
    whether the trunk passed the end of the course's first slope, and (``record``) the trace."""

    def __init__(self, sim: HunterSim, record: bool) -> None:
        self.sites = foot_sites(sim)
        course = sim.course
        self.slope_end_x = float(course.x_breaks[2]) if len(course.segments) > 2 else course.end_x
        self.control_dt = sim.config.control_dt
        self.slid_m, self.stance_s, self.reached_top = 0.0, 0.0, False
        self.prev = sim.data.site_xpos[self.sites, :2].copy()
        self.trace: dict[str, list] | None = {k: [] for k in TRACE_KEYS} if record else None

    def on_control_step(self, sim: HunterSim) -> None:
        now = sim.data.site_xpos[self.sites, :2]
        contact = sim.sensors.contact_flags(sim.data)
        self.slid_m += float(np.linalg.norm(now - self.prev, axis=1)[contact].sum())
        self.stance_s += float(contact.sum()) * self.control_dt
        self.prev = now.copy()
        self.reached_top = self.reached_top or sim.trunk_x >= self.slope_end_x
        if self.trace is not None:
            st = sim.controller.state
            roll, pitch, yaw = sim.rpy()
            for key, value in (
                ("t", sim.time),
                ("x", sim.trunk_x),
                ("roll", roll),
                ("pitch", pitch),
                ("yaw", yaw),
                ("stage", st.stage),
                ("p", st.p_m),
                ("stiffness", list(st.stiffness_n_per_m)),
                ("feet", st.foot_target.tolist()),
                ("slope_estimate", st.slope_estimate_rad),
            ):
                self.trace[key].append(value)

    @property
    def slip_m_s(self) -> float:
        """Mean horizontal speed of the feet while in contact (m/s)."""
        return self.slid_m / self.stance_s if self.stance_s > 0 else 0.0


class FootRecorder:
    """A simulation listener, after every physics step: the feet's world x and contacts."""

    def __init__(self, sim: HunterSim) -> None:
        self.sites = foot_sites(sim)
        self.feet: dict[str, list] = {"t": [], "x": [], "contact": []}

    def on_physics_step(self, sim: HunterSim) -> None:
        self.feet["t"].append(float(sim.data.time))
        self.feet["x"].append(sim.data.site_xpos[self.sites, 0].tolist())
        self.feet["contact"].append(sim.sensors.contact_flags(sim.data).tolist())


def foot_sites(sim: HunterSim) -> list[int]:
    """The feet's site ids, in :data:`hunter_env.names.LEGS` order."""
    return [sim.model.site(f"{leg}_foot").id for leg in LEGS]


def simulate(job: Job) -> dict[str, Any]:
    """Run ``job`` on the trot task; its outcome, Eq (4) breakdown, slip, and the traces it
    asked for."""
    config = SimConfig(
        course=job.course,
        switches=ControlSwitches(**dict(job.switches)),
        contact=ContactParams(**dict(job.contact)),
        **dict(job.sim),
    )
    sim = HunterSim(config, GaitParams(**dict(job.gait)))
    task = TrotTask()
    task.initialize_episode(sim, np.random.default_rng(job.seed), job.noise)
    readouts = ControlReadouts(sim, job.record)
    feet = FootRecorder(sim) if job.record_feet else None
    for listener in (task, readouts, feet):
        if listener is not None:
            sim.add_listener(listener)
    event = loop.run(sim, int(round(job.seconds / config.control_dt)), task)
    score = task.breakdown()
    paper = replace(task.tracker.params, score_reading="paper")
    return {
        "label": job.label,
        "job": asdict(job),
        "outcome": event or TIME,
        "seconds": sim.time,
        "distance_m": task.distance(sim),
        "reached_top": bool(readouts.reached_top),
        "reached_end": event == REACHED_END,
        "slip_m_s": readouts.slip_m_s,
        **{k: score[k] for k in SCORE_KEYS + MEASURED_KEYS},
        # the same episode under the paper's literal reading
        # (docs/paper.md "The score (Eq 4): P, R, Y, V1, V2")
        "S_t_paper": score_terms(read_episode(task.tracker.measured(), paper), paper)["S_t"],
        "trace": readouts.trace,
        "feet": feet.feet if feet is not None else None,
    }


class JobRunner:
    """Runs lists of jobs, in order, on one set of worker processes (a context manager): the
    shared ``"process"`` backend of :mod:`evolve.evaluation.backends` with ``workers`` workers, or
    this process for one worker."""

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self._backend: Backend | None = None

    def __enter__(self) -> JobRunner:
        if self.workers > 1:
            self._backend = make_backend("process", None, self.workers).__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        backend, self._backend = self._backend, None
        if backend is not None:
            backend.__exit__(*exc)

    def run(self, jobs: Sequence[Job]) -> list[dict[str, Any]]:
        """``[simulate(j) for j in jobs]``, on the workers when there are several jobs."""
        if self._backend is None or len(jobs) <= 1:
            return [simulate(j) for j in jobs]
        return self._backend.map(simulate, jobs)


def summarize(runs: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Counts and means over repeated runs of one setting."""

    def mean(key: str) -> float:
        return float(np.mean([r[key] for r in runs]))

    return {
        "runs": len(runs),
        "reached_top": sum(r["reached_top"] for r in runs),
        "reached_end": sum(r["reached_end"] for r in runs),
        "fell": sum(r["outcome"] == "fell" for r in runs),
        "unstable": sum(r["outcome"] == "unstable" for r in runs),
        "distance_m": mean("distance_m"),
        # the measured maxima (Eq (4)'s monotone reading puts a fall's P, R, Y at their limits)
        "P_deg": mean("max_pitch_deg"),
        "R_deg": mean("max_roll_deg"),
        "Y_deg": mean("max_yaw_deg"),
        "slip_m_s": mean("slip_m_s"),
        "S_t": mean("S_t"),
        "S_t_paper": mean("S_t_paper"),
    }
