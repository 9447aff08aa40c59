"""The seed's Figure 6 (torques in, pose out against time) and Figure 7 (x-y path), with
every reduced-model form overlaid on the contact model, plus a pose-error plot.

Each function takes :class:`~mecanum_mj.records.Track` objects, the first being the
reference (the contact model, drawn solid; the others dashed), and writes a PNG of exactly
``size`` pixels atomically (a temporary file in the same folder, then a rename). Each
model has its colour of :mod:`mecanum_mj.style` in every plot (the video's ghost and the
MCAP's ghosts use the same), and legends sit beside the axes, clear of the data.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from analytic.core.errors import ParameterError
from analytic.core.params import WHEEL_NAMES
from mecanum_mj import style
from mecanum_mj.files import atomic_path
from mecanum_mj.provenance import provenance_line
from mecanum_mj.records import Track, pose_errors

_WHEELS = ("#1b9e77", "#d95f02", "#7570b3", "#a6761d")
"""Colours of wheels 1..4 (torques are inputs, not models: not the model palette)."""
_PHASE_SHADE = "#eef1f5"
_PAUSE_SHADE = "#d9dde3"
_DASHES = ("--", ":", "-.", (0, (5, 1, 1, 1)))
_DPI = 100


def _style(index: int) -> str | tuple[int, tuple[int, ...]]:
    """Line style of the ``index``-th track: solid reference, dashed forms."""
    return "-" if index == 0 else _DASHES[(index - 1) % len(_DASHES)]


def _check(tracks: Sequence[Track], path: str | os.PathLike[str], size: tuple[int, int],
           minimum: int = 1) -> str:
    if len(tracks) < minimum or not all(isinstance(t, Track) for t in tracks):
        raise ParameterError("tracks", [getattr(t, "name", t) for t in tracks],
                             f"needs at least {minimum} Track(s)")
    path = os.fspath(path)
    if not path.lower().endswith(".png"):
        raise ParameterError("path", path, "must end in '.png'")
    width, height = size
    if not all(isinstance(v, int) and 100 <= v <= 10000 for v in (width, height)):
        raise ParameterError("size", size, "must be (width, height) integers in [100, 10000] px")
    return path


def save_png(fig: Figure, path: str | os.PathLike[str], *, dpi: float = _DPI) -> str:
    """Write ``fig`` to ``path`` as PNG through a temporary file and a rename, with what
    produced it as the PNG's ``Software`` text (:func:`mecanum_mj.provenance.provenance_line`),
    and close it."""
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format="png", dpi=dpi, metadata={"Software": provenance_line()})
    finally:
        plt.close(fig)
    return os.fspath(path)


def _save(fig: Figure, path: str) -> str:
    return save_png(fig, path)


def _figure(size: tuple[int, int], rows: int) -> tuple[Figure, np.ndarray]:
    fig, axes = plt.subplots(rows, 1, figsize=(size[0] / _DPI, size[1] / _DPI), dpi=_DPI,
                             sharex=True, squeeze=False)
    return fig, axes[:, 0]


def _legend_outside(ax: Axes, fontsize: float = 8) -> None:
    """The legend to the right of ``ax``, clear of the data."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
              fontsize=fontsize, frameon=False)


def _shade_phases(axes: Sequence[Axes], phases: Sequence[tuple[float, str]],
                  pauses: Sequence[tuple[float, float]], t_end: float) -> None:
    """Every other phase lightly shaded, each pause darker (in the legend of the second
    axes), the phase names written above the first axes."""
    for k, (start, name) in enumerate(phases):
        stop = phases[k + 1][0] if k + 1 < len(phases) else t_end
        for ax in axes:
            if k % 2:
                ax.axvspan(start, stop, color=_PHASE_SHADE, lw=0, zorder=0)
        axes[0].text(0.5 * (start + stop), 1.02, name.replace("_", " "), fontsize=7,
                     ha="center", va="bottom", rotation=0,
                     transform=axes[0].get_xaxis_transform())
    for k, (start, stop) in enumerate(pauses):
        for ax in axes:
            ax.axvspan(start, stop, color=_PAUSE_SHADE, lw=0, zorder=0,
                       label="zero-torque pause" if k == 0 and ax is axes[1] else None)


