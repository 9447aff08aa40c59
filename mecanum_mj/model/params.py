"""Settings of the MuJoCo contact model that are not the vehicle's physics.

The vehicle itself (masses, inertias, wheel and roller geometry) is
``analytic.VehicleParams``, shared with the reduced model. :class:`ContactParams` holds what
only the contact model has, in three parts, each a frozen dataclass of its own:

- :class:`ContactSoftness`: how the rollers meet the floor (collision shape, friction,
  ``solref``, ``solimp``, roller hinge damping);
- :class:`SolverParams`: how MuJoCo integrates (timestep, integrator, constraint solver);
- :class:`BuildParams`: how the model is built and started (roller phases, the sizes of
  purely visual parts, mesh resolution, settling time).

The defaults are the ``reference`` preset (:class:`ContactPreset`, :meth:`ContactParams.preset`):
the ``fast`` preset is the same contact at a larger timestep (:data:`PRESET_TIMESTEP`).

Field names are unique across the three parts, so a flat name (``damping``, ``timestep``,
``roller_phase``) identifies one field: :meth:`ContactParams.replace` and the sweeps'
``contact.<field>`` keys use that.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from collections.abc import Mapping
from typing import Any

import mujoco

from analytic.core.errors import (
    ParameterError,
    check_integer,
    check_positive,
    check_range,
    keywords_checked,
)

MAX_TORQUE = 20.0
"""Largest wheel torque [N m]: the motors' ``ctrlrange`` and the most a scenario accepts;
ten times what a wheel can pass to the floor at friction 1 (mu m g r / 4, about 2 N m for
this vehicle); beyond it the wheels only spin."""


class Collision(enum.StrEnum):
    """Roller collision shapes (``mecanum_mj.model.geometry``).

    - ``ellipsoid_fit``: an ellipsoid of revolution whose two semi-axes minimise the wheel
      envelope's worst radius error against the exact profile (one contact per roller).
    - ``ellipsoid``: an ellipsoid matching the exact profile's radius and curvature at the
      roller's middle.
    - ``mesh``: the exact-profile mesh itself (MuJoCo collides its convex hull; up to three
      contacts per roller at different radii).
    - ``sphere``: a sphere of the roller's mid radius at the roller centre.
    """

    ELLIPSOID_FIT = "ellipsoid_fit"
    ELLIPSOID = "ellipsoid"
    MESH = "mesh"
    SPHERE = "sphere"


class SolrefForm(enum.StrEnum):
    """How ``solref`` is given to MuJoCo: ``direct`` = (-stiffness, -damping), which sets the
    contact's stiffness and damping independently; ``timeconst`` = (timeconst, dampratio),
    where stiffness = 1 / (dmax^2 timeconst^2 dampratio^2) rises as the damping ratio
    falls."""

    DIRECT = "direct"
    TIMECONST = "timeconst"


class _MujocoChoice(enum.StrEnum):
    """A choice that stands for the MuJoCo enum member of the same name
    (:data:`_MUJOCO_ENUMS` gives the enum and its prefix)."""

    @property
    def mujoco(self) -> Any:
        """The MuJoCo enum value (``mujoco.mjtIntegrator.mjINT_EULER`` for ``euler``)."""
        kind, prefix = _MUJOCO_ENUMS[type(self).__name__]
        return getattr(kind, prefix + self.name)


class Integrator(_MujocoChoice):
    """MuJoCo's integrators (``mjtIntegrator``)."""

    EULER = "euler"
    IMPLICIT = "implicit"
    IMPLICITFAST = "implicitfast"
    RK4 = "rk4"


class Solver(_MujocoChoice):
    """MuJoCo's constraint solvers (``mjtSolver``)."""

    NEWTON = "newton"
    CG = "cg"
    PGS = "pgs"


class Jacobian(_MujocoChoice):
    """Constraint Jacobian layout (``mjtJacobian``)."""

    SPARSE = "sparse"
    DENSE = "dense"
    AUTO = "auto"


