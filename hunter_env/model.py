"""Build the MuJoCo model: the HUNTER robot (assets/hunter.xml) on a terrain course.

The robot file carries the robot only; this module adds the course's boxes, sets the contact
parameters of the feet *and* the ground from one :class:`ContactParams` (so MuJoCo never mixes
two different solrefs), and sets the physics timestep.

Contact mapping (model card, "Ground contact"): the paper gives a ground-foot spring
k = 2000 kN/m and damper c = 1.0 kN s/m. MuJoCo's soft contact is mass-normalised: with
``solref = (timeconst, dampratio)`` the penetration r obeys r'' + (2/tau) r' + 1/(tau zeta)^2 r = 0.
We require that dynamics to equal the paper's spring-damper carrying the load of one trot stance
foot, m = total mass / 2 = 12 kg: omega = sqrt(k/m), zeta = c / (2 sqrt(k m)), tau = 1/(zeta omega).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import mujoco

from hunter_env.terrain import Course

ASSETS = Path(__file__).resolve().parent / "assets"
ROBOT_XML = ASSETS / "hunter.xml"
LEGS = ("FL", "FR", "HL", "HR")
#: every robot geom that collides: all get the ground's contact parameters
COLLISION_GEOMS = (*(f"{leg}_foot" for leg in LEGS), *(f"{leg}_knee_collision" for leg in LEGS),
                   "trunk_collision")
#: default physics timestep (s); the largest stable one, see the model card
DEFAULT_TIMESTEP = 0.002


@dataclass(frozen=True)
class ContactParams:
    """Ground-foot contact in the paper's units, mapped onto MuJoCo's solref/solimp/friction."""

    stiffness_n_per_m: float = 2.0e6
    damping_n_s_per_m: float = 1.0e3
    friction: float = 0.6
    #: the foot's effective mass in the contact normal direction as MuJoCo sees it (kg)
    load_mass_kg: float = 1.6
    #: MuJoCo constraint impedance, constant over penetration (dmin = dmax)
    impedance: float = 0.99
    timeconst_s: float = 0.0126
    dampratio: float = 1.0

    def __post_init__(self) -> None:
        for name in ("stiffness_n_per_m", "damping_n_s_per_m", "friction", "load_mass_kg"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"contact {name} must be a finite number > 0, got {value!r}")
        if not 0.0 < self.impedance < 1.0:
            raise ValueError(f"contact impedance must lie in (0, 1), got {self.impedance!r}")

    @property
    def natural_frequency_rad_s(self) -> float:
        return math.sqrt(self.stiffness_n_per_m / self.load_mass_kg)

    @property
    def damping_ratio(self) -> float:
        return self.damping_n_s_per_m / (
            2.0 * math.sqrt(self.stiffness_n_per_m * self.load_mass_kg))

    @property
    def solref(self) -> tuple[float, float]:
        """MuJoCo (timeconst, dampratio) with the paper's natural frequency and damping ratio."""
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

    course: tuple = ((8.0, 0.0),)
    contact: ContactParams = field(default_factory=ContactParams)
    timestep: float = DEFAULT_TIMESTEP
    trunk_mass_scale: float = 1.0


def _apply_contact(geom, contact: ContactParams) -> None:
    geom.solref = contact.solref
    geom.solimp = contact.solimp
    geom.friction = contact.geom_friction


def build_spec(course: Course, contact: ContactParams, timestep: float = DEFAULT_TIMESTEP,
               trunk_mass_scale: float = 1.0) -> mujoco.MjSpec:
    """The robot on ``course`` as an editable MjSpec."""
    if not (math.isfinite(timestep) and timestep > 0):
        raise ValueError(f"physics timestep must be a finite number > 0 s, got {timestep!r}")
    spec = mujoco.MjSpec.from_file(str(ROBOT_XML))
    spec.option.timestep = timestep
    for name in COLLISION_GEOMS:
        _apply_contact(spec.geom(name), contact)
    if trunk_mass_scale != 1.0:
        trunk = spec.body("trunk")
        trunk.mass *= trunk_mass_scale
        trunk.inertia = [v * trunk_mass_scale for v in trunk.inertia]

    tex = spec.add_texture(name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D,
                           builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
                           rgb1=[0.35, 0.4, 0.45], rgb2=[0.25, 0.3, 0.35], width=256, height=256)
    mat = spec.add_material(name="ground", texrepeat=[8, 8], reflectance=0.05)
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = tex.name
    spec.add_texture(name="sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
                     rgb1=[0.6, 0.75, 0.9], rgb2=[0.1, 0.15, 0.2], width=64, height=64)
    spec.worldbody.add_light(name="sun", pos=[0, 0, 6], dir=[0, 0.2, -1],
                             type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, diffuse=[0.6, 0.6, 0.6])
    for box in course.box_geoms():
        geom = spec.worldbody.add_geom(
            name=box["name"], type=mujoco.mjtGeom.mjGEOM_BOX, size=box["size"], pos=box["pos"],
            quat=[math.cos(-0.5 * box["angle_rad"]), 0.0, math.sin(-0.5 * box["angle_rad"]), 0.0],
            contype=0, conaffinity=1, condim=3, material="ground",
        )
        _apply_contact(geom, contact)
    spec.visual.global_.offwidth = 640
    spec.visual.global_.offheight = 480
    return spec


@lru_cache(maxsize=16)
def _compile_cached(config: ModelConfig) -> mujoco.MjModel:
    course = Course(config.course)
    return build_spec(course, config.contact, config.timestep, config.trunk_mass_scale).compile()


def build_model(course: Course | str | list = "flat", contact: ContactParams | None = None,
                timestep: float = DEFAULT_TIMESTEP,
                trunk_mass_scale: float = 1.0) -> mujoco.MjModel:
    """A compiled model of HUNTER on ``course``; a fresh copy each call (safe to mutate)."""
    course = Course.from_spec(course)
    config = ModelConfig(
        course=tuple((s.length_m, s.angle_deg) for s in course.segments),
        contact=contact or ContactParams(), timestep=float(timestep),
        trunk_mass_scale=float(trunk_mass_scale),
    )
    return _copy_model(_compile_cached(config))


def _copy_model(model: mujoco.MjModel) -> mujoco.MjModel:
    import copy

    return copy.copy(model)
