"""What ``mecanum-mj fit`` leaves in its folder: ``vehicle.toml`` (the fitted vehicle),
``summary.json`` (parameters, both intervals, correlations, identifiability, held-out
errors, versions) and ``fit.png`` (fit against data per run, residuals, the parameter
table, the correlation map)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

from analytic.fit import FitResult, RunData
from mecanum_mj.comparison.metrics import FormMetrics
from mecanum_mj.files import atomic_path, write_json
from mecanum_mj.fit.validation import predicted_tracks
from mecanum_mj.fit.vehicle_file import write_vehicle
from mecanum_mj.provenance import provenance, provenance_line

VEHICLE = "vehicle.toml"
SUMMARY = "summary.json"
FIGURE = "fit.png"


def _interval(iv: Any) -> list[float] | None:
    return None if iv is None else [iv.low, iv.high]


def summary(result: FitResult, holdout: Sequence[tuple[str, FormMetrics]],
            training: Sequence[tuple[str, FormMetrics]]) -> dict[str, Any]:
    """The ``summary.json`` record of a fit (docs/fit.md describes every key)."""
    ident = result.identifiability
    params = {}
    for e in result.estimates:
        params[e.name] = {
            "unit": e.unit, "start": e.start, "identified": e.identified,
            "value": e.value if e.identified else None,
            "gauss_newton_95": _interval(e.gauss_newton) if e.identified else None,
            "leave_one_run_out_95": _interval(e.resampled) if e.identified else None,
            "believed_95": _interval(e.interval) if e.identified else None,
        }
    return {
        "form": result.form.name,
        "runs": list(result.runs),
        "parameters": params,
        "identifiability": {
            "rank": ident.rank, "parameters": len(ident.names),
            "condition": ident.condition if math.isfinite(ident.condition) else None,
            "singular_values": ident.singular_values.tolist(),
            "correlation": {"names": list(ident.names),
                            "matrix": np.nan_to_num(ident.correlation).tolist()},
            "unseen": [{"combination": c.describe(), "weights": c.weights,
                        "separating_manoeuvre": name, "score": score}
                       for c, (name, score) in zip(ident.combinations, result.separating,
                                                    strict=True)],
        },
        "rms_weighted_residual": result.rms,
        "evaluations": result.evaluations,
        "simulations": result.simulations,
        "training_errors": {n: dataclasses.asdict(m) for n, m in training},
        "holdout_errors": {n: dataclasses.asdict(m) for n, m in holdout},
        "worst_holdout_headline": max((m.headline for _, m in holdout), default=None),
        "fitted_vehicle": dataclasses.asdict(result.params),
        "provenance": provenance(),
    }


def plot_fit(result: FitResult, runs: Sequence[RunData], path: Path) -> Path:
    """``fit.png``: per run the x-y path of data and fit and the weighted residuals, the
    parameter table and the correlation map."""
    n = len(runs)
    fig = plt.figure(figsize=(12, 3.2 * (n + 1)))
    grid = fig.add_gridspec(n + 1, 3)
    for k, (run, track) in enumerate(zip(runs, predicted_tracks(result, runs), strict=True)):
        ax = fig.add_subplot(grid[k, 0])
        ax.plot(run.q[:, 0], run.q[:, 1], ".", ms=2, label="data")
        ax.plot(track.q[:, 0], track.q[:, 1], "-", label=result.form.name)
        ax.set(title=run.name, xlabel="x [m]", ylabel="y [m]")
        ax.set_aspect("equal", adjustable="datalim")  # a straight run stays readable
        ax.legend(fontsize=7)
        ax = fig.add_subplot(grid[k, 1:])
        res = result.residuals[k]
        for i, label in enumerate(("x / s_xy", "y / s_xy", "theta / s_theta")):
            ax.plot(run.t, res[:, i], lw=0.8, label=label)
        ax.set(xlabel="t [s]", ylabel="weighted residual")
        ax.legend(fontsize=7)
    ax = fig.add_subplot(grid[n, :2])
    ax.axis("off")
    cells = [[e.name, e.unit, f"{e.start:.6g}",
              f"{e.value:.6g}" if e.identified else "not identified",
              f"+-{e.gauss_newton.half_width:.3g}" if e.identified else "",
              f"+-{e.resampled.half_width:.3g}" if e.identified and e.resampled else ""]
             for e in result.estimates]
    table = ax.table(cellText=cells, colLabels=["parameter", "unit", "start", "fitted",
                                                "GN 95 %", "LORO 95 %"], loc="center")
    table.auto_set_font_size(False)
    table.set_fontsize(8)
    ax = fig.add_subplot(grid[n, 2])
    names = result.identifiability.names
    im = ax.imshow(np.nan_to_num(result.identifiability.correlation), vmin=-1, vmax=1,
                   cmap="RdBu_r")
    ax.set_xticks(range(len(names)), names, rotation=90, fontsize=7)
    ax.set_yticks(range(len(names)), names, fontsize=7)
    ax.set_title("correlation")
    fig.colorbar(im, ax=ax)
    fig.suptitle(f"{result.form.name} fitted to {n} runs; {provenance_line()}", fontsize=8)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=90)
    plt.close(fig)
    return path


def write_report(out: Path, result: FitResult, runs: Sequence[RunData],
                 holdout: Sequence[tuple[str, FormMetrics]],
                 training: Sequence[tuple[str, FormMetrics]]) -> dict[str, Path]:
    """Write the fit's files into ``out`` (the caller holds the output set)."""
    comments = {e.name: f"fitted, {e.unit}" for e in result.estimates if e.identified}
    written = {"vehicle": write_vehicle(out / VEHICLE, result.params, comments),
               "figure": plot_fit(result, runs, out / FIGURE)}
    written["summary"] = write_json(out / SUMMARY, summary(result, holdout, training))
    return written
