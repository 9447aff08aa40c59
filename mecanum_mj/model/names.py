"""Names of every element of the MuJoCo vehicle, in one place.

Wheels follow the seed's numbering 1..4 (``analytic.WHEEL_NAMES``): front_right,
front_left, rear_left, rear_right. Everything else is derived from these names, so code
addresses the model by name (``model.joint(wheel_joint("front_right"))``), never by index.
"""

from __future__ import annotations

from analytic.core.params import WHEEL_NAMES

MODEL = "mecanum"
CHASSIS = "chassis"
"""Chassis body; its frame origin is the geometric centre G at wheel-axle height."""
CHASSIS_GEOM = "chassis_box"
ROOT_JOINT = "root"
"""Free joint of the chassis."""
COM_SITE = "chassis_com"
G_SITE = "chassis_centre"

FLOOR = "floor"
TRACK_CAMERA = "track"
OVERVIEW_CAMERA = "overview"
HOME_KEY = "home"

VISUAL_CLASS = "visual"
COLLISION_CLASS = "collision"
VISUAL_GROUP = 2
COLLISION_GROUP = 3

GHOST = "ghost"
"""Mocap body of the visual-only ghost (the reduced model's pose); origin at G."""
GHOST_CLASS = "ghost"
GHOST_MATERIAL = "ghost"
"""Translucent material of the ghost's faces."""
GHOST_EDGE_MATERIAL = "ghost_edge"
"""Opaque material of the ghost's outline."""
GHOST_CHASSIS_GEOM = "ghost_chassis"

ROLLER_MESH = "roller"
HUB_MESH = "hub"


def wheel_body(wheel: str) -> str:
    """Body of one wheel's hub (the wheel assembly minus its rollers)."""
    return f"{wheel}_wheel"


def wheel_joint(wheel: str) -> str:
    """Wheel hinge about the outward axle; positive clockwise looking outward."""
    return f"{wheel}_spin"


def wheel_motor(wheel: str) -> str:
    """Torque motor on the wheel hinge; ctrl in N m."""
    return f"{wheel}_motor"


def hub_geom(wheel: str) -> str:
    """Visual geom of a hub."""
    return f"{wheel}_hub"


def roller_body(wheel: str, k: int) -> str:
    """Body of roller ``k`` (0-based) of a wheel."""
    return f"{wheel}_roller_{k:02d}"


def roller_joint(wheel: str, k: int) -> str:
    """Passive hinge of roller ``k`` about its own axis."""
    return f"{roller_body(wheel, k)}_spin"


def roller_visual(wheel: str, k: int) -> str:
    """Visual geom (exact-profile mesh) of roller ``k``."""
    return f"{roller_body(wheel, k)}_visual"


def roller_collision(wheel: str, k: int) -> str:
    """Collision geom of roller ``k`` (the shape set by ``ContactParams.collision``)."""
    return f"{roller_body(wheel, k)}_collision"


def ghost_wheel_geom(wheel: str) -> str:
    """Ghost geom standing in for one wheel."""
    return f"ghost_{wheel}_wheel"


__all__ = [
    "CHASSIS",
    "CHASSIS_GEOM",
    "COLLISION_CLASS",
    "COLLISION_GROUP",
    "COM_SITE",
    "FLOOR",
    "GHOST",
    "GHOST_CHASSIS_GEOM",
    "GHOST_CLASS",
    "GHOST_EDGE_MATERIAL",
    "GHOST_MATERIAL",
    "G_SITE",
    "HOME_KEY",
    "HUB_MESH",
    "MODEL",
    "OVERVIEW_CAMERA",
    "ROLLER_MESH",
    "ROOT_JOINT",
    "TRACK_CAMERA",
    "VISUAL_CLASS",
    "VISUAL_GROUP",
    "WHEEL_NAMES",
    "ghost_wheel_geom",
    "hub_geom",
    "roller_body",
    "roller_collision",
    "roller_joint",
    "roller_visual",
    "wheel_body",
    "wheel_joint",
    "wheel_motor",
]
