"""The report's simulation experiments on the default gait, sections 3-6: the ablation (Sec
III.E), Table II's pitch (III.C), the touchdown of Fig 10 (III.B) and slope 2 (III.F)."""

from __future__ import annotations

from typing import Any

import numpy as np

from evolve.commands.plots import plot_angles, plot_xy
from evolve.paper.facts import SLOPE_RAD, TABLE2_PAPER, TABLE2_TIMES, describe_course
from evolve.paper.jobs import Job, JobRunner, Settings, pairs, summarize
from evolve.paper.report import Report, md_table
from hunter_env.control.gait import GaitParams
from hunter_env.control.kinematics import LegGeometry
from hunter_env.names import LEGS
from hunter_env.world.model import DEFAULT_TIMESTEP

#: section 3's control settings (result keys) and their ControlSwitches
ALL_CONTROLS, NO_IMPEDANCE = "all controls", "no impedance"
NO_POSITION, FIXED_IMPEDANCE = "no position controls", "fixed impedance"
ABLATION = (
    (ALL_CONTROLS, ()),
    (NO_IMPEDANCE, pairs(impedance=False)),
    (NO_POSITION, pairs(position_control=False)),
    (FIXED_IMPEDANCE, pairs(variable_impedance=False)),
)
#: section 4's ways of moving the centre point (result keys)
PITCH_ROTATION = "rotate at measured pitch (Fig 7)"
PITCH_ROTATION_FLAT = "rotate at measured pitch, no posture change"
SHARED_MOVEMENT = "shared centre-point movement (adopted)"
#: section 5's settings (result keys): the default compensation and none (beta -> infinity)
WITH_COMPENSATION = f"with compensation (beta {GaitParams().beta:g})"
WITHOUT_COMPENSATION = "without compensation"
#: Fig 10's touchdowns: the fore feet, after the start, the peak within this window
FORE_LEGS = (LEGS.index("FL"), LEGS.index("FR"))
TOUCHDOWN_AFTER_S = 3.0
TOUCHDOWN_WINDOW_S = 0.02


def exp_ablation(report: Report, settings: Settings, runner: JobRunner) -> None:
    """[III.E, Figs 13-14] the ablation on slope1."""
    jobs = [
        Job(label=name, switches=sw, seed=s, seconds=50.0, record=s == 0)
        for name, sw in ABLATION
        for s in settings.ablation_seeds
    ]
    runs = runner.run(jobs)
    results, rows = {}, []
    for name, _ in ABLATION:
        group = [r for r in runs if r["label"] == name]
        s = summarize(group)
        results[name] = s
        rows.append(
            [
                name,
                f"{s['reached_top']}/{s['runs']}",
                f"{s['reached_end']}/{s['runs']}",
                f"{s['fell']}/{s['runs']}",
                s["distance_m"],
                s["P_deg"],
                s["R_deg"],
                s["Y_deg"],
                s["slip_m_s"],
                s["S_t"],
                s["S_t_paper"],
            ]
        )
    plot_angles(
        [next(r for r in runs if r["label"] == name and r["trace"]) for name, _ in ABLATION],
        report.figure("fig14_ablation_angles.png"),
        "Fig 14: body angles on slope 1, each control switched off (seed 0)",
    )
    text = f"""## 3. Ablation on slope 1 (Sec III.E, Figs 13-14)

Default gait; {len(settings.ablation_seeds)} seed(s) per row, 50 s at most. "Reached top": the
trunk passed the end of the {
        np.degrees(SLOPE_RAD):.0f} deg segment; "reached end": 1 m onto the final flat. Slip: the
mean horizontal speed of the feet while in contact (m/s). Angles: means of the per-run maxima.
S_t under the default (monotone) reading and under the paper's literal one
(`docs/paper.md "The score (Eq 4): P, R, Y, V1, V2"`).

{
        md_table(
            [
                "controls",
                "reached top",
                "reached end",
                "fell",
                "distance (m)",
                "max |pitch|",
                "max |roll|",
                "max |yaw|",
                "slip (m/s)",
                "S_t",
                "S_t (paper reading)",
            ],
            rows,
        )
    }

![Fig 14](fig14_ablation_angles.png)

*Fig 14 (paper): body angles for each control setting (seed 0).*
"""
    report.add("ablation", text, results)


