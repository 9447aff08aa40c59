"""What a tracking run leaves in its output folder, as the comparison commands do.

``run.mcap`` (every plant, the contact model solid when it ran, the desired path drawn in
``/scene`` and its pose on ``/reference``; ``/errors`` also holds each plant's tracking
error ``<plant>_track_dpos`` [m] and ``<plant>_track_dtheta`` [rad], and an adaptive law's
estimates ``<plant>_estimate_<name>``, :data:`analytic.tracking.control.ADAPTED`), ``summary.json``
(:meth:`TrackResult.summary`), ``figure6.png`` (torques and outputs against time),
``figure7.png`` (desired and actual paths), ``errors.png`` (tracking errors against time) and,
with video on, ``<name>.mp4`` and ``<name>.gif`` of the contact model with the first reduced
plant as its ghost.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from analytic.core.errors import ParameterError
from analytic.tracking.control import ADAPTED, ADAPTED_UNITS
from mecanum_mj.files import made_folder, output_set, write_json
from mecanum_mj.outputs import SUMMARY, write_run_folder
from mecanum_mj.records import Track, pose_errors
from mecanum_mj.sim import CONTACT, ContactRun
from mecanum_mj.tracking.runner import TrackResult

ESTIMATE_UNITS = dict(zip(ADAPTED, ADAPTED_UNITS, strict=True))
"""Unit of each adapted estimate, by name (the MCAP's signal units)."""


def ordered_tracks(result: TrackResult) -> list[Track]:
    """The plants' tracks, the contact model first when it ran (the MCAP's reference)."""
    names = sorted(result.runs, key=lambda n: n != CONTACT)
    return [result.runs[n].track for n in names]


def write_track_outputs(result: TrackResult, out: Path, *, log_rate: float = 100.0,
                        video: bool = False, plots: bool = True,
                        progress: Callable[[float], None] | None = None) -> dict[str, Path]:
    """Write a tracking run's files into ``out`` (module docstring), all or none
    (:func:`~mecanum_mj.files.output_set`), as every run does
    (:func:`mecanum_mj.outputs.write_run_folder`).

    Raises:
      ParameterError: ``video`` without the contact model among the plants.

    Returns:
      Output kind -> path written.
    """
    spec = result.spec
    tracks = ordered_tracks(result)
    contact = result.runs.get(CONTACT)
    if video and contact is None:
        raise ParameterError("--video", True, "renders the contact model: add it to --plants")
    roller_angle = None
    if contact is not None:
        run = contact.track
        assert isinstance(run, ContactRun)
        roller_angle = run.roller_angle
    reduced = [t.name for t in tracks if t.name != CONTACT]
    errors = {}
    for track in tracks:
        err = pose_errors(result.desired, track)
        errors[f"{track.name}_track_dpos"] = (err["dpos"], "m")
        errors[f"{track.name}_track_dtheta"] = (err["dtheta"], "rad")
        log = result.runs[track.name].log
        for j, name in enumerate(log.estimate_names):
            # Held from each controller sample to the next; the last sample holds to the end.
            k = np.clip(np.searchsorted(log.t, track.t, side="right") - 1, 0, log.t.size - 1)
            errors[f"{track.name}_estimate_{name}"] = (log.estimates[k, j], ESTIMATE_UNITS[name])
    with output_set(), made_folder(out, "--out") as folder:
        written = write_run_folder(
            folder, name=spec.name, tracks=tracks, params=spec.params, contact=spec.contact,
            metadata=spec.metadata(), errors=errors, title=spec.description,
            log_rate=log_rate, video=video, roller_angle=roller_angle,
            ghost=reduced[0] if reduced else None, progress=progress,
            plotted=[result.desired, *tracks], plots=plots, reference=result.desired)
        write_json(folder / SUMMARY, result.summary())
        return {**written, "summary": folder / SUMMARY}


__all__ = ["ordered_tracks", "write_track_outputs"]
