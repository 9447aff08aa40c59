"""Frames of a recorded run: the offscreen renderer, the frame times, and the generalised
positions of a run placed by joint name.

A run is rendered (:func:`mecanum_mj.render.stream.render_frames`) from the contact model's
recorded generalised positions ``qpos`` (so
chassis, wheels and every roller sit exactly where the simulation had them), with an
optional translucent *ghost* of a reduced-model :class:`~mecanum_mj.records.Track` placed
on the scene's mocap ghost body (:func:`mecanum_mj.render.scene.add_ghost`), so the two
models can be compared by eye. Rendering is headless over EGL (or OSMesa), chosen when the
first renderer is created (:mod:`mecanum_mj.render.gl`).
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import math
from collections.abc import Callable, Iterator, Sequence

import mujoco
import numpy as np
import numpy.typing as npt

from analytic.core.errors import ParameterError, SimulationError, check_range
from mecanum_mj.log.images import CameraView
from mecanum_mj.model import names
from mecanum_mj.records import Track, quat_yaw, resample
from mecanum_mj.render import gl
from mecanum_mj.render.options import RenderOptions
from mecanum_mj.render.overlay import LegendEntry, draw_overlay, overlay_lines
from mecanum_mj.render.scene import camera_names

Frame = tuple[float, np.ndarray]
"""One rendered frame: (time [s], RGB image of shape (H, W, 3), uint8)."""


def _body_id(model: mujoco.MjModel, name: str) -> int:
    return int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name))


def _camera_id(model: mujoco.MjModel, options: RenderOptions) -> int:
    """Id of ``options.camera``, or a ParameterError listing the model's cameras."""
    cameras = camera_names(model)
    if options.camera not in cameras:
        raise ParameterError("camera", options.camera,
                             f"must be one of the model's cameras {cameras}")
    return cameras.index(options.camera)


def _ghost_mocap(model: mujoco.MjModel, options: RenderOptions) -> int:
    """Mocap index of the ghost body ``options.ghost_body``, -1 if the model has none."""
    ghost = _body_id(model, options.ghost_body)
    return int(model.body_mocapid[ghost]) if ghost >= 0 else -1


def ghost_pose(model: mujoco.MjModel, options: RenderOptions, track: Track, t: npt.ArrayLike
               ) -> tuple[np.ndarray, np.ndarray]:
    """Ghost positions (N, 3) [m] and quaternions (N, 4, w first) at times ``t`` (N,).

    A planar track is lifted to the height of the model's ghost body (0 without one).
    """
    ghost = _body_id(model, options.ghost_body)
    z = float(model.body_pos[ghost, 2]) if ghost >= 0 else 0.0
    return resample(track, np.atleast_1d(np.asarray(t, dtype=float))).planar_pose3d(z)


def _with_buffer(model: mujoco.MjModel, width: int, height: int) -> mujoco.MjModel:
    """The model itself, or a copy whose offscreen buffer holds a width x height image."""
    glob = model.vis.global_
    if width <= glob.offwidth and height <= glob.offheight:
        return model
    bigger = copy.copy(model)
    bigger.vis.global_.offwidth = max(width, glob.offwidth)
    bigger.vis.global_.offheight = max(height, glob.offheight)
    return bigger


def _material_rgb(model: mujoco.MjModel, geom: str, material: str | None
                  ) -> tuple[float, float, float] | None:
    """RGB of ``material`` if the model has it, else of the material of ``geom`` (or the
    geom's own colour); None when the model has neither."""
    mid = int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_MATERIAL, material)) if material \
        else -1
    if mid < 0:
        gid = int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, geom))
        if gid < 0:
            return None
        mid = int(model.geom_matid[gid])
        if mid < 0:
            return tuple(float(c) for c in model.geom_rgba[gid, :3])  # type: ignore[return-value]
    return tuple(float(c) for c in model.mat_rgba[mid, :3])  # type: ignore[return-value]