def exp_table2(report: Report, settings: Settings, runner: JobRunner) -> None:
    """[III.C, Table II] pitch at 8-10 s when rotating at the measured pitch."""
    modes = (
        (PITCH_ROTATION, pairs(rotation="pitch"), ()),
        (PITCH_ROTATION_FLAT, pairs(rotation="pitch"), pairs(position_control=False)),
        (SHARED_MOVEMENT, (), ()),
    )
    jobs = [
        Job(label=name, gait=g, switches=sw, seed=s, seconds=12.0, record=True)
        for name, g, sw in modes
        for s in settings.seeds
    ]
    runs = runner.run(jobs)
    results, rows, series = {}, [], []
    for name, _, _ in modes:
        group = [r for r in runs if r["label"] == name]
        samples = []
        for r in group:
            t = np.asarray(r["trace"]["t"])
            pitch = np.asarray(r["trace"]["pitch"])
            samples.append(
                [float(np.interp(tt, t, pitch)) if t[-1] >= tt else None for tt in TABLE2_TIMES]
            )
        means = [
            float(np.mean([s[i] for s in samples if s[i] is not None]))
            if any(s[i] is not None for s in samples)
            else None
            for i in range(len(TABLE2_TIMES))
        ]
        results[name] = {"pitch_rad": means, "per_seed": samples}
        rows.append([name, *[("-" if v is None else v) for v in means]])
        series.append((name, group[0]["trace"]["t"], np.degrees(group[0]["trace"]["pitch"])))
    rows.append(["paper (Table II)", *TABLE2_PAPER])
    plot_xy(
        series,
        report.figure("table2_pitch.png"),
        "time (s)",
        "pitch (deg)",
        f"Table II: body pitch on slope 1 (seed 0); the slope is {np.degrees(SLOPE_RAD):.0f} "
        f"deg ({SLOPE_RAD:.4f} rad)",
    )
    text = f"""## 4. Body pitch, rotating the trajectory at the measured pitch (III.C, Table II)

Body pitch (rad) at the paper's times; the slope is {SLOPE_RAD:.4f} rad ({len(settings.seeds)} \
seed(s),
mean; "-" where the run had ended). The trunk is on the slope at 8-10 s. Rotating at the
measured pitch while the legs level the trunk (Fig 2b) rotates by a small angle; without the
posture change the trunk pitches with the slope and the rotation adds to it in the body frame.

{md_table(["rotation", *[f"{t:g} s" for t in TABLE2_TIMES]], rows)}

![Table II](table2_pitch.png)

*Table II (paper): pitch over time with the two ways of moving the centre point (seed 0).*
"""
    report.add(
        "table2", text, {**results, "paper": list(TABLE2_PAPER), "times_s": list(TABLE2_TIMES)}
    )


def touchdown_stats(run: dict[str, Any], legs: tuple[int, ...] = FORE_LEGS) -> dict[str, float]:
    """Peak |x-acceleration| of the fore feet within TOUCHDOWN_WINDOW_S after each touchdown
    from TOUCHDOWN_AFTER_S on, and their slip per stance (horizontal travel in contact, m)."""
    feet = run["feet"]
    t = np.asarray(feet["t"])
    x = np.asarray(feet["x"])
    c = np.asarray(feet["contact"], dtype=bool)
    dt = float(t[1] - t[0])
    acc = np.gradient(np.gradient(x, dt, axis=0), dt, axis=0)
    peaks, slips = [], []
    window = max(1, int(round(TOUCHDOWN_WINDOW_S / dt)))
    for leg in legs:
        touch = np.flatnonzero(~c[:-1, leg] & c[1:, leg]) + 1
        lift = np.flatnonzero(c[:-1, leg] & ~c[1:, leg]) + 1
        for i in touch:
            if t[i] < TOUCHDOWN_AFTER_S:
                continue
            peaks.append(float(np.abs(acc[i : i + window, leg]).max()))
            after = lift[lift > i]
            if after.size:
                slips.append(float(abs(x[after[0], leg] - x[i, leg])))
    return {
        "touchdowns": len(peaks),
        "peak_acc_m_s2": float(np.mean(peaks)) if peaks else 0.0,
        "slip_per_stance_m": float(np.mean(slips)) if slips else 0.0,
    }


