"""The ``/scene`` of a run's MCAP file: every model's meshes, the reference solid and the
others as ghosts, and a desired path as a line on the floor (``docs/mcap.md``)."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
import trimesh
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate

from mecanum_mj import style
from mecanum_mj.log import wire
from mecanum_mj.log.frames import CHASSIS, WORLD_FRAME

REFERENCE_LINE_WIDTH = 0.01
"""Width of the desired path's line in ``/scene`` [m]."""
REFERENCE_LINE_HEIGHT = 0.001
"""Height of that line above the floor [m]: on it, without z-fighting."""


def set_time(stamp: Any, ns: int) -> None:
    """Set a ``google.protobuf.Timestamp`` to ``ns`` [ns]."""
    stamp.seconds, stamp.nanos = divmod(ns, 1_000_000_000)


def mesh_rgba(models: Sequence[str], keys: Iterable[str]) -> dict[tuple[str, str], style.RGBA]:
    """The colour of every model's mesh of each frame suffix in ``keys``: the reference (the
    first model) solid, the others translucent ghosts in their colours."""
    colors = style.model_colors(models)
    suffixes = list(keys)
    out = {}
    for index, model in enumerate(models):
        for key in suffixes:
            if index == 0:
                out[model, key] = style.SOLID_CHASSIS if key == CHASSIS else style.SOLID_WHEEL
            else:
                out[model, key] = (*colors[model], style.GHOST_ALPHA)
    return out


def scene_update(models: Sequence[str], meshes: Mapping[str, trimesh.Trimesh],
                 reference_path: np.ndarray | None, ns: int) -> bytes:
    """The ``foxglove.SceneUpdate`` of the meshes of every model, each mesh converted to a
    primitive once, and of the desired path.

    Args:
      models: Model names, the reference (drawn solid) first.
      meshes: Frame suffix -> mesh in that frame, drawn in every model's frame.
      reference_path: Desired poses (x, y, theta), shape (N, 3), drawn as a line strip in
        ``world``; None: none.
      ns: The message's time [ns].
    """
    prims = {key: wire.triangles(mesh) for key, mesh in meshes.items()}
    rgba_of = mesh_rgba(models, meshes)
    update = SceneUpdate()
    for model in models:
        for key, prim in prims.items():
            entity = update.entities.add()
            set_time(entity.timestamp, ns)
            entity.frame_id = f"{model}/{key}"
            entity.id = f"{model}/{key}"
            entity.frame_locked = True
            tri = entity.triangles.add()
            tri.CopyFrom(prim)
            tri.color.r, tri.color.g, tri.color.b, tri.color.a = rgba_of[model, key]
    if reference_path is not None:
        entity = update.entities.add()
        set_time(entity.timestamp, ns)
        entity.frame_id = WORLD_FRAME
        entity.id = "reference/path"
        line = entity.lines.add()
        line.type = line.LINE_STRIP
        line.thickness = REFERENCE_LINE_WIDTH
        line.pose.orientation.w = 1.0
        for x, y, _ in reference_path.tolist():
            point = line.points.add()
            point.x, point.y, point.z = x, y, REFERENCE_LINE_HEIGHT
        line.color.r, line.color.g, line.color.b, line.color.a = style.REFERENCE_LINE
    return update.SerializeToString()


__all__ = ["REFERENCE_LINE_HEIGHT", "REFERENCE_LINE_WIDTH", "mesh_rgba", "scene_update",
           "set_time"]
