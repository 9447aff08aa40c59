"""A whole fit from files: :func:`fit_logs` reads the logs, fits, scores the held-out runs
and writes the report."""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable, Sequence
from pathlib import Path

from analytic.core.params import VehicleParams
from analytic.fit import FitResult, NoiseModel, Selection, fit_runs
from analytic.reduced.forms import ModelForm
from mecanum_mj.comparison.metrics import FormMetrics
from mecanum_mj.files import claimed_folder, output_set
from mecanum_mj.fit.readers import BagTopics, read_logs
from mecanum_mj.fit.report import write_report
from mecanum_mj.fit.validation import holdout_errors


@dataclasses.dataclass(frozen=True, eq=False)
class FitOutcome:
    """What :func:`fit_logs` produced.

    Attributes:
      result: The fit.
      training: (run, errors) of each fitted run, replayed from its measured start.
      holdout: (run, errors) of each held-out run.
      files: Output kind -> path written (empty without ``out``).
    """

    result: FitResult
    training: tuple[tuple[str, FormMetrics], ...]
    holdout: tuple[tuple[str, FormMetrics], ...]
    files: dict[str, Path]


def fit_logs(data: Sequence[str | os.PathLike[str]], *, form: str | ModelForm,
             selection: Selection, holdout: Sequence[str | os.PathLike[str]] = (),
             params: VehicleParams | None = None, noise: NoiseModel | None = None,
             track: str = "contact", out: str | os.PathLike[str] | None = None,
             resample: bool = True, refuse_unidentified: bool = True,
             progress: Callable[[float], None] | None = None,
             topics: BagTopics | None = None) -> FitOutcome:
    """Fit ``form`` to the logs ``data`` (run folders, ROS 2 bags or MCAP files with
    ``topics``, by default those ``--ros2-bag`` writes for ``track``, or CSV files) and
    score it on
    ``holdout``; with ``out``, write ``vehicle.toml``, ``summary.json`` and ``fit.png``
    there (all or none).

    Raises:
      ParameterError: bad input (a log, an option, an unidentifiable request), before any
        file is written.
    """
    runs = read_logs(data, track=track, topics=topics)
    held = read_logs(holdout, track=track, topics=topics)
    result = fit_runs(runs, form=form, params=params, selection=selection, noise=noise,
                      resample=resample, refuse_unidentified=refuse_unidentified,
                      progress=progress)
    training = tuple(zip([r.name for r in runs], holdout_errors(result, runs), strict=True))
    scored = tuple(zip([r.name for r in held], holdout_errors(result, held), strict=True))
    files: dict[str, Path] = {}
    if out is not None:
        with claimed_folder(out) as folder, output_set():
            files = write_report(folder, result, runs, scored, training)
    return FitOutcome(result=result, training=training, holdout=scored, files=files)