class Cone(_MujocoChoice):
    """Friction cone (``mjtCone``)."""

    PYRAMIDAL = "pyramidal"
    ELLIPTIC = "elliptic"


_MUJOCO_ENUMS: Mapping[str, tuple[Any, str]] = {
    "Integrator": (mujoco.mjtIntegrator, "mjINT_"),
    "Solver": (mujoco.mjtSolver, "mjSOL_"),
    "Jacobian": (mujoco.mjtJacobian, "mjJAC_"),
    "Cone": (mujoco.mjtCone, "mjCONE_"),
}


class ContactPreset(enum.StrEnum):
    """Named contact-model settings of stated accuracy (:meth:`ContactParams.preset`):
    ``reference``, the converged one; ``fast``, the same contact at an 8x larger step."""

    REFERENCE = "reference"
    FAST = "fast"


class RollerPhase(enum.StrEnum):
    """Roller phase of the four wheels: ``in_phase``, a roller at the bottom of every wheel
    at phi = 0; ``random``, each wheel's roller ring turned by a random offset."""

    IN_PHASE = "in_phase"
    RANDOM = "random"


COLLISION_OPTIONS = tuple(c.value for c in Collision)
"""The names of :class:`Collision`, for command-line choices."""

PRESET_OPTIONS = tuple(p.value for p in ContactPreset)
"""The names of :class:`ContactPreset`, for command-line choices."""


def _enum(cls: type[enum.StrEnum], name: str, value: object) -> Any:
    """``value`` as a member of ``cls`` (a member or its name), else a ParameterError."""
    try:
        return cls(value)  # type: ignore[arg-type]
    except ValueError:
        valid = ", ".join(repr(m.value) for m in cls)
        raise ParameterError(name, value, f"must be one of {valid}") from None


def _floats(name: str, value: object, count: int, what: str) -> tuple[float, ...]:
    """``value`` as a tuple of ``count`` finite floats, else a ParameterError."""
    try:
        out = tuple(float(v) for v in value)  # type: ignore[attr-defined]
    except (TypeError, ValueError):
        raise ParameterError(name, value, f"needs {count} numbers ({what})") from None
    if len(out) != count or not all(math.isfinite(v) for v in out):
        raise ParameterError(name, value, f"needs {count} finite numbers ({what})")
    return out