def plot_figure6(tracks: Sequence[Track], path: str | os.PathLike[str], *,
                 size: tuple[int, int] = (1100, 900), title: str = "",
                 phases: Sequence[tuple[float, str]] = (),
                 pauses: Sequence[tuple[float, float]] = ()) -> str:
    """Figure 6 of the seed: the wheel torques, then x, y and theta against time, one
    colour per model (:mod:`mecanum_mj.style`), the reference solid and the other models
    dashed; legends beside the plots, clear of the data.

    Args:
      tracks: Reference first (the contact model), then the reduced-model forms.
      path: Output ``.png``.
      size: (width, height) [px].
      title: Figure title.
      phases: Scenario phases (start time [s], name), e.g. the tour's legs
        (:meth:`mecanum_mj.scenarios.Scenario.phase_starts`): every other one shaded, each
        labelled above the plots. One phase or none: no shading.
      pauses: (start, end) times [s] of zero-torque pauses (the tour's:
        :func:`mecanum_mj.scenarios.tour_pauses`), shaded darker.

    Returns:
      The path written.
    """
    path = _check(tracks, path, size)
    fig, (ax_tau, ax_x, ax_y, ax_th) = _figure(size, 4)
    reference = tracks[0]
    for i, wheel in enumerate(WHEEL_NAMES):  # the same torques drive every model
        ax_tau.plot(reference.t, reference.tau[:, i], color=_WHEELS[i], lw=1.2,
                    label=f"tau_{i + 1} {wheel}")
    colors = style.model_colors(t.name for t in tracks)
    for k, track in enumerate(tracks):
        kw = {"color": colors[track.name], "ls": _style(k), "lw": 1.4, "label": track.name}
        ax_x.plot(track.t, track.q[:, 0], **kw)
        ax_y.plot(track.t, track.q[:, 1], **kw)
        ax_th.plot(track.t, track.q[:, 2], **kw)
    axes = (ax_tau, ax_x, ax_y, ax_th)
    if len(phases) > 1 or pauses:
        _shade_phases(axes, phases if len(phases) > 1 else (), pauses,
                      float(reference.t[-1]))
    ax_tau.set_ylabel("torque [N m]")
    ax_x.set_ylabel("x [m]")
    ax_y.set_ylabel("y [m]")
    ax_th.set_ylabel("theta [rad]")
    ax_th.set_xlabel("t [s]")
    ax_th.set_xlim(float(reference.t[0]), float(reference.t[-1]))
    for ax in axes:
        ax.grid(True, alpha=0.3)
    _legend_outside(ax_tau)
    _legend_outside(ax_x)
    names = ", ".join(t.name for t in tracks[1:])
    fig.suptitle(title or (f"Inputs and outputs: {tracks[0].name} (solid)"
                           + (f", {names} (broken lines)" if names else "")))
    fig.tight_layout()
    return _save(fig, path)


def plot_figure7(tracks: Sequence[Track], path: str | os.PathLike[str], *,
                 size: tuple[int, int] = (800, 800), heading_interval: float = 1.0,
                 title: str = "") -> str:
    """Figure 7 of the seed: the x-y path of G in {I} for every model, equal axes, the
    start (circle) and end (square) marked, and the heading -- the forward axis
    Y_R = (-sin theta, cos theta) -- drawn as small arrows every ``heading_interval`` [s].

    Returns:
      The path written.
    """
    path = _check(tracks, path, size)
    if not (isinstance(heading_interval, int | float) and np.isfinite(heading_interval)
            and heading_interval > 0):
        raise ParameterError("heading_interval", heading_interval, "must be > 0 [s]")
    fig, (ax,) = _figure(size, 1)
    xy = np.concatenate([t.q[:, :2] for t in tracks])
    span = float(np.max(np.ptp(xy, axis=0))) or 1.0
    arrow = 0.06 * span
    colors = style.model_colors(t.name for t in tracks)
    for k, track in enumerate(tracks):
        color = colors[track.name]
        x, y, theta = track.q.T
        ax.plot(x, y, color=color, ls=_style(k), lw=1.5, label=track.name)
        ax.plot(x[0], y[0], "o", color=color, ms=7, mfc="none")
        ax.plot(x[-1], y[-1], "s", color=color, ms=7)
        marks = np.arange(track.t[0], track.t[-1] + 1e-12, heading_interval)
        idx = np.minimum(np.searchsorted(track.t, marks), track.t.size - 1)
        ax.quiver(x[idx], y[idx], -np.sin(theta[idx]) * arrow, np.cos(theta[idx]) * arrow,
                  color=color, angles="xy", scale_units="xy", scale=1, width=0.004,
                  alpha=0.8)
    ax.plot([], [], "o", color="gray", mfc="none", label="start")
    ax.plot([], [], "s", color="gray", label="end")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x_I [m]")
    ax.set_ylabel("y_I [m]")
    ax.grid(True, alpha=0.3)
    _legend_outside(ax)
    ax.set_title(title or f"Path of G, heading arrows every {heading_interval:g} s")
    fig.tight_layout()
    return _save(fig, path)


def plot_errors(tracks: Sequence[Track], path: str | os.PathLike[str], *,
                size: tuple[int, int] = (1000, 600), title: str = "") -> str:
    """Position error |G - G_ref| [m] and heading error theta - theta_ref [rad] against
    time for every track after the first (the reference), on the reference's times
    (:func:`mecanum_mj.records.pose_errors`).

    Returns:
      The path written.
    """
    path = _check(tracks, path, size, minimum=2)
    fig, (ax_pos, ax_th) = _figure(size, 2)
    reference = tracks[0]
    colors = style.model_colors(t.name for t in tracks)
    for track in tracks[1:]:
        err = pose_errors(reference, track)
        color = colors[track.name]
        ax_pos.plot(reference.t, err["dpos"], color=color, lw=1.4, label=track.name)
        ax_th.plot(reference.t, err["dtheta"], color=color, lw=1.4, label=track.name)
    ax_pos.set_ylabel("position error [m]")
    ax_th.set_ylabel("heading error [rad]")
    ax_th.set_xlabel("t [s]")
    for ax in (ax_pos, ax_th):
        ax.grid(True, alpha=0.3)
    _legend_outside(ax_pos)
    fig.suptitle(title or f"Errors against {reference.name}")
    fig.tight_layout()
    return _save(fig, path)


__all__ = ["plot_errors", "plot_figure6", "plot_figure7"]
