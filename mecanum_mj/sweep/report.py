"""What a finished sweep folder shows: ``summary.json`` (per metric min, max, mean and the
worst point; counts per status) and PNG plots of each kept metric against each swept
parameter (matplotlib, Agg backend)."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from analytic.core.errors import ParameterError
from mecanum_mj.files import write_json
from mecanum_mj.sim import RunStatus
from mecanum_mj.sweep.store import StoredResults

SUMMARY_FILE = "summary.json"
PLOT_DIR = "plots"


def _value(text: str) -> int | float | str:
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def summarize(results: StoredResults, swept: Sequence[str], metrics: Sequence[str],
              extra: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Per-metric statistics of the ok points and the counts of each status.

    The worst point of a metric is the one with the largest absolute value (the metrics
    are errors: zero is perfect agreement), except for the ``*.direction_ok`` flags
    (1 = moves the way Table 2 says), whose worst point is the lowest.
    """
    counts = {s.value: 0 for s in RunStatus}
    for row in results.rows:
        counts[row["status"]] = counts.get(row["status"], 0) + 1
    ok = [r for r in results.rows if r["status"] == RunStatus.OK.value]
    stats: dict[str, Any] = {}
    for name in metrics:
        pairs = [(float(r[name]), r) for r in ok if r.get(name, "") != ""]
        finite = [(v, r) for v, r in pairs if math.isfinite(v)]
        if not finite:
            stats[name] = {"count": 0}
            continue
        values = np.array([v for v, _ in finite])
        if name.endswith("direction_ok"):
            worst_value, worst_row = min(finite, key=lambda p: p[0])
        else:
            worst_value, worst_row = max(finite, key=lambda p: abs(p[0]))
        stats[name] = {
            "count": len(finite),
            "min": float(values.min()),
            "max": float(values.max()),
            "mean": float(values.mean()),
            "worst": {
                "value": worst_value,
                "point_id": worst_row["point_id"],
                "index": int(worst_row["index"]),
                "params": {k: _value(worst_row[k]) for k in swept},
            },
        }
    failures = [{"point_id": r["point_id"], "status": r["status"], "error": r["error"],
                 "params": {k: _value(r[k]) for k in swept}}
                for r in results.rows if r["status"] != RunStatus.OK.value]
    return {"n_points": len(results.rows), "counts": counts, "metrics": stats,
            "failures": failures[:50], **(extra or {})}


def write_summary(out_dir: str | os.PathLike[str], summary: Mapping[str, Any]) -> Path:
    """Write ``summary.json`` atomically; returns its path."""
    path = Path(out_dir) / SUMMARY_FILE
    return write_json(path, summary)


def _axis_values(rows: Sequence[Mapping[str, str]], key: str) -> tuple[np.ndarray, list[str]]:
    """Numeric x positions and tick labels (categorical parameters get 0, 1, ...)."""
    raw = [r[key] for r in rows]
    try:
        return np.array([float(v) for v in raw]), []
    except ValueError:
        labels = list(dict.fromkeys(raw))
        return np.array([labels.index(v) for v in raw], dtype=float), labels


def _safe(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name)