@dataclasses.dataclass(frozen=True)
class ContactSoftness:
    """How the rollers meet the floor (or any other surface), validated on construction.

    Attributes:
      collision: Roller collision shape (:class:`Collision`).
      friction: Sliding friction coefficient of the rollers on any surface: the roller geoms'
        priority (``mecanum_mj.model.spec.ROLLER_PRIORITY``) makes their friction, condim,
        ``solref`` and ``solimp`` those of every roller contact, whatever the other geom's.
      solref_form: Which of (stiffness, damping) or (timeconst, dampratio) builds
        ``solref`` (:class:`SolrefForm`).
      stiffness: Contact stiffness of the direct ``solref`` form [1/s^2] (reference
        acceleration per metre of penetration). 2550 is the stiffness of the time-constant
        form at timeconst 0.02 s, dampratio 1, dmax 0.99.
      damping: Contact damping of the direct ``solref`` form [1/s]; critical is
        2 sqrt(stiffness) = 101. 10: with the rising ``solimp`` below and the elliptic cone
        at impratio 100 it gives the least hand-over loss without bouncing. The earlier
        default (20, pyramidal, solimp 0.99) lost 1.35 % (N) and 3.1 % (N at 0.2 N m) of
        motor work at 0.5 ms against 0.97 % and 1.5 % now.
      timeconst: Contact time constant of ``solref`` [s] (``solref_form="timeconst"``);
        MuJoCo needs it >= 2 timesteps (checked by :class:`ContactParams`).
        With ``dampratio`` and ``solimp`` it sets the contact's rolling resistance
        (coast-down, per wheel, forward at 1 / 0.3 m/s, 2 ms): 0.01 s 2.5 / 0.8 mN m,
        0.02 s 7.2 / 5.1 mN m, 0.04 s 8.9 / 19 mN m.
      dampratio: Contact damping ratio of ``solref`` (1 = critical). Measured rolling
        resistance (as above): 0.25: 3.8 / 1.4, 0.5: 8.2 / 1.6, 1: 7.2 / 5.1,
        2: 6.9 / 13 mN m; below 1 the normal load chatters (contact lost in 10-24 % of
        samples).
      solimp: MuJoCo ``solimp`` (dmin, dmax, width [m], midpoint, power). The impedance
        rises from d = 0.5 at first touch to 0.99 at 0.3 mm of penetration, so an incoming
        roller takes its load gradually at the hand-over instead of all at once; a constant
        d = 0.99 throws the load onto it at first touch. MuJoCo's (0.9, 0.95) make the
        contact so soft that its rolling resistance costs 5.5 % of forward speed at
        0.5 N m.
      roller_damping: Viscous damping of each roller hinge [N m s/rad]; 0 = free rollers.
    """

    collision: Collision = Collision.ELLIPSOID_FIT
    friction: float = 1.0
    solref_form: SolrefForm = SolrefForm.DIRECT
    stiffness: float = 2550.0
    damping: float = 10.0
    timeconst: float = 0.02
    dampratio: float = 1.0
    solimp: tuple[float, float, float, float, float] = (0.5, 0.99, 0.0003, 0.5, 2.0)
    roller_damping: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "collision", _enum(Collision, "collision", self.collision))
        object.__setattr__(self, "solref_form",
                           _enum(SolrefForm, "solref_form", self.solref_form))
        for name, unit in (("friction", ""), ("stiffness", "1/s^2"), ("damping", "1/s"),
                           ("timeconst", "s"), ("dampratio", "")):
            check_positive(name, getattr(self, name), unit)
        check_range("roller_damping", self.roller_damping, 0.0, math.inf, high_open=True,
                    unit="N m s/rad")
        imp = _floats("solimp", self.solimp, 5, "dmin, dmax, width, midpoint, power")
        check_range("solimp[0]", imp[0], 0.0, 1.0, low_open=True, high_open=True)
        check_range("solimp[1]", imp[1], imp[0], 1.0, high_open=True)
        check_positive("solimp[2]", imp[2], "m")
        check_range("solimp[3]", imp[3], 0.0, 1.0, low_open=True, high_open=True)
        check_range("solimp[4]", imp[4], 1.0, math.inf, high_open=True)
        object.__setattr__(self, "solimp", imp)

    @property
    def solref(self) -> tuple[float, float]:
        """MuJoCo ``solref``: (-stiffness, -damping) or (timeconst [s], dampratio)."""
        if self.solref_form is SolrefForm.DIRECT:
            return (-self.stiffness, -self.damping)
        return (self.timeconst, self.dampratio)


MIN_TIMESTEP = 1e-5
"""Smallest contact-model timestep [s]: 40 times below the reference preset's step, where
halving the step no longer changes any Table 2 mode's velocity by 0.05 %; below it a
second of simulation costs more than 1e5 steps for no accuracy."""