def exp_fig10(report: Report, settings: Settings, runner: JobRunner) -> None:
    """[III.B, Fig 10] foot x-acceleration at touchdown with and without height compensation."""
    modes = ((WITH_COMPENSATION, ()), (WITHOUT_COMPENSATION, pairs(beta=1e12)))
    jobs = [
        Job(label=name, gait=g, seed=s, seconds=25.0, record=s == 0, record_feet=True)
        for name, g in modes
        for s in settings.seeds
    ]
    runs = runner.run(jobs)
    results, rows = {}, []
    for name, _ in modes:
        group = [r for r in runs if r["label"] == name]
        stats = [touchdown_stats(r) for r in group]
        s = {
            "peak_acc_m_s2": float(np.mean([x["peak_acc_m_s2"] for x in stats])),
            "slip_per_stance_m": float(np.mean([x["slip_per_stance_m"] for x in stats])),
            "touchdowns": int(sum(x["touchdowns"] for x in stats)),
            "slip_m_s": float(np.mean([r["slip_m_s"] for r in group])),
            "reached_end": sum(r["reached_end"] for r in group),
            "runs": len(group),
        }
        results[name] = s
        rows.append(
            [
                name,
                s["touchdowns"],
                s["peak_acc_m_s2"],
                s["slip_per_stance_m"],
                s["slip_m_s"],
                f"{s['reached_end']}/{s['runs']}",
            ]
        )
    series = []
    for name, _ in modes:
        r = next(r for r in runs if r["label"] == name and r["trace"])
        feet = r["feet"]
        t = np.asarray(feet["t"])
        x = np.asarray(feet["x"])[:, LEGS.index("FL")]
        dt = float(t[1] - t[0])
        acc = np.gradient(np.gradient(x, dt), dt)
        keep = (t >= 6.0) & (t <= 12.0)
        series.append((name, t[keep], acc[keep]))
    plot_xy(
        series,
        report.figure("fig10_foot_acc.png"),
        "time (s)",
        "FL foot x-acceleration (m/s^2)",
        "Fig 10: fore-left foot x-acceleration through the flat-to-slope transition",
    )
    text = f"""## 5. Foot acceleration at touchdown and slip (Sec III.B, Fig 10)

Eq (7)-(8) with beta = {GaitParams().beta:g} against no compensation (beta -> infinity), slope 1,
{len(settings.seeds)} seed(s). Fore feet, every touchdown after {TOUCHDOWN_AFTER_S:g} s: the peak \
|x-acceleration|
in the {TOUCHDOWN_WINDOW_S * 1e3:.0f} ms after touchdown (second differences of the foot \
position at the {DEFAULT_TIMESTEP * 1e3:g} ms physics step)
and the horizontal travel of the foot while in contact (slip per stance).

{
        md_table(
            [
                "",
                "touchdowns",
                "peak |a_x| (m/s^2)",
                "slip per stance (m)",
                "mean slip speed (m/s)",
                "reached end",
            ],
            rows,
        )
    }

![Fig 10](fig10_foot_acc.png)

*Fig 10 (paper): foot x-acceleration with and without the height compensation (seed 0).*
"""
    report.add("fig10", text, results)


def exp_slope2(report: Report, settings: Settings, runner: JobRunner) -> None:
    """[III.F, Figs 16-18] slope 2 with all controls."""
    jobs = [
        Job(label="slope2", course="slope2", seconds=60.0, seed=s, record=s == 0)
        for s in settings.seeds
    ]
    runs = runner.run(jobs)
    s = summarize(runs)
    tr = runs[0]["trace"]
    t = np.asarray(tr["t"])
    feet = np.asarray(tr["feet"])  # (n, 4, 3), body frame
    fl, hl = LEGS.index("FL"), LEGS.index("HL")
    plot_xy(
        [
            ("FL foot z (fore, Eq 6: toward the body)", t, feet[:, fl, 2]),
            ("HL foot z", t, feet[:, hl, 2]),
            ("HL foot x - hip x (hind, Eq 9: backward)", t, feet[:, hl, 0] + LegGeometry().hip_x_m),
        ],
        report.figure("fig16_foot_trajectory.png"),
        "time (s)",
        "m (body frame)",
        "Fig 16: foot targets on slope 2 (seed 0)",
    )
    k = np.asarray(tr["stiffness"])
    plot_xy(
        [(leg, t, k[:, i]) for i, leg in enumerate(LEGS)],
        report.figure("fig17_stiffness.png"),
        "time (s)",
        "stiffness K_i (N/m)",
        "Fig 17: variable impedance on slope 2 (seed 0)",
    )
    plot_angles(
        runs[:1], report.figure("fig18_angles.png"), "Fig 18: body angles on slope 2 (seed 0)"
    )
    # the variable impedance is active where a leg's K_i differs from the gait's K
    levels = float(np.mean(np.abs(k - GaitParams().stiffness_n_per_m) > 0))
    course = describe_course("slope2")
    text = f"""## 6. Slope 2 with all controls (Sec III.F, Figs 16-18)

{course[0].upper() + course[1:]}; {s["runs"]} seed(s).
Reached the end {s["reached_end"]}/{s["runs"]}, fell {s["fell"]}/{s["runs"]}; distance
{s["distance_m"]:.2f} m; max |pitch| {s["P_deg"]:.1f}, |roll| {s["R_deg"]:.1f}, |yaw|
{s["Y_deg"]:.1f} deg; the variable impedance was active (some K_i != K) {100 * levels:.0f} % of
the time (seed 0).

![Fig 16](fig16_foot_trajectory.png)

*Fig 16 (paper): the foot trajectory's centre-point shifts, Eq (6) and Eq (9).*

![Fig 17](fig17_stiffness.png)

*Fig 17 (paper): the stiffness of each leg under variable impedance.*

![Fig 18](fig18_angles.png)

*Fig 18 (paper): body angles on slope 2.*
"""
    report.add("slope2", text, {**s, "variable_impedance_active_fraction": levels})
