"""Finished runs as a Rerun recording (``.rrd``) with ``rerun-sdk`` (the ``rerun`` extra):
:func:`write_rrd`. Its entity paths (``docs/rerun.md``), for one run:

- ``world`` (static): right-handed, z up, metres.
- ``world/<m>/chassis`` and ``world/<m>/chassis/wheel_<wheel>``: each model's chassis and
  wheel frames as ``Transform3D`` at every step, their meshes as ``Mesh3D`` (static): the
  reference solid, the other models as translucent ghosts in their colours.
- ``world/camera``: a pinhole camera following the reference's chassis (the MJCF's
  ``track`` camera: a fixed offset, a fixed orientation).
- ``plots/state/<m>/<field>``, ``plots/torques/<wheel>`` and ``plots/errors/<m>/<error>``:
  every signal of the MCAP file's ``/<m>/state``, ``/torques`` and ``/errors`` as
  ``Scalars``, one entity each.

Everything that moves is on the ``sim_time`` timeline: simulated time from the run's
start (a duration, so the viewer shows seconds from 0, not a date).
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt
import trimesh

from analytic.core.errors import ParameterError
from analytic.core.params import WHEEL_NAMES, VehicleParams
from mecanum_mj.files import PartialFile
from mecanum_mj.log.channels import ERROR_FIELDS, STATE_FIELDS
from mecanum_mj.log.frames import CHASSIS, FRAME_SUFFIXES, WORLD_FRAME
from mecanum_mj.log.poses import chassis_pose, error_columns, state_columns, wheel_rotations
from mecanum_mj.log.run import log_grid
from mecanum_mj.log.scene import mesh_rgba
from mecanum_mj.records import Track, resample

if TYPE_CHECKING:
    import rerun as rr

APPLICATION_ID = "mecanum-mj"
TIMELINE = "sim_time"
"""The timeline of every time-varying entity: simulated time [s] from the run's start."""


@dataclasses.dataclass(frozen=True)
class FollowCamera:
    """A camera at a fixed offset from the reference's chassis, turned a fixed way (the
    MJCF's ``track`` camera, mode ``trackcom``).

    Attributes:
      offset: Camera position minus the chassis position, in ``world``, shape (3,) [m].
      orientation: Orientation (w, x, y, z) of its optical frame in ``world``: x right,
        y down, z along the view (Rerun's default camera convention).
      fovy: Vertical field of view [rad], in (0, pi).
      width, height: Image size [px].
    """

    offset: Sequence[float]
    orientation: Sequence[float]
    fovy: float
    width: int = 640
    height: int = 480

    def __post_init__(self) -> None:
        if len(self.offset) != 3 or len(self.orientation) != 4:
            raise ParameterError("offset, orientation", (self.offset, self.orientation),
                                 "need 3 and 4 numbers")
        if not 0.0 < self.fovy < math.pi:
            raise ParameterError("fovy", self.fovy, "must be in (0, pi) [rad]")


@dataclasses.dataclass(frozen=True)
class RrdRun:
    """One run for :func:`write_rrd`.

    Attributes:
      name: The run's name (the scenario): the scope of its entities when a file holds
        several runs.
      tracks: One track per model, the reference (the contact model) first; names unique,
        each an entity path part.
      params: The vehicle (wheel positions, the wheel radius as a planar model's height).
      meshes: Frame suffix -> mesh in that frame (as for the MCAP writer), drawn for every
        model; empty: no meshes.
      errors: Further error signals: name -> (values on ``tracks[0].t``, shape (T,); unit).
      camera: The camera; None: none.
    """

    name: str
    tracks: Sequence[Track]
    params: VehicleParams
    meshes: Mapping[str, trimesh.Trimesh] = dataclasses.field(default_factory=dict)
    errors: Mapping[str, tuple[npt.ArrayLike, str]] = dataclasses.field(default_factory=dict)
    camera: FollowCamera | None = None

    def __post_init__(self) -> None:
        models = [track.name for track in self.tracks]
        if not models:
            raise ParameterError("tracks", models, "needs at least one track")
        if len(set(models)) != len(models):
            raise ParameterError("tracks", models, "names must be unique")
        for key in self.meshes:
            if key not in FRAME_SUFFIXES:
                raise ParameterError("meshes", key, f"keys must be among {FRAME_SUFFIXES}")
        for key, (values, _unit) in self.errors.items():
            shape = np.shape(values)
            if shape != self.tracks[0].t.shape:
                raise ParameterError(f"errors[{key!r}]", shape,
                                     f"must have shape {self.tracks[0].t.shape}")


def entity(*parts: str) -> str:
    """An entity path of its parts; empty parts (no scope) are left out."""
    return "/".join(part for part in parts if part)


def state_path(model: str, field: str, scope: str = "") -> str:
    """The entity of one field of a model's state."""
    return entity("plots", scope, "state", model, field)


def error_path(model: str, field: str, scope: str = "") -> str:
    """The entity of one error of a model against the reference; a further error signal
    has its name as ``model`` and no ``field``."""
    return entity("plots", scope, "errors", model, field)


def torque_path(wheel: str, scope: str = "") -> str:
    """The entity of the reference's torque on one wheel."""
    return entity("plots", scope, "torques", wheel)