@dataclasses.dataclass(frozen=True)
class SolverParams:
    """How MuJoCo integrates the contact model, validated on construction.

    Attributes:
      timestep: Integration step [s]; the default is the ``reference`` preset's
        (:data:`PRESET_TIMESTEP`), at which halving it moves no Table 2 mode's final
        velocity by more than 0.05 % (measured 0.039 %).
      integrator: :class:`Integrator`. Default Euler: the vehicle has no
        velocity-dependent force (motors are pure torque, rollers undamped by default, and
        Euler integrates joint damping implicitly anyway), so ``implicitfast`` gives the
        same trajectory (measured: 1e-12 m/s after 2 s) at 10 % more cost per step.
      solver: Constraint solver (:class:`Solver`).
      jacobian: Constraint Jacobian layout (:class:`Jacobian`).
      cone: Friction cone (:class:`Cone`). Elliptic: with ``impratio`` it makes the
        friction rows harder than the normal one (the pyramidal cone cannot).
      impratio: MuJoCo ``opt.impratio``, the ratio of the friction rows' impedance to the
        normal row's under the elliptic cone (ignored by the pyramidal one): larger makes
        the friction constraint harder than the normal one. Measured (n = 12, elliptic,
        solref (-2550, -10), 0.5 ms, 2 s from rest, 0.5 N m): contact dissipation in
        north / east / rotation 1.02 / 2.89 / 2.27 % of motor work at 10 and 0.98 / 2.85 /
        2.24 % at 100, against 1.43 / 3.29 / 2.67 % at 1; 30 and 100 give the same speeds
        (0.02 point), 300 and 10 tip rotation at 0.2 N m into intermittent roller slip
        (-5.5 % instead of -3.6 % yaw rate). Costs about 1.5x the Newton iterations at 100.
      iterations: Solver iteration cap.
      tolerance: Solver tolerance.
    """

    timestep: float = 0.00025
    integrator: Integrator = Integrator.EULER
    solver: Solver = Solver.NEWTON
    jacobian: Jacobian = Jacobian.SPARSE
    cone: Cone = Cone.ELLIPTIC
    impratio: float = 100.0
    iterations: int = 50
    tolerance: float = 1e-10

    def __post_init__(self) -> None:
        for name, cls in (("integrator", Integrator), ("solver", Solver),
                          ("jacobian", Jacobian), ("cone", Cone)):
            object.__setattr__(self, name, _enum(cls, name, getattr(self, name)))
        check_range("timestep", self.timestep, MIN_TIMESTEP, 0.01, unit="s")
        check_positive("tolerance", self.tolerance, "")
        check_positive("impratio", self.impratio, "")
        object.__setattr__(self, "iterations", check_integer("iterations", self.iterations, 1))


@dataclasses.dataclass(frozen=True)
class BuildParams:
    """How the contact model is built and started, validated on construction.

    Attributes:
      roller_phase: :class:`RollerPhase` of the four wheels.
      seed: Seed of the random roller phases.
      chassis_size: Full size of the (visual) chassis box along X_R, Y_R, Z [m].
      hub_radius: Radius of the visual hub disc [m]; must clear the rollers.
      hub_width: Axial width of the visual hub disc [m].
      roller_sections: Angular resolution of the revolved roller mesh (multiple of 4).
      profile_samples: Samples of the exact profile over half a roller.
      settle_time: Zero-torque settling before t = 0 [s] (``mecanum_mj.sim``).
    """

    roller_phase: RollerPhase = RollerPhase.IN_PHASE
    seed: int = 0
    chassis_size: tuple[float, float, float] = (0.4, 0.6, 0.08)
    hub_radius: float = 0.026
    hub_width: float = 0.03
    roller_sections: int = 32
    profile_samples: int = 12
    settle_time: float = 0.3

    def __post_init__(self) -> None:
        object.__setattr__(self, "roller_phase",
                           _enum(RollerPhase, "roller_phase", self.roller_phase))
        object.__setattr__(self, "seed", check_integer("seed", self.seed, 0))
        for name in ("hub_radius", "hub_width"):
            check_positive(name, getattr(self, name), "m")
        check_range("settle_time", self.settle_time, 0.0, 10.0, unit="s")
        size = _floats("chassis_size", self.chassis_size, 3, "x, y, z [m]")
        for i, v in enumerate(size):
            check_positive(f"chassis_size[{i}]", v, "m")
        object.__setattr__(self, "chassis_size", size)
        object.__setattr__(self, "roller_sections",
                           check_integer("roller_sections", self.roller_sections, 8))
        object.__setattr__(self, "profile_samples",
                           check_integer("profile_samples", self.profile_samples, 2))
        if self.roller_sections % 4:
            raise ParameterError("roller_sections", self.roller_sections,
                                 "must be a multiple of 4 (keeps the mesh inertia symmetric)")


_PARTS = {"softness": ContactSoftness, "solver": SolverParams, "build": BuildParams}


def _part_of_field() -> dict[str, str]:
    return {f.name: part for part, cls in _PARTS.items() for f in dataclasses.fields(cls)}


