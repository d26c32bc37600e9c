"""The courses by name, and a course from any spec (what ``course=`` takes in ``gym.make`` and in
evolve configs): :func:`make_course`.

A spec is one of

- a name: the paper's profiles ``flat``, ``slope1``, ``slope2`` (Fig 3), or one of the other
  kinds' named courses (:data:`NAMED`): ``cross_slope``, ``stairs``, ``rough``;
- a list of segments: ``[(length_m, angle_deg), ...]``, a profile, or
  ``[(length_m, angle_deg, lateral_deg), ...]``, a cross-slope;
- a mapping with a ``kind``: ``profile`` (``segments``), ``cross_slope``
  (:mod:`~hunter_env.world.cross_slope`), ``stairs`` (:mod:`~hunter_env.world.stairs`),
  ``rough`` (:mod:`~hunter_env.world.rough`);
- a :class:`~hunter_env.world.ground.Course`, taken as it is.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping
from typing import Any

from hunter_env.world.cross_slope import CrossSlopeCourse
from hunter_env.world.ground import MAX_PIECES, Course
from hunter_env.world.profile import PROFILES, ProfileCourse, check_base
from hunter_env.world.rough import RoughCourse
from hunter_env.world.stairs import StairsCourse

#: the named courses of the kinds beyond the paper's profiles, as specs
NAMED: dict[str, dict[str, Any]] = {
    "cross_slope": {"kind": "cross_slope", "lateral_deg": 10.0, "base": "flat"},
    "stairs": {"kind": "stairs", "rise_m": 0.05, "run_m": 0.3, "count": 4, "down": True},
    "rough": {"kind": "rough", "amplitude_m": 0.02, "wavelength_m": 0.5, "base": "flat"},
}
#: the kinds a mapping may name
KINDS = ("profile", "cross_slope", "stairs", "rough")


def names() -> list[str]:
    """Every named course."""
    return sorted([*PROFILES, *NAMED])


def _from_mapping(spec: Mapping[str, Any]) -> Course:
    kind = spec.get("kind")
    if kind not in KINDS:
        raise ValueError(f"a course mapping needs a kind, one of {list(KINDS)}; got {kind!r}")
    if kind == "profile":
        return ProfileCourse(spec.get("segments", ()))
    if kind == "cross_slope":
        if "segments" in spec:
            extra = sorted(set(spec) - {"kind", "segments"})
            if extra:
                raise ValueError(f"cross_slope course: with segments, no other keys ({extra})")
            return CrossSlopeCourse(spec["segments"])
        extra = sorted(set(spec) - {"kind", "lateral_deg", "base"})
        if extra or "lateral_deg" not in spec:
            raise ValueError(
                "cross_slope course: give segments [(length_m, angle_deg, lateral_deg), ...], "
                f"or lateral_deg and a base profile (default flat); got keys {sorted(spec)}"
            )
        base = spec.get("base", "flat")
        return CrossSlopeCourse.over(base, spec["lateral_deg"], check_base(base))
    if kind == "stairs":
        return StairsCourse(dict(spec))
    return RoughCourse(dict(spec))


def make_course(spec: Any) -> Course:
    """The course of ``spec`` (see the module docstring); ValueError saying what is allowed."""
    if isinstance(spec, Course):
        return spec
    if isinstance(spec, str):
        if spec in PROFILES:
            return ProfileCourse.named(spec)
        if spec in NAMED:
            course = _from_mapping(NAMED[spec])
            course.name = spec
            return course
        raise ValueError(
            f"unknown course {spec!r}; named courses are {names()}, or pass a list of "
            "(length_m, angle_deg) segments or a mapping with a kind"
        )
    if isinstance(spec, Mapping):
        return _from_mapping(spec)
    if isinstance(spec, bytes) or not isinstance(spec, Iterable):
        raise ValueError(
            f"a course is a name, a list of (length_m, angle_deg) segments or a mapping with a "
            f"kind; got {spec!r}"
        )
    segments = list(itertools.islice(spec, MAX_PIECES + 1))  # a longer list is refused
    widths = {len(s) for s in segments if isinstance(s, (list, tuple))}
    if widths == {3}:
        return CrossSlopeCourse(segments)
    return ProfileCourse(segments)
