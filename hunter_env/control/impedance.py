"""The admittance (impedance) module of Fig 8, Eq (5), and the variable impedance of Eq (10).

Input: the contact force f on a foot (N); output: a position offset delta (m) that is added to
the desired foot position before inverse kinematics. One filter state per foot, integrated with
semi-implicit Euler at the control rate. The functions are compiled (``compiled/jit.py``) and
take floats or arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hunter_env.compiled import fastmath as fm
from hunter_env.compiled.jit import jit


@jit
def critical_damping(mass_kg, stiffness_n_per_m):
    """B = 2 sqrt(M K), the critical damping used throughout the paper (Sec III.A, Eq (10))."""
    return 2.0 * fm.sqrt(mass_kg * stiffness_n_per_m)


@jit
def admittance_acceleration(
    force_n, delta_m, rate_m_s, mass_kg, damping_n_s_per_m, stiffness_n_per_m
):
    """Eq (5) / Eq (10): delta'' = (f - B delta' - K delta) / M."""
    return (force_n - damping_n_s_per_m * rate_m_s - stiffness_n_per_m * delta_m) / mass_kg


@jit
def admittance_step(
    delta_m, rate_m_s, force_n, dt_s, mass_kg, damping_n_s_per_m, stiffness_n_per_m
):
    """Eq (5) advanced by dt with the force held (semi-implicit Euler): the new (delta, delta')."""
    acceleration = admittance_acceleration(
        force_n, delta_m, rate_m_s, mass_kg, damping_n_s_per_m, stiffness_n_per_m
    )
    rate = rate_m_s + acceleration * dt_s
    return delta_m + rate * dt_s, rate


def critically_damped_step(t, force_n, mass_kg, stiffness_n_per_m):
    """Analytic response of Eq (5) with B = 2 sqrt(M K) to a force step at t = 0 from rest:
    delta(t) = f / K (1 - (1 + w t) exp(-w t)), w = sqrt(K / M). (For tests and docs.)"""
    w = np.sqrt(stiffness_n_per_m / mass_kg)
    return force_n / stiffness_n_per_m * (1.0 - (1.0 + w * t) * np.exp(-w * t))


def _per_foot(value, n: int) -> list:
    """A scalar repeated n times, or a length-n sequence / array, as a list of floats."""
    if isinstance(value, (int, float)):
        return [float(value)] * n
    out = value.tolist() if isinstance(value, np.ndarray) else list(value)
    if len(out) != n:
        raise ValueError(f"expected {n} values (one per foot), got {len(out)}")
    return out


class AdmittanceFilter:
    """State (delta, delta') of Eq (5) for n feet; M, B, K may be per foot or shared.

    The state is one (2, n) array, row 0 delta (m), row 1 delta' (m/s): its own, or ``state``,
    a view into the controller's state that the control step advances
    (:func:`admittance_step` on each entry); ``delta`` and ``rate`` give copies.
    """

    def __init__(self, n: int = 4, state: np.ndarray | None = None) -> None:
        self._state = np.zeros((2, n)) if state is None else state
        if self._state.shape != (2, n):
            raise ValueError(f"state must have shape (2, {n}), got {self._state.shape}")

    @property
    def delta(self) -> np.ndarray:
        """Position offsets delta (m)."""
        return self._state[0].copy()

    @property
    def rate(self) -> np.ndarray:
        """Their rates delta' (m/s)."""
        return self._state[1].copy()

    def reset(self) -> None:
        self._state[:] = 0.0

    def step(
        self, force_n, dt_s: float, mass_kg, damping_n_s_per_m, stiffness_n_per_m
    ) -> list[float]:
        """Advance by dt with the force held (semi-implicit Euler); returns delta (m) as a list."""
        n = self._state.shape[1]
        f = _per_foot(force_n, n)
        m = _per_foot(mass_kg, n)
        b = _per_foot(damping_n_s_per_m, n)
        k = _per_foot(stiffness_n_per_m, n)
        delta, rate = self._state
        for i in range(n):
            delta[i], rate[i] = admittance_step(
                float(delta[i]), float(rate[i]), f[i], dt_s, m[i], b[i], k[i]
            )
        return delta.tolist()


@jit
def impedance_level(yaw_rad, roll_rad, yaw_ref_rad, yaw_step_rad, roll_ref_rad, levels):
    """The state index i of Eq (10) (Fig 12): 0 while |yaw| <= yaw_ref, then 1 plus one per
    further yaw_step of yaw error, one more for a roll beyond roll_ref that leans to the side the
    yaw turns toward (yaw and roll of opposite signs), at most ``levels``."""
    err = abs(yaw_rad) - yaw_ref_rad
    if err <= 0.0:
        return 0
    i = 1 + int(err // yaw_step_rad)
    if abs(roll_rad) > roll_ref_rad and yaw_rad * roll_rad < 0.0:
        i += 1
    return min(i, levels)


@jit
def leg_stiffness(stiffness_n_per_m, kappa_step_n_per_m, level, yaw_rad, side):
    """Eq (10): K_i = K + kappa_i on the left legs (side +1) and K - kappa_i on the right legs
    (side -1) for yaw > 0, mirrored for yaw < 0; kappa_i = level * kappa_step (N/m)."""
    kappa = math.copysign(kappa_step_n_per_m * level, yaw_rad)
    return stiffness_n_per_m + kappa * side


@dataclass(frozen=True)
class VariableImpedance:
    """Fig 12 / Eq (10): stiffness K_i = K +- kappa_i when yaw (and roll) exceed their references.

    ``kappa_step`` (100 N/m) and ``levels`` (4) give kappa_i in {100, 200, 300, 400} N/m. The level
    i is 1 when |yaw| exceeds ``yaw_ref_rad`` and rises by one per further ``yaw_step_rad`` of yaw
    error; a roll beyond ``roll_ref_rad`` that leans to the side the yaw turns toward (the paper:
    yaw > 0 goes with roll < 0 on a slope) adds one more level, capped at ``levels``.

    Sign: yaw > 0 means the nose has turned left. The left legs get K + kappa_i, the right legs
    K - kappa_i (mirrored for yaw < 0). A stiffer stance leg yields less under load, so it keeps its
    foot lower and takes more of the trunk's weight and traction: the stiffer side pushes harder,
    which turns the nose back toward the right, and it lifts the side that the roll lowers.
    """

    yaw_ref_rad: float = np.deg2rad(2.0)
    yaw_step_rad: float = np.deg2rad(2.0)
    roll_ref_rad: float = np.deg2rad(2.0)
    kappa_step_n_per_m: float = 100.0
    levels: int = 4
    #: Sec III.C's thrust: each side's stride l_f (1 +- gain yaw), capped at +-max_fraction
    #: (:func:`hunter_env.control.trajectory.thrust_stride`); 0 switches it off
    thrust_gain_per_rad: float = 4.0
    thrust_max_fraction: float = 0.3

    def level(self, yaw_rad: float, roll_rad: float) -> int:
        """The state index i of Eq (10): 0 (nominal) to ``levels`` (:func:`impedance_level`)."""
        return impedance_level(
            yaw_rad, roll_rad, self.yaw_ref_rad, self.yaw_step_rad, self.roll_ref_rad, self.levels
        )

    def stiffness(
        self,
        stiffness_n_per_m: float,
        yaw_rad: float,
        roll_rad: float,
        side,
        level: int | None = None,
    ):
        """Eq (10): per-leg K_i; ``side`` is +1 for left legs and -1 for right legs (an array
        gives an array, a list of floats a list). ``level``: :meth:`level`, if already known."""
        if level is None:
            level = self.level(yaw_rad, roll_rad)
        if isinstance(side, np.ndarray):
            return leg_stiffness(stiffness_n_per_m, self.kappa_step_n_per_m, level, yaw_rad, side)
        return [
            leg_stiffness(stiffness_n_per_m, self.kappa_step_n_per_m, level, yaw_rad, s)
            for s in side
        ]