def plot_metrics(results: StoredResults, swept: Sequence[str], metrics: Sequence[str],
                 out_dir: str | os.PathLike[str], *,
                 grid_keys: Sequence[str] | None = None) -> list[Path]:
    """One PNG per metric with one panel per swept parameter: every ok point as a dot and,
    for grid axes (``grid_keys``; default all), the mean over the other parameters as a
    line. Sampled parameters get dots only: their values are all different, so a mean per
    value would only trace the noise. Returns the files written."""
    import matplotlib.pyplot as plt

    from mecanum_mj.plots import save_png  # sets the Agg backend; matplotlib only when plotting

    ok = [r for r in results.rows if r["status"] == RunStatus.OK.value]
    folder = Path(out_dir) / PLOT_DIR
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for name in metrics:
        rows = [r for r in ok if r.get(name, "") != "" and math.isfinite(float(r[name]))]
        if not rows or not swept:
            continue
        y = np.array([float(r[name]) for r in rows])
        fig, axes = plt.subplots(1, len(swept), figsize=(3.6 * len(swept), 3.2),
                                 squeeze=False, sharey=True)
        for ax, key in zip(axes[0], swept, strict=True):
            x, labels = _axis_values(rows, key)
            ax.plot(x, y, ".", alpha=0.5, color="tab:blue")
            xs = np.unique(x)
            if grid_keys is None or key in grid_keys:
                ax.plot(xs, [y[x == v].mean() for v in xs], "-", color="tab:red",
                        label="mean")
            if labels:
                ax.set_xticks(range(len(labels)), labels, rotation=45, fontsize=7)
            ax.set_xlabel(key)
            ax.grid(alpha=0.3)
        axes[0][0].set_ylabel(name)
        fig.suptitle(name, fontsize=9)
        fig.tight_layout()
        path = folder / f"{_safe(name)}.png"
        save_png(fig, path, dpi=110)
        written.append(path)
    return written


def plot_facets(results: StoredResults, *, metric: str, x: str, hue: str | None,
                panel: str | None, path: str | os.PathLike[str], title: str = "") -> Path:
    """A small-multiples plot: ``metric`` against ``x``, one line per ``hue`` value, one
    panel per ``panel`` value (e.g. error against roller count, per roller mass, per
    mode). Points with several values of the remaining parameters are averaged.

    Raises:
      ParameterError: when a named column is not in the results.
    """
    import matplotlib.pyplot as plt

    from mecanum_mj.plots import save_png  # sets the Agg backend; matplotlib only when plotting

    for role, key in (("metric", metric), ("x", x), ("hue", hue), ("panel", panel)):
        if key is not None and key not in results.columns:
            raise ParameterError(f"plot.{role}", key,
                                 f"must be a results column: {list(results.columns)}")
    ok = sorted((r for r in results.rows if r["status"] == RunStatus.OK.value
                 and r[metric] != "" and math.isfinite(float(r[metric]))),
                key=lambda r: int(r["index"]))  # sweep order: values in file order
    panels = list(dict.fromkeys(r[panel] for r in ok)) if panel else [""]
    hues = list(dict.fromkeys(r[hue] for r in ok)) if hue else [""]
    ncol = min(5, len(panels))
    nrow = math.ceil(len(panels) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(2.9 * ncol, 2.5 * nrow + 0.6),
                             squeeze=False, sharex=True, sharey=True)
    cmap = plt.get_cmap("viridis")
    for k, pv in enumerate(panels):
        ax = axes[k // ncol][k % ncol]
        for j, hv in enumerate(hues):
            sel = [r for r in ok if (not panel or r[panel] == pv) and (not hue or r[hue] == hv)]
            if not sel:
                continue
            xv, labels = _axis_values(sel, x)
            yv = np.array([float(r[metric]) for r in sel])
            xs = np.unique(xv)
            ax.plot(xs, [yv[xv == v].mean() for v in xs], "o-", ms=3,
                    color=cmap(j / max(1, len(hues) - 1)), label=f"{hv}" if hue else None)
            if labels:
                ax.set_xticks(range(len(labels)), labels)
            elif np.all(xs == np.round(xs)):
                ax.set_xticks(xs)  # integer parameters (roller counts) on integer ticks
        ax.set_title(f"{pv}" if panel else "", fontsize=9)
        ax.grid(alpha=0.3)
    for k in range(len(panels), nrow * ncol):
        axes[k // ncol][k % ncol].set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel(x)
    for row in axes:
        row[0].set_ylabel(metric, fontsize=8)
    if hue:
        handles, labels = axes[0][0].get_legend_handles_labels()
        fig.legend(handles, labels, title=hue, loc="upper right", fontsize=7,
                   title_fontsize=7, ncol=len(hues))
    fig.suptitle(title or metric, fontsize=10, x=0.02, ha="left")
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    save_png(fig, out, dpi=120)
    return out