def frame_path(model: str, suffix: str, scope: str = "") -> str:
    """The entity of a model's chassis (``suffix`` ``chassis``) or wheel frame."""
    chassis = entity(WORLD_FRAME, scope, model, CHASSIS)
    return chassis if suffix == CHASSIS else entity(chassis, suffix)


def camera_path(scope: str = "") -> str:
    """The entity of the camera."""
    return entity(WORLD_FRAME, scope, "camera")


def _xyzw(wxyz: np.ndarray) -> np.ndarray:
    return np.asarray(wxyz, dtype=float)[..., [1, 2, 3, 0]]


def _log_run(rec: rr.RecordingStream, run: RrdRun, rate_hz: float, scope: str) -> None:
    """Log one run's entities (module docstring) under ``scope``."""
    import rerun as rr

    grid = log_grid(run.tracks, rate_hz)
    sampled = [resample(track, grid) for track in run.tracks]
    models = [track.name for track in sampled]
    params = run.params
    times = [rr.TimeColumn(TIMELINE, duration=grid)]

    def scalars(path: str, values: np.ndarray) -> None:
        rec.send_columns(path, indexes=times, columns=rr.Scalars.columns(scalars=values))

    def transforms(path: str, translation: np.ndarray, quat_wxyz: np.ndarray) -> None:
        rec.send_columns(path, indexes=times, columns=rr.Transform3D.columns(
            translation=translation, quaternion=_xyzw(quat_wxyz)))

    colors = mesh_rgba(models, run.meshes)
    for model, track in zip(models, sampled, strict=True):
        for key, mesh in run.meshes.items():
            rec.log(frame_path(model, key, scope), rr.Mesh3D(
                vertex_positions=np.asarray(mesh.vertices, dtype=np.float32),
                triangle_indices=np.asarray(mesh.faces, dtype=np.uint32),
                vertex_normals=np.asarray(mesh.vertex_normals, dtype=np.float32),
                albedo_factor=colors[model, key]), static=True)
        transforms(frame_path(model, CHASSIS, scope), *chassis_pose(track, params))
        wheels = wheel_rotations(track.phi)
        for i, wheel in enumerate(WHEEL_NAMES):
            x, y = params.wheel_positions[i]
            transforms(frame_path(model, f"wheel_{wheel}", scope),
                       np.tile([x, y, 0.0], (grid.size, 1)), wheels[:, i])
        for (field, _), column in zip(STATE_FIELDS, state_columns(track, params).T,
                                      strict=True):
            scalars(state_path(model, field, scope), column)
    for i, wheel in enumerate(WHEEL_NAMES):
        scalars(torque_path(wheel, scope), sampled[0].tau[:, i])
    for track in sampled[1:]:
        for (field, _), column in zip(ERROR_FIELDS, error_columns(track, sampled[0]).T,
                                      strict=True):
            scalars(error_path(track.name, field, scope), column)
    t_ref = run.tracks[0].t
    for key, (values, _unit) in run.errors.items():
        scalars(error_path(key, "", scope), np.interp(grid, t_ref, np.asarray(values, float)))
    if run.camera is not None:
        camera = run.camera
        rec.log(camera_path(scope), rr.Pinhole(
            fov_y=camera.fovy, aspect_ratio=camera.width / camera.height,
            width=camera.width, height=camera.height), static=True)
        pos, _ = chassis_pose(sampled[0], params)
        transforms(camera_path(scope), pos + np.asarray(camera.offset, dtype=float),
                   np.tile(np.asarray(camera.orientation, dtype=float), (grid.size, 1)))


def write_rrd(path: str | os.PathLike[str], runs: Sequence[RrdRun], *,
              rate_hz: float = 100.0) -> str:
    """Write finished runs as one Rerun recording, atomically
    (:class:`~mecanum_mj.files.PartialFile`).

    One run's entities are at the paths of the module docstring; with several runs, each
    run's are scoped by its name: ``world/<run>/<m>/chassis``, ``plots/<run>/state/...``.

    Args:
      path: Output file, ending in ``.rrd``.
      runs: The runs, names unique.
      rate_hz: Rate of the transforms and scalars [Hz] (the MCAP file's times,
        :func:`~mecanum_mj.log.run.log_grid`).

    Returns:
      The path written.
    """
    import rerun as rr

    if not os.fspath(path).endswith(".rrd"):
        raise ParameterError("path", os.fspath(path), "must end in '.rrd'")
    names = [run.name for run in runs]
    if not names or len(set(names)) != len(names):
        raise ParameterError("runs", names, "needs at least one run, names unique")
    rec = rr.RecordingStream(APPLICATION_ID)
    memory = rec.memory_recording()
    rec.send_recording_name(names[0] if len(runs) == 1 else ", ".join(names))
    rec.log(WORLD_FRAME, rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    for run in runs:
        _log_run(rec, run, rate_hz, run.name if len(runs) > 1 else "")
    rec.flush()
    with PartialFile(path) as part:
        part.temp.write_bytes(memory.drain_as_bytes())
    return os.fspath(path)


__all__ = ["APPLICATION_ID", "TIMELINE", "FollowCamera", "RrdRun", "camera_path", "entity",
           "error_path", "frame_path", "state_path", "torque_path", "write_rrd"]