class FrameRenderer:
    """An offscreen renderer bound to one model and one set of options.

    Use as a context manager (it owns a GL context). ``scene_option`` is the
    ``mujoco.MjvOption`` used for every frame (e.g. ``geomgroup`` to hide groups).

    Raises:
      ParameterError: unknown camera (the message lists the valid ones), or a ghost
        requested but the ghost body is missing or not a mocap body.
      GLBackendError: no headless GL backend (says what to install).
    """

    def __init__(self, model: mujoco.MjModel, options: RenderOptions | None = None) -> None:
        self.options = options = options or RenderOptions()
        self._renderer: mujoco.Renderer | None = None
        self._camera = _camera_id(model, options)
        self.model = _with_buffer(model, options.width, options.height)
        self.data = mujoco.MjData(self.model)
        self.scene_option = mujoco.MjvOption()
        self._ghost_mocap = _ghost_mocap(self.model, options)
        self._chassis = _body_id(self.model, options.chassis_body)
        self._contact_rgb = _material_rgb(self.model, names.CHASSIS_GEOM, None)
        self._ghost_rgb = _material_rgb(self.model, names.GHOST_CHASSIS_GEOM,
                                        names.GHOST_EDGE_MATERIAL)
        with gl.headless_context() as backend:
            try:
                self._renderer = mujoco.Renderer(self.model, options.height, options.width)
            except Exception as exc:
                raise gl.GLBackendError(
                    f"could not create a {options.width}x{options.height} offscreen renderer "
                    f"with the {backend!r} GL backend: {exc}; {gl.INSTALL_HINT}") from exc
        flags = self._renderer.scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = options.shadows
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = options.reflections
        flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = True
        self._flags = flags.copy()
        # The very first frame of a new GL context differs from later renders of the same
        # state in the last bit of some pixels; render and drop it, so that equal states
        # give bit-identical images from the first frame on.
        self.render(self.model.qpos0)

    @property
    def has_ghost(self) -> bool:
        """Whether the model carries a mocap ghost body of the configured name."""
        return self._ghost_mocap >= 0

    def ghost_pose(self, track: Track, t: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Ghost positions (N, 3) [m] and quaternions (N, 4, w first) at times ``t`` (N,).

        A planar track is lifted to the ghost body's height in the model (:func:`ghost_pose`).
        """
        return ghost_pose(self.model, self.options, track, t)

    def render(self, qpos: npt.ArrayLike, *, ghost: tuple[npt.ArrayLike, npt.ArrayLike]
               | None = None, time: float | None = None, ghost_name: str | None = None,
               notes: Sequence[str] = ()) -> np.ndarray:
        """Render one state.

        Args:
          qpos: Generalised positions, shape (nq,).
          ghost: Ghost (position (3,) [m], quaternion (4,)), or None to park it out of
            sight below the floor.
          time: Simulated time [s] for the overlay (no overlay text when None).
          ghost_name: The form the ghost shows, named in the overlay.
          notes: Further overlay lines (:func:`~mecanum_mj.render.overlay.overlay_lines`).

        Returns:
          RGB image, shape (height, width, 3), uint8.
        """
        if self._renderer is None:
            raise ParameterError("renderer", "closed", "create a new FrameRenderer")
        model, data = self.model, self.data
        data.qpos[:] = np.asarray(qpos, dtype=float)
        if self._ghost_mocap >= 0:
            if ghost is None or not self.options.ghost:
                data.mocap_pos[self._ghost_mocap] = (0.0, 0.0, -100.0)
                data.mocap_quat[self._ghost_mocap] = (1.0, 0.0, 0.0, 0.0)
            else:
                data.mocap_pos[self._ghost_mocap] = np.asarray(ghost[0], dtype=float)
                data.mocap_quat[self._ghost_mocap] = np.asarray(ghost[1], dtype=float)
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        mujoco.mj_camlight(model, data)
        np.copyto(self._renderer.scene.flags, self._flags)
        self._renderer.update_scene(data, camera=self._camera, scene_option=self.scene_option)
        image = self._renderer.render()
        if self.options.overlay and time is not None:
            drawn = ghost is not None and self.options.ghost and self._ghost_mocap >= 0
            image = draw_overlay(image, self._overlay_lines(time, ghost is not None,
                                                            ghost_name, notes),
                                 self._legend(drawn, ghost_name))
        return image

    def _legend(self, ghost_drawn: bool, ghost_name: str | None) -> list[LegendEntry]:
        """The colour key: the contact model's vehicle, and the ghost when it is drawn."""
        entries = []
        if self._contact_rgb is not None:
            entries.append(LegendEntry("contact model", self._contact_rgb))
        if ghost_drawn and self._ghost_rgb is not None:
            entries.append(LegendEntry(f"ghost: {ghost_name or 'model'}", self._ghost_rgb,
                                       outline=True))
        return entries

    def _overlay_lines(self, time: float, with_ghost: bool, ghost_name: str | None,
                       notes: Sequence[str]) -> list[str]:
        error = None
        if with_ghost and self.options.ghost and self._ghost_mocap >= 0 and self._chassis >= 0:
            here = self.data.xpos[self._chassis]
            there = self.data.mocap_pos[self._ghost_mocap]
            dpos = math.hypot(there[0] - here[0], there[1] - here[1])
            dyaw = quat_yaw(self.data.mocap_quat[self._ghost_mocap]) - quat_yaw(
                self.data.xquat[self._chassis])
            error = (dpos, dyaw)
        return overlay_lines(time, self.options.camera, error, ghost_name=ghost_name,
                             notes=notes)

    def close(self) -> None:
        """Free the GL context (idempotent)."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __enter__(self) -> FrameRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        with contextlib.suppress(Exception):
            self.close()


def frame_times(t: npt.ArrayLike, fps: float) -> np.ndarray:
    """Frame times t[0] + k / fps that lie within [t[0], t[-1]], shape (N,) [s]."""
    t = np.asarray(t, dtype=float)
    check_range("fps", fps, 0.0, math.inf, low_open=True, high_open=True, unit="frames/s")
    # A frame at the last sample survives rounding of k / fps by up to 1e-9 s.
    count = math.floor((t[-1] - t[0]) * fps + 1e-9) + 1
    return t[0] + np.arange(count) / fps


def qpos_from_run(model: mujoco.MjModel, pos: npt.ArrayLike, quat: npt.ArrayLike,
                  phi: npt.ArrayLike, roller_angle: npt.ArrayLike | None = None) -> np.ndarray:
    """Full generalised positions of the vehicle from a recorded run, by joint name.

    Everything else (e.g. the ghost, which is a mocap body) keeps ``model.qpos0``.

    Args:
      model: The vehicle scene (joints named as in :mod:`mecanum_mj.model.names`).
      pos: Chassis frame origin G in {I}, shape (T, 3) [m].
      quat: Chassis orientation (w, x, y, z), shape (T, 4).
      phi: Wheel hinge angles, shape (T, 4) [rad], wheels in the seed's order 1..4.
      roller_angle: Roller hinge angles, shape (T, 4, n) [rad]; None leaves them at 0.

    Returns:
      qpos, shape (T, nq), for :func:`render_frames` (a ``sim.ContactRun`` has every
      argument as an attribute of the same name).
    """
    pos = np.asarray(pos, dtype=float)
    count = pos.shape[0] if pos.ndim == 2 else 0
    quat = np.asarray(quat, dtype=float)
    phi = np.asarray(phi, dtype=float)
    for name, arr, shape in (("pos", pos, (count, 3)), ("quat", quat, (count, 4)),
                             ("phi", phi, (count, len(names.WHEEL_NAMES)))):
        if arr.shape != shape or count < 1:
            raise ParameterError(name, arr.shape, f"must have shape {shape} with T >= 1")

    def adr(joint: str) -> int:
        jid = int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint))
        if jid < 0:
            raise ParameterError("model", joint, "the model has no joint of this name; "
                                 "render the vehicle scene built by mecanum_mj.model")
        return int(model.jnt_qposadr[jid])

    qpos = np.tile(model.qpos0, (count, 1))
    root = adr(names.ROOT_JOINT)
    qpos[:, root:root + 3] = pos
    qpos[:, root + 3:root + 7] = quat
    for i, wheel in enumerate(names.WHEEL_NAMES):
        qpos[:, adr(names.wheel_joint(wheel))] = phi[:, i]
    if roller_angle is not None:
        rollers = np.asarray(roller_angle, dtype=float)
        if rollers.ndim != 3 or rollers.shape[:2] != (count, len(names.WHEEL_NAMES)):
            raise ParameterError("roller_angle", rollers.shape,
                                 f"must have shape ({count}, {len(names.WHEEL_NAMES)}, n)")
        for i, wheel in enumerate(names.WHEEL_NAMES):
            for k in range(rollers.shape[2]):
                qpos[:, adr(names.roller_joint(wheel, k))] = rollers[:, i, k]
    return qpos


def _check_run(model: mujoco.MjModel, qpos: npt.ArrayLike, t: npt.ArrayLike
               ) -> tuple[np.ndarray, np.ndarray]:
    qpos = np.asarray(qpos, dtype=float)
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 1:
        raise ParameterError("t", t.shape, "must be a 1-D array of at least one time [s]")
    if not np.all(np.isfinite(t)) or (t.size > 1 and np.any(np.diff(t) <= 0)):
        raise ParameterError("t", "not finite and strictly increasing",
                             "times must be finite and increase strictly")
    if qpos.shape != (t.size, model.nq):
        raise ParameterError("qpos", qpos.shape, f"must have shape ({t.size}, {model.nq}) = "
                             "(len(t), model.nq)")
    bad = np.flatnonzero(~np.all(np.isfinite(qpos), axis=1))
    if bad.size:
        k = int(bad[0])
        column = int(np.flatnonzero(~np.isfinite(qpos[k]))[0])
        joint = int(model.dof_jntid[min(column, model.nv - 1)]) if model.nv else -1
        where = model.joint(joint).name if joint >= 0 else f"qpos[{column}]"
        raise SimulationError(f"qpos is not finite at t = {t[k]:g} s (sample {k}, "
                              f"qpos[{column}], near joint {where!r})")
    return qpos, t


@dataclasses.dataclass(frozen=True)
class FrameInputs:
    """What every frame of a run shows, fixed before the first is rendered, so that frames
    are the same images however they are split among renderers.

    Attributes:
      times: Frame times, shape (N,) [s].
      qpos: The recorded state each frame shows, shape (N, nq).
      ghost_pos: Ghost positions, shape (N, 3) [m], or None for no ghost.
      ghost_quat: Ghost orientations (w first), shape (N, 4), or None.
      ghost_name: The form the ghost shows, named in the overlay.
      notes: Further overlay lines of each frame, N tuples of lines.
    """

    times: np.ndarray
    qpos: np.ndarray
    ghost_pos: np.ndarray | None
    ghost_quat: np.ndarray | None
    ghost_name: str | None
    notes: tuple[tuple[str, ...], ...]

    def __len__(self) -> int:
        return int(self.times.size)

    def part(self, start: int, stop: int) -> FrameInputs:
        """Frames ``start`` to ``stop`` (exclusive)."""
        cut = slice(start, stop)
        return FrameInputs(
            self.times[cut], self.qpos[cut],
            None if self.ghost_pos is None else self.ghost_pos[cut],
            None if self.ghost_quat is None else self.ghost_quat[cut], self.ghost_name,
            self.notes[cut])


def render_inputs(renderer: FrameRenderer, inputs: FrameInputs) -> Iterator[Frame]:
    """Render ``inputs`` in order with one renderer, lazily."""
    for k, time in enumerate(inputs.times):
        ghost = None
        if inputs.ghost_pos is not None and inputs.ghost_quat is not None:
            ghost = (inputs.ghost_pos[k], inputs.ghost_quat[k])
        yield float(time), renderer.render(inputs.qpos[k], ghost=ghost, time=float(time),
                                           ghost_name=inputs.ghost_name,
                                           notes=inputs.notes[k])


def frame_inputs(model: mujoco.MjModel, qpos: npt.ArrayLike, t: npt.ArrayLike,
                 ghost_track: Track | None, options: RenderOptions,
                 notes: Callable[[float], Sequence[str]] | None = None) -> FrameInputs:
    """What each frame of a recorded run at ``options.fps`` shows: the recorded sample at or
    just before the frame time (a state the simulation really had, so roller angles are
    exact), the ghost track linearly interpolated to it, the overlay's notes.

    Args:
      model: Compiled scene whose ``nq`` matches ``qpos``.
      qpos: Recorded generalised positions, shape (T, nq).
      t: Their times, shape (T,) [s], strictly increasing.
      ghost_track: Reduced-model track for the ghost, or None for no ghost.
      options: Rate, camera and ghost options.
      notes: Time [s] -> further overlay lines at that time.

    Raises:
      ParameterError: bad shapes, unknown camera, or a ghost track for a model without a
        mocap ghost body.
      SimulationError: non-finite qpos (says when and which joint).
    """
    qpos, t = _check_run(model, qpos, t)
    _camera_id(model, options)
    if ghost_track is not None and options.ghost and _ghost_mocap(model, options) < 0:
        raise ParameterError("ghost_track", ghost_track.name,
                             f"the model has no mocap body {options.ghost_body!r}; build the "
                             "scene with the ghost or pass ghost_track=None")
    times = frame_times(t, options.fps)
    samples = np.clip(np.searchsorted(t, times + 1e-12, side="right") - 1, 0, t.size - 1)
    ghost_pos = ghost_quat = None
    if ghost_track is not None and options.ghost:
        ghost_pos, ghost_quat = ghost_pose(model, options, ghost_track, times)
    return FrameInputs(times, qpos[samples], ghost_pos, ghost_quat,
                       ghost_track.name if ghost_track is not None else None,
                       tuple(tuple(notes(float(time))) if notes is not None else ()
                             for time in times))


def camera_views(model: mujoco.MjModel, qpos: npt.ArrayLike, t: npt.ArrayLike,
                 times: npt.ArrayLike, options: RenderOptions | None = None
                 ) -> list[CameraView]:
    """The pose and intrinsics of ``options.camera`` at each of ``times``, for the frames
    :func:`render_frames` draws there (same recorded sample: at or just before each time).

    The optical frame is MuJoCo's camera frame (x right, y up, looking along -z) turned half
    a turn about its x axis: q_opt = q_cam q_x(pi).

    Args:
      model: The rendered scene.
      qpos: Recorded generalised positions, shape (T, nq).
      t: Their times, shape (T,) [s].
      times: Frame times, shape (N,) [s].
      options: Camera name and image size.

    Returns:
      One :class:`~mecanum_mj.log.images.CameraView` per time.
    """
    options = options or RenderOptions()
    qpos, t = _check_run(model, qpos, t)
    cam = _camera_id(model, options)
    frame_t = np.atleast_1d(np.asarray(times, dtype=float))
    samples = np.clip(np.searchsorted(t, frame_t + 1e-12, side="right") - 1, 0, t.size - 1)
    data = mujoco.MjData(model)
    flip = np.array([0.0, 1.0, 0.0, 0.0])
    fovy = math.radians(float(model.cam_fovy[cam]))
    views = []
    for sample in samples.tolist():
        data.qpos[:] = qpos[sample]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        mujoco.mj_camlight(model, data)
        q_cam = np.zeros(4)
        mujoco.mju_mat2Quat(q_cam, data.cam_xmat[cam])
        q_opt = np.zeros(4)
        mujoco.mju_mulQuat(q_opt, q_cam, flip)
        views.append(CameraView(position=tuple(data.cam_xpos[cam].tolist()),
                                orientation=tuple(q_opt.tolist()), width=options.width,
                                height=options.height, fovy=fovy))
    return views
