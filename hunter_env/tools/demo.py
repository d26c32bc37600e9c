"""Run the paper's controller on a course and print a summary.

    python -m hunter_env.tools.demo --course slope1 --seconds 30 [--no-impedance]
        [--no-position-control] [--no-variable-impedance] [--no-slope-recognition]
        [--viewer] [--json]

The run stops early when the robot falls, the simulation becomes unstable, or the robot has
passed the course's goal, 1 m onto the final segment (``reached_end``; the task,
``hunter_env/task/trot.py``). ``--json`` prints one JSON object.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

from hunter_env import loop
from hunter_env.control.gait import ControlSwitches, GaitParams
from hunter_env.sim.simulation import HunterSim, SimConfig
from hunter_env.task.trot import FELL, TrotTask
from hunter_env.world.courses import names as course_names


def run(sim: HunterSim, task: TrotTask, seconds: float, viewer=None) -> dict:
    """Step ``sim`` (``task`` listening) for up to ``seconds`` of simulated time from its
    current state; the summary dict of the demo."""
    wall0 = time.perf_counter()
    n = int(round(seconds / sim.config.control_dt))
    if viewer is None:
        event = loop.run(sim, n, task)
    else:
        event = None
        for _ in range(n):
            event = loop.run(sim, 1, task)
            if not viewer.is_running() or event is not None:
                break
            viewer.sync()
            time.sleep(max(0.0, sim.config.control_dt - 0.001))
    wall = time.perf_counter() - wall0
    score = task.breakdown()
    distance = task.distance(sim)
    return {
        "course": sim.course.name,
        "mass_kg": round(sim.total_mass, 4),
        "distance_m": round(distance, 4),
        "reached_end": task.reached_end(sim),
        "fell": event == FELL,
        # the measured maxima: on a fall the score reads P, R, Y at their limits (Eq (4) reading)
        "max_roll_deg": round(score["max_roll_deg"], 3),
        "max_pitch_deg": round(score["max_pitch_deg"], 3),
        "max_yaw_deg": round(score["max_yaw_deg"], 3),
        "mean_speed_m_s": round(distance / max(sim.time, 1e-9), 4),
        "no_slip_speed_m_s": round(sim.params.no_slip_speed_m_s, 4),
        "S_t": round(score["S_t"], 4),
        "sim_seconds": round(sim.time, 3),
        "wall_seconds": round(wall, 3),
        "warnings": sim.warning_count(),
        "sim_unstable": sim.unstable,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m hunter_env.tools.demo",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--course", default="slope1", choices=course_names())
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--no-impedance", action="store_true")
    ap.add_argument("--no-position-control", action="store_true")
    ap.add_argument("--no-variable-impedance", action="store_true")
    ap.add_argument("--no-slope-recognition", action="store_true")
    ap.add_argument("--viewer", action="store_true", help="watch in the MuJoCo viewer")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args(argv)
    if not (math.isfinite(args.seconds) and args.seconds > 0):
        ap.error(f"--seconds must be a positive number, got {args.seconds}")

    switches = ControlSwitches(
        impedance=not args.no_impedance,
        position_control=not args.no_position_control,
        variable_impedance=not args.no_variable_impedance,
        slope_recognition=not args.no_slope_recognition,
    )
    sim = HunterSim(SimConfig(course=args.course, switches=switches), GaitParams())
    task = TrotTask()
    sim.add_listener(task)
    task.initialize_episode(sim)
    if args.viewer:
        import mujoco.viewer

        with mujoco.viewer.launch_passive(sim.model, sim.data) as viewer:
            summary = run(sim, task, args.seconds, viewer)
    else:
        summary = run(sim, task, args.seconds)

    if args.json:
        print(json.dumps(summary))
    else:
        width = max(len(k) for k in summary)
        for key, value in summary.items():
            print(f"{key:<{width}}  {value}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
