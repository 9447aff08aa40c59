"""One run's MCAP file written on its log grid while its tracks grow: :class:`RunLog`.

The grid ``t_k = t_0 + k / rate_hz`` is fixed when the file opens, so every channel is
registered (and served live) before the first row. Each :meth:`RunLog.write` logs the rows
its tracks now cover; a row is interpolated only between samples that bracket it, so the
bytes of every message are those of the whole run written at once
(:func:`~mecanum_mj.log.write_run`, which is one :meth:`RunLog.write` of the finished
tracks).
"""

from __future__ import annotations

import itertools
import math
import os
import types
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
from mecanum_mj.log.signals import SignalSchema, SignalSeries
from mecanum_mj.log.writer import Compression, McapRunWriter
from mecanum_mj.records import Track, resample


def span_grid(span: tuple[float, float], rate_hz: float) -> np.ndarray:
    """The log times ``t_0 + k / rate_hz`` over ``span`` = (t_0, t_1) [s], shape (n,).

    Raises:
      ParameterError: a bad rate, an empty span, or more samples than
        :mod:`analytic.core.bounds` allows.
    """
    if not (isinstance(rate_hz, int | float) and math.isfinite(rate_hz) and rate_hz > 0):
        raise ParameterError("rate_hz", rate_hz, "must be a finite number > 0 [Hz]")
    t0, t1 = span
    if t1 < t0:
        raise ParameterError("tracks", (t0, t1), "the tracks' time spans do not overlap")
    check_samples("rate_hz", rate_hz, t1 - t0, rate_hz)
    n = math.floor((t1 - t0) * rate_hz + 1e-9) + 1
    return t0 + np.arange(n) / rate_hz


