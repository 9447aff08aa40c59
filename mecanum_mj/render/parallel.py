"""Frames of a run rendered by worker processes, each with its own GL context, delivered in
frame order.

The frames are split into ranges of :data:`RANGE_FRAMES`; the pool's workers render ranges
as they come free, at most two ranges per worker ahead of the one the caller waits for, so
memory stays bounded (about ``2 * workers * RANGE_FRAMES`` images) however slowly the caller
encodes. Each worker builds one :class:`~mecanum_mj.render.frames.FrameRenderer` of the
model, which drops the first frame of its new context. A frame's last bits also depend on
the frame rendered just before it (measured: the same state after a distant one differs in
half the pixel values by up to 9 levels, after itself or a neighbouring frame not at all),
so a worker renders the frame before its range first and drops it: every image is then the
one a single renderer gives (tested byte for byte).

Workers are forked from this process while it has opened no GL display or context (the
command line's case: it renders only there), and started with ``spawn``, a fresh
interpreter, once it has (a GL driver's threads and locks do not survive ``fork``): forking
costs milliseconds, a spawned worker imports the package again (seconds on a loaded
machine). They die with this
process and leave Ctrl-C to it (:func:`mecanum_mj.lifecycle.worker_init`); an error or an
interrupt while the frames are consumed kills them (:func:`mecanum_mj.lifecycle.kill_workers`).
"""

from __future__ import annotations

import collections
import concurrent.futures
import multiprocessing
import os
from collections.abc import Iterator

import mujoco
import numpy as np

from analytic.core.errors import SimulationError
from mecanum_mj.lifecycle import kill_workers, worker_init
from mecanum_mj.render import gl
from mecanum_mj.render.frames import Frame, FrameInputs, FrameRenderer, render_inputs
from mecanum_mj.render.gl import GLBackendError
from mecanum_mj.render.options import RenderOptions

RANGE_FRAMES = 8
"""Frames a worker renders per task: large enough that sending the images back (0.9 MB a
frame at 640 x 480) costs little next to rendering them, small enough to keep both workers
busy to the end of the run."""
AHEAD = 2
"""Ranges per worker submitted beyond the one being delivered."""

_RENDERER: FrameRenderer | GLBackendError | None = None
"""This worker's renderer (one per worker process, made by :func:`_start`), or why it could
not be opened."""


def _start(parent: int, model: mujoco.MjModel, options: RenderOptions) -> None:
    """Initialiser of a render worker: die with ``parent``, open this process's renderer
    (a failure is kept, to be raised by the first task: an initialiser's own exception would
    only break the pool)."""
    global _RENDERER
    worker_init(parent)
    try:
        _RENDERER = FrameRenderer(model, options)
    except GLBackendError as exc:
        _RENDERER = exc


def _render_range(inputs: FrameInputs, lead: int) -> np.ndarray:
    """Images of ``inputs`` after the first ``lead`` (0 or 1: the frame before the range,
    rendered so that the range's first frame follows what it follows in a single renderer),
    shape (N - lead, H, W, 3) uint8, rendered by this worker."""
    if isinstance(_RENDERER, GLBackendError):
        raise _RENDERER
    assert _RENDERER is not None, "render worker without a renderer"
    images = [image for _, image in render_inputs(_RENDERER, inputs)]
    return np.stack(images[lead:])


def _submit(pool: concurrent.futures.ProcessPoolExecutor, inputs: FrameInputs, start: int
            ) -> concurrent.futures.Future[np.ndarray]:
    """Start rendering the range of frames from ``start``, led by the frame before it."""
    lead = 1 if start > 0 else 0
    return pool.submit(_render_range, inputs.part(start - lead, start + RANGE_FRAMES), lead)


def start_method() -> str:
    """``fork`` while this process has opened no GL display or context
    (:func:`mecanum_mj.render.gl.opened`), else ``spawn``."""
    return "spawn" if os.name != "posix" or gl.opened() else "fork"


def render_in_workers(model: mujoco.MjModel, options: RenderOptions, inputs: FrameInputs,
                      workers: int, *, method: str | None = None) -> Iterator[Frame]:
    """The frames of ``inputs``, rendered by ``workers`` processes, lazily and in order: the
    workers start with the first frame asked for and stop after the last (or on an error, an
    interrupt, or when the caller closes the iterator).

    Args:
      model, options: The scene and how to render it, as for ``FrameRenderer``.
      inputs: What each frame shows.
      workers: Worker processes (>= 1).
      method: multiprocessing start method; None: :func:`start_method`.

    Raises:
      SimulationError: (while iterating) a worker process died.
      GLBackendError: (while iterating) a worker could not open its renderer.
    """
    count = len(inputs)
    starts = range(0, count, RANGE_FRAMES)
    pool = concurrent.futures.ProcessPoolExecutor(
        workers, mp_context=multiprocessing.get_context(method or start_method()),
        initializer=_start,
        initargs=(os.getpid(), model, options))
    finished = False
    try:
        pending: collections.deque[tuple[int, concurrent.futures.Future[np.ndarray]]] = (
            collections.deque())
        queue = iter(starts)
        for start in queue:
            pending.append((start, _submit(pool, inputs, start)))
            if len(pending) >= workers * (1 + AHEAD):
                break
        while pending:
            start, future = pending.popleft()
            try:
                images = future.result()
            except concurrent.futures.process.BrokenProcessPool as exc:
                raise SimulationError(
                    f"a render worker process died while rendering frames {start} to "
                    f"{min(start + RANGE_FRAMES, count) - 1} (t = {inputs.times[start]:g} s); "
                    "no output was written") from exc
            following = next(queue, None)
            if following is not None:
                pending.append((following, _submit(pool, inputs, following)))
            for k, image in enumerate(images):
                yield float(inputs.times[start + k]), image
        finished = True
    finally:
        if finished:
            pool.shutdown(wait=True)
        else:
            kill_workers(pool)
