"""The MuJoCo vehicle: its settings, geometry, element names and the ``MjSpec`` builder.

The settings' choices (:class:`~mecanum_mj.model.params.Collision`,
:class:`~mecanum_mj.model.params.Solver`, ...) are string enums: a field takes the enum or
its name."""

from mecanum_mj.model.params import (
    COLLISION_OPTIONS,
    MAX_TORQUE,
    BuildParams,
    ContactParams,
    ContactPreset,
    ContactSoftness,
    SolverParams,
)
from mecanum_mj.model.spec import build_model, build_spec

__all__ = [
    "COLLISION_OPTIONS",
    "MAX_TORQUE",
    "BuildParams",
    "ContactParams",
    "ContactPreset",
    "ContactSoftness",
    "SolverParams",
    "build_model",
    "build_spec",
]