class RunLog:
    """A comparison logged to one MCAP file (and live) as its tracks are computed (a
    context manager, as :class:`McapRunWriter`).

    Args:
      path: Output file ending in ``.mcap``.
      models: Track names, the reference (the contact model) first.
      span: (first, last) time [s] common to the finished tracks: the grid's span.
      params: The vehicle.
      rate_hz: Logging rate [Hz], > 0.
      meshes: Frame suffix -> mesh, as for :class:`McapRunWriter`.
      metadata: The scenario (str -> str).
      error_units: Name -> unit of the further error signals :meth:`write` takes.
      layout: Channel layout of the per-step signals, as for :class:`McapRunWriter`.
      compression: Chunk compression, as for :class:`McapRunWriter`.
      phases: The scenario's phases as (start time [s], name), times increasing, logged on
        :data:`~mecanum_mj.log.PHASE_TOPIC`.
      signals: (topic, schema) of the further typed signals :meth:`write` takes, in order.
      live: Also serve the run live, as for :class:`McapRunWriter`.
      reference: A desired path (closed-loop tracking): drawn in ``/scene`` and written
        to ``/reference`` at every step, resampled like the tracks.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        *,
        models: Sequence[str],
        span: tuple[float, float],
        params: VehicleParams,
        rate_hz: float = 100.0,
        meshes: Mapping[str, trimesh.Trimesh] | None = None,
        metadata: Mapping[str, str] | None = None,
        error_units: Mapping[str, str] | None = None,
        layout: ChannelLayout | str = ChannelLayout.PER_MODEL,
        compression: Compression | str = Compression.ZSTD,
        phases: Sequence[tuple[float, str]] = (),
        signals: Sequence[tuple[str, SignalSchema]] = (),
        live: LiveServer | None = None,
        reference: Track | None = None,
    ) -> None:
        self.grid = span_grid(span, rate_hz)
        starts = [start for start, _ in phases]
        if any(b <= a for a, b in itertools.pairwise(starts)):
            raise ParameterError("phases", starts, "start times must increase")
        index = np.searchsorted(np.asarray(starts, dtype=float), self.grid + 1e-12,
                                side="right") - 1
        self._labels = [phases[i][1] if i >= 0 else None for i in index.tolist()]
        self.models = tuple(models)
        self._error_units = dict(error_units or {})
        self._reference = reference
        self._writer = McapRunWriter(path, models=self.models, params=params, meshes=meshes,
                                     metadata=metadata, extra_errors=self._error_units,
                                     layout=layout, compression=compression, live=live,
                                     reference=None if reference is None else reference.q,
                                     signals=signals)
        self._series = [(topic, channel) for (topic, _), channel
                        in zip(signals, self._writer.signal_channels, strict=True)]
        self._pending: list[ImageRecord] = []
        self.rows = 0
        """Rows of the grid written so far."""

    @property
    def path(self) -> str:
        """The file written."""
        return self._writer.path

    def write(self, tracks: Sequence[Track], *,
              errors: Mapping[str, tuple[npt.ArrayLike, str]] | None = None,
              signals: Sequence[SignalSeries] = (), images: Sequence[ImageRecord] = (),
              final: bool = False) -> int:
        """Log the grid rows the tracks now cover: those before the last sample of the
        shortest (all that are left when ``final``).

        Args:
          tracks: One per model of ``models``, in that order; each covers at least the
            rows written before (a growing run, or a whole one).
          errors: The further error signals: name -> (values on ``tracks[0].t``, shape
            (T,); unit), the names and units of ``error_units``.
          signals: One series per ``signals`` topic, in that order (growing like the
            tracks).
          images: Further rendered frames, each logged before the first row at or after
            its time (after the rows already written, if it is older).
          final: The tracks are whole: write every row left.

        Returns:
          The number of rows written by this call.
        """
        if [track.name for track in tracks] != list(self.models):
            raise ParameterError("tracks", [track.name for track in tracks],
                                 f"must be the tracks of {list(self.models)}, in order")
        if [sig.topic for sig in signals] != [topic for topic, _ in self._series]:
            raise ParameterError("signals", [sig.topic for sig in signals],
                                 f"must be {[topic for topic, _ in self._series]}, in order")
        errors = dict(errors or {})
        if {name: unit for name, (_, unit) in errors.items()} != self._error_units:
            raise ParameterError("errors", sorted(errors),
                                 f"must be {self._error_units} (name: unit)")
        self._pending = sorted([*self._pending, *images], key=lambda im: im.t)
        end = len(self.grid)
        if not final:
            cover = min(float(track.t[-1]) for track in tracks)
            end = int(np.searchsorted(self.grid, cover, side="left"))
        start = self.rows
        if end > start:
            self._write_rows(self.grid[start:end], tracks, errors, signals)
        if final:
            self._flush_images(math.inf)
        return max(0, end - start)

    def _write_rows(self, grid: np.ndarray, tracks: Sequence[Track],
                    errors: Mapping[str, tuple[npt.ArrayLike, str]],
                    signals: Sequence[SignalSeries]) -> None:
        ref_t = tracks[0].t
        extra_values = []
        for name, (values, _) in errors.items():
            arr = np.asarray(values, dtype=float)
            if arr.shape != ref_t.shape:
                raise ParameterError(f"errors[{name!r}]", arr.shape,
                                     f"must have shape {ref_t.shape}")
            extra_values.append(np.interp(grid, ref_t, arr))
        n = len(grid)
        extra_rows = (np.column_stack(extra_values).tolist() if extra_values
                      else [[] for _ in range(n)])
        per_model = [ROW.rows(resample(track, grid)) for track in tracks]
        ref_rows = (resample(self._reference, grid).q.tolist() if self._reference is not None
                    else [None] * n)
        series = [(channel, sig.rows(grid))
                  for (_, channel), sig in zip(self._series, signals, strict=True)]
        writer = self._writer
        first = self.rows
        for k, t in enumerate(grid.tolist()):
            self._flush_images(t)
            # The rows are laid out already: the writer's step path without
            # write_step's per-model checks.
            writer._write_rows(t, [rows[k] for rows in per_model], extra_rows[k],
                               self._labels[first + k], ref_rows[k])
            for channel, rows in series:
                writer.write_signal(channel, t, rows[k])
            self.rows += 1

    def _flush_images(self, t: float) -> None:
        """Log the pending frames at or before ``t`` [s]."""
        j = 0
        while j < len(self._pending) and self._pending[j].t <= t:
            im = self._pending[j]
            self._writer.add_image(im.t, im.data, im.format, topic=im.topic,
                                   frame_id=im.frame_id, camera=im.camera)
            j += 1
        del self._pending[:j]

    def __enter__(self) -> RunLog:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: types.TracebackType | None) -> None:
        self._writer.__exit__(exc_type, exc, tb)


__all__ = ["RunLog", "span_grid"]