FIELD_PARTS: Mapping[str, str] = _part_of_field()
"""Flat field name -> the part (``softness``, ``solver``, ``build``) that holds it."""


@dataclasses.dataclass(frozen=True)
class ContactParams:
    """Everything the contact model needs beyond the vehicle, in three parts.

    Attributes:
      softness: How the rollers meet the floor (:class:`ContactSoftness`).
      solver: How MuJoCo integrates (:class:`SolverParams`).
      build: How the model is built and started (:class:`BuildParams`).
    """

    softness: ContactSoftness = dataclasses.field(default_factory=ContactSoftness)
    solver: SolverParams = dataclasses.field(default_factory=SolverParams)
    build: BuildParams = dataclasses.field(default_factory=BuildParams)

    def __post_init__(self) -> None:
        for name, cls in _PARTS.items():
            if not isinstance(getattr(self, name), cls):
                raise ParameterError(name, getattr(self, name), f"must be a {cls.__name__}")
        check_range("timeconst", self.softness.timeconst, 2.0 * self.solver.timestep,
                    math.inf, high_open=True, unit="s (MuJoCo needs >= 2 timesteps)")

    @classmethod
    def preset(cls, name: ContactPreset | str, **fields: object) -> ContactParams:
        """The settings of a named preset: the defaults at the preset's timestep
        (:data:`PRESET_TIMESTEP`), with further fields changed, each named flat (a
        ``timestep`` among them overrides the preset's).

        Raises:
          ParameterError: an unknown preset name or a bad override.
        """
        preset = _enum(ContactPreset, "preset", name)
        return cls.from_fields(**{"timestep": PRESET_TIMESTEP[preset], **fields})

    @classmethod
    def from_fields(cls, **fields: object) -> ContactParams:
        """The defaults with some fields changed, each named flat (``damping=10``,
        ``timestep=5e-4``, ``roller_phase="random"``)."""
        return cls().replace(**fields)

    def replace(self, **fields: object) -> ContactParams:
        """A copy with some fields changed, each named flat (validated again).

        Raises:
          ParameterError: a name that is no field of any part.
        """
        changes: dict[str, dict[str, object]] = {part: {} for part in _PARTS}
        for name, value in fields.items():
            part = FIELD_PARTS.get(name)
            if part is None:
                raise ParameterError(name, value, "is no contact-model setting; valid: "
                                     f"{', '.join(FIELD_PARTS)}")
            changes[part][name] = value
        parts = {part: dataclasses.replace(getattr(self, part), **changes[part])
                 if changes[part] else getattr(self, part) for part in _PARTS}
        return ContactParams(**parts)

    def flat(self) -> dict[str, Any]:
        """Every field by its flat name, in part order (enums as their values)."""
        out: dict[str, Any] = {}
        for part in _PARTS:
            for f in dataclasses.fields(getattr(self, part)):
                value = getattr(getattr(self, part), f.name)
                out[f.name] = value.value if isinstance(value, enum.Enum) else value
        return out


PRESET_TIMESTEP: Mapping[ContactPreset, float] = {ContactPreset.REFERENCE: 0.00025,
                                                 ContactPreset.FAST: 0.002}
"""Timestep of each preset [s]; the presets differ in nothing else (every other setting is
the dataclass default). ``reference`` is the step at which halving it changes no Table 2
mode's final velocity by more than 0.05 % (measured 0.039 %); ``fast`` is within 0.1 % of
``reference`` in every mode at 1/8 of its steps (``tools/fidelity.py``)."""

DEFAULT_PRESET = ContactPreset.REFERENCE
"""The preset the defaults equal (``ContactParams() == ContactParams.preset(DEFAULT_PRESET)``)."""


for _cls in (ContactSoftness, SolverParams, BuildParams):
    _cls.__init__ = keywords_checked(_cls.__init__)  # type: ignore[method-assign]
ContactParams.__init__ = keywords_checked(  # type: ignore[method-assign]
    ContactParams.__init__, "name single settings with ContactParams.from_fields(...)")
