"""Build the MuJoCo model: the HUNTER robot (assets/hunter.xml) on a terrain course.

The robot file carries the robot only; this module adds the course's boxes, sets the contact
parameters of the feet *and* the ground from one :class:`ContactParams` (so MuJoCo never mixes
two different solrefs), and sets the physics timestep.

Contact mapping, docs/model_studies.md "Ground contact":
the paper gives a ground-foot spring k = 2000 kN/m and damper c = 1.0 kN s/m. MuJoCo's soft
contact is mass-normalised, so k cannot be entered in N/m; we choose solref's time constant so
that the *static* stiffness a standing foot shows (load / penetration) equals the paper's spring,
and use critical damping (dampratio 1), because the paper's damper on a trot stance load (damping
ratio 0.10) makes the feet bounce and the trot fall in MuJoCo.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import mujoco

from hunter_env import _validate as check
from hunter_env.names import LEGS
from hunter_env.world.courses import make_course
from hunter_env.world.ground import Course

ASSETS = Path(__file__).resolve().parent.parent / "assets"
ROBOT_XML = ASSETS / "hunter.xml"
#: the robot on a flat floor, with the scene's look; the courses replace its floor
SCENE_XML = ASSETS / "scene.xml"
#: every robot geom that collides: all get the ground's contact parameters
COLLISION_GEOMS = (
    *(f"{leg}_foot" for leg in LEGS),
    *(f"{leg}_knee_collision" for leg in LEGS),
    "trunk_collision",
)
#: default physics timestep (s); the largest stable one: hunter_env/assets/README.md "Timesteps"
DEFAULT_TIMESTEP = 0.002


#: the paper's ground contact (Sec II.C): spring, damper and the dynamic friction (its static
#: 0.9 has no counterpart: MuJoCo has one Coulomb coefficient)
PAPER_GROUND_STIFFNESS_N_PER_M = 2.0e6
PAPER_GROUND_DAMPING_N_S_PER_M = 1.0e3
PAPER_DYNAMIC_FRICTION = 0.6
#: MuJoCo's static contact stiffness for solref = (tau, 1) and constant impedance d, measured on
#: HUNTER's standing feet: C(d) / tau^2 with C(0.99) = 315.3 N s^2/m (tests re-measure it; with
#: an underdamped contact the standing feet keep bouncing and there is no static value to match).
#: For another d we scale C by (1 - 0.99) 0.99^2 / ((1 - d) d^2), the soft constraint's static
#: compliance; measured, that is 8 % stiff at d = 0.95.
STATIC_STIFFNESS_CONSTANT_N_S2_PER_M = 315.3
_CALIBRATION_IMPEDANCE = 0.99


def paper_damping_ratio(load_mass_kg: float = 12.0) -> float:
    """The damping ratio of the paper's spring and damper carrying ``load_mass_kg`` (default:
    the load of one foot in a trot stance, half of 24 kg): c / (2 sqrt(k m)) = 0.10."""
    return PAPER_GROUND_DAMPING_N_S_PER_M / (
        2.0 * math.sqrt(PAPER_GROUND_STIFFNESS_N_PER_M * load_mass_kg)
    )


@dataclass(frozen=True)
class ContactParams:
    """Ground contact, mapped onto MuJoCo's solref/solimp/friction
    (docs/model_studies.md "Ground contact").

    ``stiffness_n_per_m`` is the *static* stiffness the contact shows under load (default: the
    paper's 2000 kN/m spring); ``dampratio`` is MuJoCo's damping ratio of the penetration
    dynamics (default 1, critical; the paper's damper would be 0.10: hunter_env/assets/README.md
    "Deviations");
    ``friction`` the one Coulomb coefficient (default: the paper's dynamic 0.6). The solref time
    constant follows from the stiffness: tau = sqrt(C / k).
    """

    stiffness_n_per_m: float = PAPER_GROUND_STIFFNESS_N_PER_M
    dampratio: float = 1.0
    friction: float = PAPER_DYNAMIC_FRICTION
    #: MuJoCo constraint impedance, constant over penetration (dmin = dmax)
    impedance: float = _CALIBRATION_IMPEDANCE

    def __post_init__(self) -> None:
        for name in ("stiffness_n_per_m", "dampratio", "friction"):
            check.number("contact", name, getattr(self, name), strict=True)
        if not 0.0 < self.impedance < 1.0:
            raise ValueError(f"contact impedance must lie in (0, 1), got {self.impedance!r}")

    @property
    def timeconst_s(self) -> float:
        """solref[0]: the time constant giving ``stiffness_n_per_m`` statically at this
        ``impedance``."""
        d, d0 = self.impedance, _CALIBRATION_IMPEDANCE
        c = STATIC_STIFFNESS_CONSTANT_N_S2_PER_M * ((1.0 - d0) * d0 * d0) / ((1.0 - d) * d * d)
        return math.sqrt(c / self.stiffness_n_per_m)

    @property
    def solref(self) -> tuple[float, float]:
        """MuJoCo (timeconst, dampratio)."""
        return (self.timeconst_s, self.dampratio)

    @property
    def solimp(self) -> tuple[float, float, float, float, float]:
        return (self.impedance, self.impedance, 0.001, 0.5, 2.0)

    @property
    def geom_friction(self) -> tuple[float, float, float]:
        return (self.friction, 0.005, 0.0001)


@dataclass(frozen=True)
class ModelConfig:
    """Everything that changes the compiled MuJoCo model."""

    course: Course
    contact: ContactParams = field(default_factory=ContactParams)
    timestep: float = DEFAULT_TIMESTEP
    trunk_mass_scale: float = 1.0


def _apply_contact(geom, contact: ContactParams) -> None:
    geom.solref = contact.solref
    geom.solimp = contact.solimp
    geom.friction = contact.geom_friction


def build_spec(
    course: Course,
    contact: ContactParams,
    timestep: float = DEFAULT_TIMESTEP,
    trunk_mass_scale: float = 1.0,
) -> mujoco.MjSpec:
    """The robot on ``course`` as an editable MjSpec: scene.xml (the robot and the scene's look:
    sky, light, the ground's material) with the course's ground in place of its floor."""
    if not (math.isfinite(timestep) and timestep > 0):
        raise ValueError(f"physics timestep must be a finite number > 0 s, got {timestep!r}")
    spec = mujoco.MjSpec.from_file(str(SCENE_XML))
    spec.delete(spec.geom("floor"))
    spec.option.timestep = timestep
    for name in COLLISION_GEOMS:
        _apply_contact(spec.geom(name), contact)
    if trunk_mass_scale != 1.0:
        trunk = spec.body("trunk")
        trunk.mass *= trunk_mass_scale
        trunk.inertia = [v * trunk_mass_scale for v in trunk.inertia]

    for g in course.geoms():
        add_ground_geom(spec, g, contact)
    return spec


def add_ground_geom(spec: mujoco.MjSpec, g: dict, contact: ContactParams) -> None:
    """One of a course's ground geoms (:meth:`hunter_env.world.ground.Course.geoms`) into
    ``spec``: a box (its top face's pose), a convex mesh (its corners in world coordinates) or a
    heightfield (its node heights in [0, 1] over its range), with the ground's contact and look;
    the ground collides with the robot, not with itself."""
    common = {"name": g["name"], "contype": 0, "conaffinity": 1, "condim": 3, "material": "ground"}
    if g["type"] == "box":
        half = -0.5 * g["angle_rad"]
        geom = spec.worldbody.add_geom(
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=g["size"],
            pos=g["pos"],
            quat=[math.cos(half), 0.0, math.sin(half), 0.0],
            **common,
        )
    elif g["type"] == "mesh":
        spec.add_mesh(name=g["name"], uservert=g["vertices"].ravel().tolist())
        geom = spec.worldbody.add_geom(
            type=mujoco.mjtGeom.mjGEOM_MESH, meshname=g["name"], **common
        )
    else:
        rows, cols = g["data"].shape
        spec.add_hfield(
            name=g["name"],
            nrow=rows,
            ncol=cols,
            size=g["size"],
            userdata=g["data"].ravel().tolist(),
        )
        geom = spec.worldbody.add_geom(
            type=mujoco.mjtGeom.mjGEOM_HFIELD, hfieldname=g["name"], pos=g["pos"], **common
        )
    _apply_contact(geom, contact)


@lru_cache(maxsize=16)
def _compile_cached(config: ModelConfig) -> mujoco.MjModel:
    spec = build_spec(config.course, config.contact, config.timestep, config.trunk_mass_scale)
    return spec.compile()


def build_model(
    course: Course | str | list | dict = "flat",
    contact: ContactParams | None = None,
    timestep: float = DEFAULT_TIMESTEP,
    trunk_mass_scale: float = 1.0,
) -> mujoco.MjModel:
    """A compiled model of HUNTER on ``course`` (a Course or its spec,
    :func:`hunter_env.world.courses.make_course`); a fresh copy each call (safe to mutate)."""
    config = ModelConfig(
        course=make_course(course),
        contact=contact or ContactParams(),
        timestep=float(timestep),
        trunk_mass_scale=float(trunk_mass_scale),
    )
    return copy.copy(_compile_cached(config))  # MjModel's copy is a deep copy (mj_copyModel)
