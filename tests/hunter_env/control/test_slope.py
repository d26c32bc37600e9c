"""Fig 7: slope recognition from the filtered body pitch (reference pitch, recovery, hold,
refinement deadband)."""

import math

import pytest

from hunter_env.control.slope import SlopeRecognizer, low_pass_coefficient

DT = 0.01
REF = math.radians(5.0)


def feed(rec, pitch, seconds, posture=0.0, dt=DT):
    """Feed a constant pitch; the step indices (from 1) at which the target changed."""
    changes = []
    for k in range(1, int(round(seconds / dt)) + 1):
        if rec.update(pitch, posture, dt):
            changes.append(k)
    return changes


def instant(**kwargs):
    """A recognizer without the low-pass (the filtered pitch is the sample)."""
    return SlopeRecognizer(filter_time_constant_s=0.0, **kwargs)


def test_low_pass_coefficient_and_filter_response():
    assert low_pass_coefficient(0.01, 0.5) == pytest.approx(0.01 / 0.51, rel=1e-15)
    assert low_pass_coefficient(0.01, 0.0) == 1.0
    rec = SlopeRecognizer(reference_pitch_rad=1.0)  # never triggers here
    a = 0.01 / 0.51
    u = 0.3
    for n in range(1, 201):
        rec.update(u, 0.0, DT)
        assert rec.pitch_filtered == pytest.approx(u * (1 - (1 - a) ** n), rel=1e-12)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_no_trigger_below_the_reference_pitch(sign):
    rec = SlopeRecognizer()
    assert feed(rec, sign * 0.99 * REF, 30.0) == []
    assert rec.target_rad == 0.0
    assert rec.pitch_filtered == pytest.approx(sign * 0.99 * REF, rel=1e-9)  # it did settle


@pytest.mark.parametrize("pitch_deg", [15.0, -10.0])
def test_triggers_above_the_reference_with_the_filtered_pitch_as_target(pitch_deg):
    u = math.radians(pitch_deg)
    rec = SlopeRecognizer()
    a = low_pass_coefficient(DT, rec.filter_time_constant_s)
    # the filter first exceeds the reference at the smallest n with (1 - a)^n < 1 - ref / |u|
    n_star = math.floor(math.log(1 - REF / abs(u)) / math.log(1 - a)) + 1
    for k in range(1, n_star):
        assert not rec.update(u, 0.0, DT), k
    assert rec.update(u, 0.0, DT)
    assert rec.target_rad == rec.pitch_filtered  # the filtered pitch, exactly
    assert abs(rec.target_rad) > REF and math.copysign(1.0, rec.target_rad) == math.copysign(1, u)
    assert abs(rec.target_rad) - REF < abs(u) * a  # taken at the first sample past the reference


def test_recovers_to_exactly_zero_when_the_pitch_returns():
    rec = SlopeRecognizer()
    feed(rec, math.radians(15.0), 10.0)
    assert rec.target_rad == pytest.approx(math.radians(15.0), abs=math.radians(2.0))
    changes = feed(rec, 0.0, 10.0)
    assert changes and rec.target_rad == 0.0  # flat again: exactly the nominal target
    assert rec.estimate() == pytest.approx(0.0, abs=1e-6)


def test_estimate_adds_the_posture_angle():
    rec = instant()
    rec.update(0.1, 0.05, DT)
    assert rec.estimate() == pytest.approx(0.15, abs=1e-15)
    # a levelled trunk (pitch 0) on bent legs still reads as the ground angle
    rec = instant()
    assert feed(rec, 0.0, 0.5, posture=math.radians(12.0)) == [1]
    assert rec.target_rad == pytest.approx(math.radians(12.0), abs=1e-15)


def test_posture_changes_offset_by_the_pitch_are_no_change_of_ground():
    # legs straightening on a slope's far end: the trunk pitch moves by minus the posture
    # angle, so pitch + posture (the ground) stays put and so must the estimate, at every sample
    ground = math.radians(15.0)
    rec = SlopeRecognizer()
    feed(rec, ground, 10.0)  # settled on the slope with the nominal posture (to (1 - a)^1000)
    assert rec.estimate() == pytest.approx(ground, abs=1e-8)
    target = rec.target_rad
    for k in range(300):
        posture = math.radians(14.0) * 0.5 * (1 - math.cos(math.pi * min(k / 100, 1.0)))
        assert not rec.update(ground - posture, posture, DT)
        assert rec.estimate() == pytest.approx(ground, abs=1e-8)  # (pitch-only filter: 0.12 off)
    assert rec.target_rad == target


def test_min_hold_between_changes():
    rec = instant(min_hold_s=1.0)
    assert feed(rec, math.radians(10.0), DT) == [1]
    # the estimate jumps by 10 deg right away, but the next change waits for the hold
    changes = feed(rec, math.radians(20.0), 1.5)
    assert len(changes) == 1
    assert 1.0 <= changes[0] * DT <= 1.0 + DT + 1e-9
    assert rec.target_rad == pytest.approx(math.radians(20.0))
    # the hold counts from that change and applies to the recovery too
    held = 150 - changes[0]  # samples since the change
    changes = feed(rec, 0.0, 3.0)
    assert len(changes) == 1 and 1.0 <= (held + changes[0]) * DT <= 1.0 + DT + 1e-9
    assert rec.target_rad == 0.0


def test_refine_deadband_on_a_slope_and_reference_on_flat():
    rec = instant(min_hold_s=0.0)
    feed(rec, math.radians(10.0), DT)
    assert rec.target_rad == pytest.approx(math.radians(10.0))
    assert feed(rec, math.radians(11.9), 2.0) == []  # within the 2 deg deadband
    assert feed(rec, math.radians(8.1), 2.0) == []
    assert feed(rec, math.radians(12.1), DT) == [1]  # leaves it: refined to the estimate
    assert rec.target_rad == pytest.approx(math.radians(12.1))
    # on flat the band is the reference pitch (5 deg), not the deadband
    flat = instant(min_hold_s=0.0)
    assert feed(flat, math.radians(3.0), 2.0) == []
    assert flat.target_rad == 0.0


def test_close_to_level_counts_as_flat():
    rec = instant(min_hold_s=0.0)
    feed(rec, math.radians(10.0), DT)
    # leaves the 10 deg target by 6 deg, but 4 deg is within the reference: back to flat
    assert feed(rec, math.radians(4.0), DT) == [1]
    assert rec.target_rad == 0.0


def test_reset():
    rec = SlopeRecognizer()
    feed(rec, math.radians(15.0), 5.0)
    rec.reset()
    assert (rec.pitch_filtered, rec.target_rad) == (0.0, 0.0)
    # the hold is cleared too: a new slope is taken at once
    fresh = instant()
    fresh.update(math.radians(10.0), 0.0, DT)
    fresh.reset()
    assert fresh.update(math.radians(10.0), 0.0, DT)
