"""A finished run to one MCAP file at a chosen rate (:func:`write_run`; the file:
``docs/mcap.md``)."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence

import numpy as np
import numpy.typing as npt
import trimesh

from analytic.core.errors import ParameterError
from analytic.core.params import VehicleParams
from mecanum_mj.log.channels import ChannelLayout
from mecanum_mj.log.images import ImageRecord
from mecanum_mj.log.live import LiveServer
from mecanum_mj.log.signals import SignalSeries
from mecanum_mj.log.stream import RunLog, span_grid
from mecanum_mj.log.writer import Compression
from mecanum_mj.records import Track


def common_span(tracks: Sequence[Track]) -> tuple[float, float]:
    """(first, last) time [s] that all ``tracks`` cover.

    Raises:
      ParameterError: no tracks.
    """
    if not tracks:
        raise ParameterError("tracks", tracks, "needs at least one track")
    return (max(float(track.t[0]) for track in tracks),
            min(float(track.t[-1]) for track in tracks))


def log_grid(tracks: Sequence[Track], rate_hz: float) -> np.ndarray:
    """The logging times of a run: ``t_k = t_0 + k / rate_hz`` over the span common to all
    ``tracks``, shape (N,) [s] (every logged output of a run shares them:
    :func:`~mecanum_mj.log.stream.span_grid` of :func:`common_span`).

    Raises:
      ParameterError: no tracks, a rate that is not a finite number > 0, time spans that
        do not overlap, or more samples than :mod:`analytic.core.bounds` allows.
    """
    return span_grid(common_span(tracks), rate_hz)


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

    It is :class:`~mecanum_mj.log.stream.RunLog` writing the finished tracks at once.
    """
    with RunLog(path, models=[track.name for track in tracks], span=common_span(tracks),
                params=params,
                rate_hz=rate_hz, meshes=meshes, metadata=metadata,
                error_units={name: unit for name, (_, unit) in (errors or {}).items()},
                layout=layout, compression=compression, phases=phases,
                signals=[(sig.topic, sig.schema) for sig in signals], live=live,
                reference=reference) as log:
        log.write(tracks, errors=errors, signals=signals, images=images, final=True)
    return log.path


__all__ = ["log_grid", "write_run"]
