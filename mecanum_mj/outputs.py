"""Everything a comparison run leaves in its output folder.

``run.mcap`` (Foxglove), ``summary.json``, ``figure6.png`` (torques and outputs against
time), ``figure7.png`` (x-y path), ``errors.png``, ``run.npz`` (the recorded arrays, which
``mecanum-mj render`` reads back), and with video on, ``<name>.mp4`` and ``<name>.gif`` with
the frames also logged to the MCAP. Every file is written to a temporary name and renamed when
complete, so an interrupted or failed run leaves no half-written file.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import os
import time
import zipfile
import zlib
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from analytic.core.errors import ParameterError
from analytic.core.params import WHEEL_NAMES, VehicleParams
from mecanum_mj.comparison import (
    FINITE_ROLLERS,
    RECORD_DT,
    Comparison,
    ComparisonSoFar,
    finite_roller_errors,
    vs_finite_rollers,
)
from mecanum_mj.files import (
    atomic_path,
    claimed_folder,
    json_default,
    made_folder,
    output_set,
    read_input_bytes,
    safe_name,
    write_json,
)
from mecanum_mj.log import (
    ENERGY_TOPIC,
    ImageBuffer,
    LiveServer,
    SignalSchema,
    SignalSeries,
    write_run,
)
from mecanum_mj.log.stream import RunLog
from mecanum_mj.model import geometry
from mecanum_mj.model.params import ContactParams
from mecanum_mj.plots import plot_errors, plot_figure6, plot_figure7
from mecanum_mj.provenance import contact_provenance, provenance
from mecanum_mj.records import Track
from mecanum_mj.scenarios import Scenario, tour_pauses
from mecanum_mj.sim import CONTACT, ContactRun, record_times
from mecanum_mj.sim.audit import SERIES_FIELDS
from mecanum_mj.style import DEFAULT_GHOST

ENERGY_SCHEMA = SignalSchema.numbers("ContactEnergy", SERIES_FIELDS)
"""Message of the MCAP channel ``/contact/energy`` (``mecanum_mj.ContactEnergy``)."""

RUN_ARRAYS = "run.npz"
SUMMARY = "summary.json"
MCAP = "run.mcap"

MCAP_ERROR_FIELDS = (("dpos", "m"), ("dtheta", "rad"))
"""The pose errors against the finite-roller model that the MCAP's ``/errors`` carries
beside those the writer measures against the contact model itself: (field, unit)."""
STREAM_INTERVAL = 0.1
"""Wall time between the writes of a streamed MCAP [s]: each builds the run so far, at a
cost that grows with it (a few ms at the tour's 2,501 samples), so not at every sample; the
rows of one write still go out one by one at their paced times."""


@contextlib.contextmanager
def output_folder(out: str | os.PathLike[str] | None) -> Iterator[Path | None]:
    """The output folder for the length of a run (:func:`mecanum_mj.files.claimed_folder`):
    locked against a second run, cleared of what a killed run left, and removed again if
    the run fails and leaves it empty. Every file the run writes there belongs to one
    :func:`~mecanum_mj.files.output_set`: all appear when the run succeeds, none when it
    fails. ``None`` passes through (no outputs)."""
    if out is None:
        yield None
        return
    with claimed_folder(out, "--out") as path, output_set():
        yield path


def vehicle_meshes(params: VehicleParams, contact: ContactParams) -> dict[str, trimesh.Trimesh]:
    """The vehicle's meshes for the MCAP scene, each in its own frame [m].

    ``chassis``: the chassis box in {R} at G; ``wheel_<name>``: hub plus rollers in the
    wheel frame {W} of :mod:`mecanum_mj.model.geometry`, with that wheel's roller handedness and
    phase.
    """
    chassis = trimesh.creation.box(extents=contact.build.chassis_size)
    out = {"chassis": chassis}
    geo = geometry.wheel_geometry(params, contact)
    roller, hub, phases = geo.roller_mesh, geo.hub_mesh, geo.phases
    for i, name in enumerate(WHEEL_NAMES):
        centres, rots = geometry.roller_frames(params, int(params.handedness[i]), phases[i])
        parts = [hub]
        for c, rot in zip(centres, rots, strict=True):
            tf = np.eye(4)
            tf[:3, :3] = rot
            tf[:3, 3] = c
            parts.append(roller.copy().apply_transform(tf))
        out[f"wheel_{name}"] = trimesh.util.concatenate(parts)
    return out


def save_arrays(path: Path, comparison: Comparison) -> None:
    """Save the recorded arrays (every track and the contact run) to an ``.npz``."""
    arrays: dict[str, np.ndarray] = {}
    for name, tr in comparison.tracks.items():
        for field in ("t", "q", "qdot", "phi", "phidot", "tau", "pos", "quat"):
            value = getattr(tr, field)
            if value is not None:
                arrays[f"{name}/{field}"] = np.asarray(value)
    arrays["contact_run/roller_angle"] = comparison.contact_run.roller_angle
    meta = {"tracks": list(comparison.tracks), "params": _dataclass_dict(comparison.params),
            "contact": comparison.contact.flat(),
            "scenario": comparison.scenario.metadata(),
            "provenance": provenance(comparison.contact)}
    arrays["meta"] = np.frombuffer(json.dumps(meta, default=json_default).encode(), np.uint8)
    with atomic_path(path) as tmp:
        np.savez_compressed(tmp, **arrays)  # type: ignore[arg-type]


def _dataclass_dict(obj: Any) -> dict[str, Any]:
    return dataclasses.asdict(obj)


def load_arrays(path: str | os.PathLike[str]) -> tuple[dict[str, Track], np.ndarray,
                                                       VehicleParams, ContactParams,
                                                       dict[str, str]]:
    """Read a ``run.npz`` back: tracks, contact roller angles (T, 4, n), the vehicle, the
    contact numerics and the scenario metadata.

    Raises:
      ParameterError: the file is missing or is not a run of this tool.
    """
    p = Path(path)
    if p.is_dir():
        p = p / RUN_ARRAYS
    raw = read_input_bytes(p, "run")
    try:
        data = np.load(io.BytesIO(raw))
        meta = json.loads(bytes(data["meta"]).decode())
        tracks = {}
        for name in meta["tracks"]:
            kw = {f: data[f"{name}/{f}"] for f in ("t", "q", "qdot", "phi", "phidot", "tau")}
            pos = data[f"{name}/pos"] if f"{name}/pos" in data else None
            quat = data[f"{name}/quat"] if f"{name}/quat" in data else None
            tracks[name] = Track(name=name, pos=pos, quat=quat, **kw)
        rollers = data["contact_run/roller_angle"]
        pdict = dict(meta["params"])
        pdict["f"] = tuple(pdict["f"])
        params = VehicleParams(**pdict)
        stored = dict(meta["contact"])
        stored.pop("ghost", None)  # a rendering option, stored by runs of earlier versions
        contact = ContactParams.from_fields(**stored)
        scenario = dict(meta["scenario"])
        _check_finite(tracks, rollers)
    except ParameterError as exc:
        raise ParameterError("run", str(p), f"is not a valid {RUN_ARRAYS} of a mecanum-mj run: "
                             f"{exc}") from None
    except (OSError, KeyError, ValueError, TypeError, EOFError, AttributeError,
            zipfile.BadZipFile, zlib.error) as exc:
        raise ParameterError("run", str(p), f"is not a readable {RUN_ARRAYS} of a "
                             f"mecanum-mj run ({type(exc).__name__}: {exc})") from None
    return tracks, rollers, params, contact, scenario


def _check_finite(tracks: Mapping[str, Track], rollers: np.ndarray) -> None:
    """Refuse a loaded run whose arrays hold NaN or infinities (names the array)."""
    for name, track in tracks.items():
        for field in ("t", "q", "qdot", "phi", "phidot", "tau", "pos", "quat"):
            value = getattr(track, field)
            if value is not None and not np.all(np.isfinite(value)):
                raise ParameterError(f"{name}/{field}", "NaN or infinite values",
                                     "a saved run holds finite numbers only")
    if CONTACT not in tracks:
        raise ParameterError("tracks", list(tracks), f"has no {CONTACT!r} track")
    if not np.all(np.isfinite(rollers)):
        raise ParameterError("contact_run/roller_angle", "NaN or infinite values",
                             "a saved run holds finite numbers only")


def render_comparison(
    tracks: Mapping[str, Track],
    roller_angle: np.ndarray,
    params: VehicleParams,
    contact: ContactParams,
    *,
    ghost: str | None,
    video: Path | None = None,
    gif: Path | None = None,
    png_dir: Path | None = None,
    mcap_rate: float = 5.0,
    options: Any = None,
    progress: Callable[[float], None] | None = None,
    phases: Sequence[tuple[float, str]] = (),
    workers: int | None = None,
) -> ImageBuffer:
    """Render the contact run with the reduced model ``ghost`` as a translucent ghost.

    The overlay names the ghost's form and shows the phase (the tour's leg) from
    ``phases`` (start time [s], name) and the contact model's wheel torques.

    Returns the frames logged for the MCAP (at ``mcap_rate`` per second), each with its
    camera view; ``progress`` is called with each rendered frame's time [s]. The files
    appear together or not at all (:func:`~mecanum_mj.files.output_set`). ``workers``, when
    given, replaces ``options.workers`` (processes rendering the frames).
    """
    with output_set():
        return _render_comparison(tracks, roller_angle, params, contact, ghost=ghost,
                                  video=video, gif=gif, png_dir=png_dir, mcap_rate=mcap_rate,
                                  options=options, progress=progress, phases=phases,
                                  workers=workers)


def _render_comparison(
    tracks: Mapping[str, Track],
    roller_angle: np.ndarray,
    params: VehicleParams,
    contact: ContactParams,
    *,
    ghost: str | None,
    video: Path | None,
    gif: Path | None,
    png_dir: Path | None,
    mcap_rate: float,
    options: Any,
    progress: Callable[[float], None] | None,
    phases: Sequence[tuple[float, str]],
    workers: int | None,
) -> ImageBuffer:
    from mecanum_mj import render
    from mecanum_mj.render.overlay import torque_line

    opts = options or render.RenderOptions()
    if workers is not None:
        opts = dataclasses.replace(opts, workers=workers)
    model = render.vehicle_scene(params, contact, opts, ghost=ghost)
    ref = tracks[CONTACT]
    assert ref.pos is not None and ref.quat is not None
    qpos = render.qpos_from_run(model, ref.pos, ref.quat, ref.phi, roller_angle)
    buffer = ImageBuffer()
    outputs = render.RenderOutputs(video=video, gif=gif, png_dir=png_dir, mcap=buffer,
                                   mcap_rate=mcap_rate)
    starts = np.asarray([start for start, _ in phases], dtype=float)

    def notes(time: float) -> list[str]:
        lines = []
        if len(phases) > 1:
            k = int(np.searchsorted(starts, time + 1e-12, side="right")) - 1
            lines.append(f"leg: {phases[max(k, 0)][1].replace('_', ' ')}")
        tau = [float(np.interp(time, ref.t, ref.tau[:, i])) for i in range(ref.tau.shape[1])]
        return [*lines, torque_line(tau)]

    render.render_run(model, qpos, ref.t, tracks[ghost] if ghost else None, opts, outputs,
                      progress=progress, notes=notes)
    buffer.with_cameras(render.camera_views(model, qpos, ref.t,
                                            [im.t for im in buffer.images], opts))
    return buffer


def write_outputs(
    comparison: Comparison,
    out: Path,
    *,
    log_rate: float = 100.0,
    video: bool = False,
    ghost: str = DEFAULT_GHOST,
    plots: bool = True,
    progress: Callable[[float], None] | None = None,
    live: LiveServer | None = None,
    mcap: StreamedMcap | None = None,
    workers: int | None = None,
) -> dict[str, Path]:
    """Write a comparison's files into ``out`` (see the module docstring), all or none
    (:func:`~mecanum_mj.files.output_set`); with ``live``, the MCAP's channels are also
    served to the Foxglove app as they are written; with ``mcap``, the MCAP streamed while
    the comparison ran is finished instead (its server, not ``live``, serves it);
    ``workers``: processes rendering the video (None: every core).

    Returns:
      Output kind -> path written.
    """
    with output_set(), made_folder(out, "--out") as folder:
        return _write_outputs(comparison, folder, log_rate=log_rate, video=video,
                              ghost=ghost, plots=plots, progress=progress, live=live,
                              mcap=mcap, workers=workers)


def _mcap_error_names(models: Sequence[str]) -> list[tuple[str, str, str]]:
    """(error series, field, unit) of the MCAP's further errors of a comparison of
    ``models`` (track names, the contact model first)."""
    if FINITE_ROLLERS not in models:
        return []
    return [(vs_finite_rollers(name), field, unit) for name in models
            if name != FINITE_ROLLERS for field, unit in MCAP_ERROR_FIELDS]


def mcap_errors(errors: Mapping[str, Mapping[str, np.ndarray]], models: Sequence[str]
                ) -> dict[str, tuple[np.ndarray, str]]:
    """The MCAP's further error signals (:func:`~mecanum_mj.log.write_run`'s ``errors``)
    from a comparison's error series (:attr:`Comparison.errors`) of ``models``: the writer
    measures every model against the contact model itself; what it cannot know are the
    errors against ``finite_rollers``, :data:`MCAP_ERROR_FIELDS` of each."""
    return {f"{series}_{field}": (errors[series][field], unit)
            for series, field, unit in _mcap_error_names(models)}


class StreamedMcap:
    """A comparison's ``run.mcap`` written, and served live, while the comparison runs: the
    file is open, its channels registered, before any model runs; :meth:`observe` is
    :func:`~mecanum_mj.comparison.compare`'s ``observe``; :func:`write_outputs` with
    ``mcap=`` writes the last rows and the frames, and finishes it. Its messages are those
    of the same comparison written at once.

    Args:
      out: The run folder (made).
      scenario: What runs.
      params: The vehicle (before the scenario's friction).
      contact: The contact model's settings.
      models: The compared models (:data:`~mecanum_mj.comparison.MODEL_NAMES`).
      log_rate: MCAP logging rate [Hz].
      live: The server that serves it.
    """

    def __init__(self, out: Path, scenario: Scenario, params: VehicleParams,
                 contact: ContactParams, models: Sequence[str], *, log_rate: float,
                 live: LiveServer | None) -> None:
        self.models = [CONTACT, *models]
        grid = record_times(contact, scenario.duration, RECORD_DT)
        vehicle = scenario.vehicle(params)
        self.log = RunLog(
            out / MCAP, models=self.models, span=(float(grid[0]), float(grid[-1])),
            params=vehicle, rate_hz=log_rate, meshes=vehicle_meshes(vehicle, contact),
            metadata=scenario.metadata() | contact_metadata(contact),
            error_units={f"{series}_{field}": unit
                         for series, field, unit in _mcap_error_names(self.models)},
            phases=scenario.phase_starts(), signals=[(ENERGY_TOPIC, ENERGY_SCHEMA)],
            live=live)
        self._next = -np.inf

    def observe(self, t: float, so_far: Callable[[], ComparisonSoFar]) -> None:
        """Log the rows the contact run now covers, at most every :data:`STREAM_INTERVAL`
        of wall time (``t``, the sample's time [s], is not needed)."""
        now = time.monotonic()
        if now < self._next:
            return
        self._next = now + STREAM_INTERVAL
        partial = so_far()
        tracks = partial.tracks
        samples = partial.contact_run.t.size
        # The errors against finite_rollers are on its whole grid; the log takes them on
        # the contact model's samples so far.
        errors = {name: (values[:samples], unit) for name, (values, unit)
                  in mcap_errors(finite_roller_errors(tracks), self.models).items()}
        self.log.write(list(tracks.values()), errors=errors,
                       signals=energy_signals(partial.contact_run))

    def __enter__(self) -> StreamedMcap:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.log.__exit__(*exc)


def _write_outputs(comparison: Comparison, out: Path, *, log_rate: float, video: bool,
                   ghost: str, plots: bool, progress: Callable[[float], None] | None,
                   live: LiveServer | None, mcap: StreamedMcap | None = None,
                   workers: int | None = None) -> dict[str, Path]:
    tracks = comparison.tracks
    save_arrays(out / RUN_ARRAYS, comparison)
    errors = mcap_errors(comparison.errors, list(tracks))
    scenario = comparison.scenario
    ordered = list(tracks.values())
    written = write_run_folder(
        out, name=safe_name(scenario.name), tracks=ordered, params=comparison.params,
        contact=comparison.contact, metadata=scenario.metadata(), errors=errors,
        title=scenario.description, log_rate=log_rate,
        video=video, roller_angle=comparison.contact_run.roller_angle,
        ghost=ghost if ghost in tracks else next(n for n in tracks if n != CONTACT),
        progress=progress, phases=scenario.phase_starts(),
        pauses=tour_pauses() if scenario.kind == "tour" else [], plotted=ordered,
        plots=plots, signals=energy_signals(comparison.contact_run), live=live,
        mcap=None if mcap is None else mcap.log, workers=workers)
    write_json(out / SUMMARY, comparison.summary())
    return {"arrays": out / RUN_ARRAYS, **written, "summary": out / SUMMARY}


def write_run_folder(
    out: Path,
    *,
    name: str,
    tracks: Sequence[Track],
    params: VehicleParams,
    contact: ContactParams,
    metadata: Mapping[str, str],
    errors: Mapping[str, tuple[np.ndarray, str]],
    title: str,
    log_rate: float,
    video: bool,
    roller_angle: np.ndarray | None,
    ghost: str | None,
    progress: Callable[[float], None] | None,
    phases: Sequence[tuple[float, str]] = (),
    pauses: Sequence[tuple[float, float]] = (),
    plotted: Sequence[Track] = (),
    plots: bool = True,
    signals: Sequence[SignalSeries] = (),
    live: LiveServer | None = None,
    reference: Track | None = None,
    mcap: RunLog | None = None,
    workers: int | None = None,
) -> dict[str, Path]:
    """The files every run leaves in its folder ``out``, in this order: with ``video``,
    ``<name>.mp4`` and ``<name>.gif`` of the contact model (its frames also logged to the
    MCAP); ``run.mcap``; with ``plots``, ``figure6.png``, ``figure7.png`` and
    ``errors.png``. The caller holds the run's :func:`~mecanum_mj.files.output_set` and
    writes the run's own ``summary.json`` after them, the last file of the folder.

    Args:
      out: The folder, made.
      name: File stem of the video and GIF.
      tracks: One per model, the MCAP's reference (the contact model) first.
      params: The vehicle.
      contact: The contact model's settings (its meshes; its ``contact_*`` metadata).
      metadata: The run's own MCAP ``scenario`` record; the contact settings are added.
      errors: Extra error signals of the MCAP (:func:`~mecanum_mj.log.write_run`).
      title: Title of the figures.
      log_rate: MCAP logging rate [Hz].
      video: Render the video and GIF (needs ``roller_angle``).
      roller_angle: The contact run's roller angles, shape (T, rollers) [rad], for the
        video.
      ghost: The model drawn as the video's ghost, or None.
      progress: Called with each rendered frame's time [s].
      phases: The scenario's phases (start [s], name), for the MCAP, the video and
        figure 6.
      pauses: (start, end) [s] of zero-torque pauses shaded in figure 6.
      plotted: The tracks of figure 7 and ``errors.png``, their reference first.
      plots: Draw the figures.
      signals: Further typed MCAP signals.
      live: Also serve the MCAP's channels live.
      reference: A desired path, drawn in the MCAP's scene and logged on ``/reference``.
      mcap: The MCAP opened before the run and written while it ran
        (:class:`StreamedMcap`): its last rows and the frames are written to it and it
        is finished, in place of a new file (``live`` and ``reference`` then unused).
      workers: Processes rendering the video (None: every core).

    Returns:
      Output kind -> path written.
    """
    written: dict[str, Path] = {}
    images = ImageBuffer()
    if video:
        if roller_angle is None:
            raise ParameterError("roller_angle", None, "a video needs the contact run's "
                                 "roller angles")
        images = render_comparison({t.name: t for t in tracks}, roller_angle, params, contact,
                                   ghost=ghost, video=out / f"{name}.mp4",
                                   gif=out / f"{name}.gif", progress=progress, phases=phases,
                                   workers=workers)
        written["video"] = out / f"{name}.mp4"
        written["gif"] = out / f"{name}.gif"
    if mcap is not None:
        with mcap:
            mcap.write(list(tracks), errors=errors, signals=signals, images=images.images,
                       final=True)
    else:
        write_run(out / MCAP, list(tracks), params=params,
                  meshes=vehicle_meshes(params, contact),
                  metadata=dict(metadata) | contact_metadata(contact), errors=errors,
                  rate_hz=log_rate, images=images.images, phases=phases, signals=signals,
                  live=live, reference=reference)
    written["mcap"] = out / MCAP
    if plots:
        written["figure6"] = Path(plot_figure6(tracks, out / "figure6.png", title=title,
                                               phases=phases, pauses=pauses))
        written["figure7"] = Path(plot_figure7(plotted, out / "figure7.png", title=title))
        written["errors"] = Path(plot_errors(plotted, out / "errors.png", title=title))
    return written


def energy_signals(run: ContactRun) -> list[SignalSeries]:
    """The contact run's energy channel (:data:`ENERGY_TOPIC`), or none without books."""
    if run.energy_series is None:
        return []
    return [SignalSeries(ENERGY_TOPIC, ENERGY_SCHEMA, run.t, run.energy_series)]


def contact_metadata(contact: ContactParams) -> dict[str, str]:
    """The contact settings as ``contact_<field>`` -> str, and the preset they equal as
    ``contact_preset`` (``none`` when they equal none), for MCAP metadata."""
    preset = contact_provenance(contact)["preset"]
    return {"contact_preset": preset or "none",
            **{f"contact_{k}": str(v) for k, v in contact.flat().items()}}
