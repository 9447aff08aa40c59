"""A finished run to one MCAP file at a chosen rate (:func:`write_run`; the file:
``docs/mcap.md``)."""

from __future__ import annotations

import itertools
import math
import os
from collections.abc import Mapping, Sequence

import numpy as np
import numpy.typing as npt
import trimesh

from analytic.core.bounds import check_samples
from analytic.core.errors import ParameterError
from analytic.core.params import VehicleParams
from mecanum_mj.log.channels import ChannelLayout
from mecanum_mj.log.images import ImageRecord
from mecanum_mj.log.layout import ROW
from mecanum_mj.log.live import LiveServer
from mecanum_mj.log.signals import SignalSeries
from mecanum_mj.log.writer import Compression, McapRunWriter
from mecanum_mj.records import Track, resample


def log_grid(tracks: Sequence[Track], rate_hz: float) -> np.ndarray:
    """The logging times of a run: ``t_k = t_0 + k / rate_hz`` over the span common to all
    ``tracks``, shape (N,) [s] (every logged output of a run shares them).

    Raises:
      ParameterError: no tracks, a rate that is not a finite number > 0, time spans that
        do not overlap, or more samples than :mod:`analytic.core.bounds` allows.
    """
    if not tracks:
        raise ParameterError("tracks", tracks, "needs at least one track")
    if not (isinstance(rate_hz, int | float) and math.isfinite(rate_hz) and rate_hz > 0):
        raise ParameterError("rate_hz", rate_hz, "must be a finite number > 0 [Hz]")
    t0 = max(track.t[0] for track in tracks)
    t1 = min(track.t[-1] for track in tracks)
    if t1 < t0:
        raise ParameterError("tracks", (t0, t1), "the tracks' time spans do not overlap")
    check_samples("rate_hz", rate_hz, t1 - t0, rate_hz)
    n = math.floor((t1 - t0) * rate_hz + 1e-9) + 1
    return np.asarray(t0 + np.arange(n) / rate_hz)


def write_run(
    path: str | os.PathLike[str],
    tracks: Sequence[Track],
    *,
    params: VehicleParams,
    meshes: Mapping[str, trimesh.Trimesh] | None = None,
    metadata: Mapping[str, str] | None = None,
    errors: Mapping[str, tuple[npt.ArrayLike, str]] | None = None,
    rate_hz: float = 100.0,
    images: Sequence[ImageRecord] = (),
    layout: ChannelLayout | str = ChannelLayout.PER_MODEL,
    compression: Compression | str = Compression.ZSTD,
    phases: Sequence[tuple[float, str]] = (),
    signals: Sequence[SignalSeries] = (),
    live: LiveServer | None = None,
    reference: Track | None = None,
) -> str:
    """Log a finished comparison to one MCAP file at a chosen rate.

    Every track is linearly resampled (:func:`mecanum_mj.records.resample`) onto
    :func:`log_grid`, ``t_k = t_0 + k / rate_hz`` over the span common to all tracks;
    ``tracks[0]`` is the reference (the contact model).

    Args:
      path: Output file ending in ``.mcap``.
      tracks: One track per model, names unique.
      params: The vehicle.
      meshes: Frame suffix -> mesh, as for :class:`McapRunWriter`.
      metadata: The scenario (str -> str).
      errors: Further error signals: name -> (values on ``tracks[0].t``, shape (T,); unit).
      rate_hz: Logging rate [Hz], > 0.
      images: Rendered frames to log as ``foxglove.CompressedImage``, interleaved with the
        steps in time order (see :class:`~mecanum_mj.log.images.ImageBuffer`).
      layout: Channel layout of the per-step signals, as for :class:`McapRunWriter`.
      compression: Chunk compression, as for :class:`McapRunWriter`.
      phases: The scenario's phases as (start time [s], name), times increasing
        (:meth:`mecanum_mj.scenarios.Scenario.phase_starts`), logged on :data:`PHASE_TOPIC`.
      signals: Further typed signals (:class:`~mecanum_mj.log.signals.SignalSeries`),
        each resampled onto the grid and written at every step on its topic.
      live: Also serve the run live, as for :class:`McapRunWriter`.
      reference: A desired path (closed-loop tracking): drawn in ``/scene`` and written
        to ``/reference`` at every step, resampled like the tracks.

    Returns:
      The path written.
    """
    grid = log_grid(tracks, rate_hz)
    n = grid.size
    sampled = [resample(track, grid) for track in tracks]
    extra_units: dict[str, str] = {}
    extra_values = []
    ref_t = tracks[0].t
    for name, (values, unit) in (errors or {}).items():
        arr = np.asarray(values, dtype=float)
        if arr.shape != ref_t.shape:
            raise ParameterError(f"errors[{name!r}]", arr.shape, f"must have shape {ref_t.shape}")
        extra_units[name] = unit
        extra_values.append(np.interp(grid, ref_t, arr))
    extra_rows = (np.column_stack(extra_values).tolist() if extra_values
                  else [[] for _ in range(n)])
    starts = [start for start, _ in phases]
    if any(b <= a for a, b in itertools.pairwise(starts)):
        raise ParameterError("phases", starts, "start times must increase")
    index = np.searchsorted(np.asarray(starts, dtype=float), grid + 1e-12, side="right") - 1
    labels = [phases[i][1] if i >= 0 else None for i in index.tolist()]
    with McapRunWriter(path, models=[track.name for track in tracks], params=params,
                       meshes=meshes, metadata=metadata, extra_errors=extra_units,
                       layout=layout, compression=compression, live=live,
                       reference=None if reference is None else reference.q) as writer:
        per_model = [ROW.rows(track) for track in sampled]
        ref_rows = (resample(reference, grid).q.tolist() if reference is not None
                    else [None] * n)
        series = [(writer.signal_channel(sig.topic, sig.schema), sig.rows(grid))
                  for sig in signals]
        pending = sorted(images, key=lambda im: im.t)
        j = 0
        for k, t in enumerate(grid.tolist()):
            while j < len(pending) and pending[j].t <= t:
                im = pending[j]
                writer.add_image(im.t, im.data, im.format, topic=im.topic, frame_id=im.frame_id,
                                 camera=im.camera)
                j += 1
            # The rows are laid out already: the writer's step path without
            # write_step's per-model checks.
            writer._write_rows(t, [rows[k] for rows in per_model], extra_rows[k], labels[k],
                               ref_rows[k])
            for channel, rows in series:
                writer.write_signal(channel, t, rows[k])
        for im in pending[j:]:
            writer.add_image(im.t, im.data, im.format, topic=im.topic, frame_id=im.frame_id,
                             camera=im.camera)
    return writer.path


__all__ = ["log_grid", "write_run"]
