"""A parameter sweep as described by a TOML file: base values, a grid and/or a
space-filling sample, the model forms to compare and the metrics to keep.

File layout (every table but ``[sweep]`` optional)::

    [sweep]
    name = "rollers_by_mode"
    forms = ["lin_shih", "corrected", "corrected_rollers"]
    metrics = ["*.final_position_error_rel"]     # names or fnmatch patterns
    batch = 8                                    # points per contact-model rollout

    [base]                                       # values for what is not swept
    scenario.duration = 2.0

    [grid]                                       # cartesian product of the axes
    vehicle.n_rollers = [8, 10, 12]
    vehicle.m_roller = { start = 0.005, stop = 0.02, num = 4 }   # linspace, ends included
    scenario.mode = "all"                        # the ten Table 2 modes

    [sample]                                     # scipy.stats.qmc over ranges
    method = "sobol"                             # sobol | halton | lhs
    n = 16
    seed = 1
    [sample.ranges]
    contact.friction = [0.45, 1.5]               # integer parameters are rounded

    [[plot]]                                     # extra small-multiples figures
    metric = "corrected.final_position_error_rel"
    x = "vehicle.n_rollers"                      # swept keys
    hue = "vehicle.m_roller"
    panel = "scenario.mode"
    file = "rollers_by_mode.png"                 # under the folder's plots/

With both a grid and a sample, every grid point is combined with every sample point.
Everything is validated when the file is read, before any simulation.
"""

from __future__ import annotations

import dataclasses
import fnmatch
import hashlib
import itertools
import json
import math
import os
import tomllib
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from scipy.stats import qmc

from analytic.errors import ParameterError
from mecanum_mj.sweep_space import SCENARIO_DEFAULTS, ParamSpec, Value, param_specs, resolve

TOP_KEYS = ("sweep", "base", "grid", "sample", "plot")
SWEEP_KEYS = ("name", "description", "forms", "metrics", "batch")
SAMPLE_KEYS = ("method", "n", "seed", "ranges")
PLOT_KEYS = ("metric", "x", "hue", "panel", "file", "title")
SAMPLE_METHODS = ("sobol", "halton", "lhs")
RANGE_KEYS = ("start", "stop", "num", "step", "log")
DEFAULT_FORMS = ("lin_shih", "corrected", "corrected_rollers")
DEFAULT_BATCH = 8
MAX_POINTS = 100_000
"""A cap on the number of points: a typo in a range should not plan a year of work."""


def _check_keys(where: str, table: Mapping[str, Any], valid: Sequence[str]) -> None:
    for key in table:
        if key not in valid:
            raise ParameterError(f"{where}.{key}" if where else key, table[key],
                                 f"unknown key; valid keys are {list(valid)}")


def _table(where: str, value: Any) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise ParameterError(where, value, "must be a table")
    return value


def _flatten(where: str, table: Mapping[str, Any], *, leaf_tables: bool) -> dict[str, Any]:
    """``{"vehicle": {"m_b": 9}}`` -> ``{"vehicle.m_b": 9}``; range tables stay leaves."""
    out: dict[str, Any] = {}
    for key, value in table.items():
        if isinstance(value, dict) and not (leaf_tables and "start" in value):
            for sub, leaf in _flatten(f"{where}.{key}", value, leaf_tables=leaf_tables).items():
                out[f"{key}.{sub}"] = leaf
        else:
            out[key] = value
    return out


def _spec(specs: Mapping[str, ParamSpec], where: str, key: str, value: Any) -> ParamSpec:
    if key not in specs:
        raise ParameterError(f"{where}.{key}", value,
                             f"unknown parameter; valid parameters are {sorted(specs)}")
    return specs[key]


@dataclasses.dataclass(frozen=True)
class Axis:
    """One swept parameter of the grid.

    Attributes:
      key: Dotted parameter name.
      values: The values it takes, in file order, at least one.
    """

    key: str
    values: tuple[Value, ...]

    def __post_init__(self) -> None:
        if not self.values:
            raise ParameterError(f"grid.{self.key}", list(self.values),
                                 "an axis needs at least one value")
        if len(set(self.values)) != len(self.values):
            raise ParameterError(f"grid.{self.key}", list(self.values),
                                 "values must be distinct")


@dataclasses.dataclass(frozen=True)
class SampleSpec:
    """A space-filling sample over numeric ranges (``scipy.stats.qmc``).

    Attributes:
      method: ``"sobol"``, ``"halton"`` or ``"lhs"``.
      n: Number of sample points (>= 1).
      seed: Seed of the scrambling, so the sample is reproducible.
      ranges: (key, low, high) per sampled parameter, low < high.
    """

    method: str
    n: int
    seed: int
    ranges: tuple[tuple[str, float, float], ...]

    def __post_init__(self) -> None:
        if self.method not in SAMPLE_METHODS:
            raise ParameterError("sample.method", self.method,
                                 f"must be one of {list(SAMPLE_METHODS)}")
        if isinstance(self.n, bool) or not isinstance(self.n, int) or self.n < 1:
            raise ParameterError("sample.n", self.n, "must be an integer >= 1")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ParameterError("sample.seed", self.seed, "must be an integer >= 0")
        if not self.ranges:
            raise ParameterError("sample.ranges", {}, "a sample needs at least one range")
        for key, low, high in self.ranges:
            if not low < high:
                raise ParameterError(f"sample.ranges.{key}", [low, high], "needs low < high")

    def unit_points(self) -> np.ndarray:
        """The sample in the unit cube, shape (n, len(ranges))."""
        d = len(self.ranges)
        engine: qmc.QMCEngine
        if self.method == "sobol":
            engine = qmc.Sobol(d, scramble=True, rng=self.seed)
        elif self.method == "halton":
            engine = qmc.Halton(d, scramble=True, rng=self.seed)
        else:
            engine = qmc.LatinHypercube(d, rng=self.seed)
        with warnings.catch_warnings():
            # Sobol prefers powers of two; any n is still a valid low-discrepancy prefix.
            warnings.simplefilter("ignore", UserWarning)
            return np.asarray(engine.random(self.n))


@dataclasses.dataclass(frozen=True)
class PlotSpec:
    """An extra figure: ``metric`` against ``x``, a line per ``hue``, a panel per ``panel``.

    Attributes:
      metric: A kept metric.
      x: A swept parameter.
      hue: A swept parameter or None.
      panel: A swept parameter or None.
      file: PNG file name, written under the sweep folder's ``plots/``.
      title: Figure title ("" for the metric name).
    """

    metric: str
    x: str
    hue: str | None
    panel: str | None
    file: str
    title: str = ""

    def __post_init__(self) -> None:
        if not self.file.endswith(".png") or "/" in self.file or self.file.startswith("."):
            raise ParameterError("plot.file", self.file, "must be a plain name ending in .png")


@dataclasses.dataclass(frozen=True)
class Point:
    """One parameter combination of a sweep.

    Attributes:
      index: Position in the sweep's deterministic order.
      varied: The swept values of this point, (key, value) in axis order.
      params: Every value set by the file for this point (base and swept), sorted by key.
      point_id: Stable hash of ``params`` (16 hex digits): the point's key in the results.
    """

    index: int
    varied: tuple[tuple[str, Value], ...]
    params: tuple[tuple[str, Value], ...]
    point_id: str

    @property
    def mapping(self) -> dict[str, Value]:
        """``params`` as a dict."""
        return dict(self.params)


def point_hash(params: Mapping[str, Value]) -> str:
    """Stable 16-hex-digit hash of a flat parameter set (independent of key order)."""
    text = json.dumps({k: params[k] for k in sorted(params)}, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _canonical_hash(data: Any) -> str:
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()


@dataclasses.dataclass(frozen=True)
class SweepConfig:
    """A validated sweep.

    Attributes:
      name: Short name of the sweep.
      description: Free text.
      base: Values for every point unless swept, (key, value) sorted by key.
      axes: The grid axes, in file order (may be empty when a sample is given).
      sample: The space-filling sample, or None.
      forms: Reduced-model forms to compare with the contact model.
      metrics: Names or fnmatch patterns of the metrics to keep.
      batch: Points per contact-model batch (one ``mujoco.rollout`` call).
      plots: Extra small-multiples figures.
      source_hash: SHA-256 of the parsed file (comments and layout do not count).
    """

    name: str
    description: str
    base: tuple[tuple[str, Value], ...]
    axes: tuple[Axis, ...]
    sample: SampleSpec | None
    forms: tuple[str, ...]
    metrics: tuple[str, ...]
    batch: int
    plots: tuple[PlotSpec, ...]
    source_hash: str

    def __post_init__(self) -> None:
        if not self.axes and self.sample is None:
            raise ParameterError("grid", {}, "a sweep needs a [grid] axis or a [sample]")
        if isinstance(self.batch, bool) or not isinstance(self.batch, int) or self.batch < 1:
            raise ParameterError("sweep.batch", self.batch, "must be an integer >= 1")
        if not self.forms:
            raise ParameterError("sweep.forms", list(self.forms), "name at least one form")
        if not self.metrics:
            raise ParameterError("sweep.metrics", list(self.metrics), "name at least one metric")
        if self.n_points > MAX_POINTS:
            raise ParameterError("grid", self.n_points, f"at most {MAX_POINTS} points")

    @property
    def swept_keys(self) -> tuple[str, ...]:
        """Keys of the grid axes then of the sampled ranges."""
        sampled = tuple(k for k, _, _ in self.sample.ranges) if self.sample else ()
        return tuple(a.key for a in self.axes) + sampled

    @property
    def n_points(self) -> int:
        """Number of points of the sweep."""
        n = math.prod(len(a.values) for a in self.axes)
        return n * (self.sample.n if self.sample else 1)

    def points(self) -> tuple[Point, ...]:
        """All points, grid-major (the last axis varies fastest), then sample order."""
        specs = param_specs()
        grid = list(itertools.product(*(a.values for a in self.axes)))
        samples: list[tuple[Value, ...]] = [()]
        if self.sample is not None:
            unit = self.sample.unit_points()
            samples = []
            for row in unit:
                values: list[Value] = []
                for (key, low, high), u in zip(self.sample.ranges, row, strict=True):
                    x = low + float(u) * (high - low)
                    values.append(round(x) if specs[key].kind is int else x)
                samples.append(tuple(values))
        keys = self.swept_keys
        base = dict(self.base)
        out = []
        for i, (g, s) in enumerate(itertools.product(grid, samples)):
            varied = tuple(zip(keys, g + s, strict=True))
            params = {**base, **dict(varied)}
            ordered = tuple((k, params[k]) for k in sorted(params))
            out.append(Point(i, varied, ordered, point_hash(params)))
        return tuple(out)


def _parse_grid_value(key: str, spec: ParamSpec, raw: Any) -> tuple[Value, ...]:
    where = f"grid.{key}"
    if raw == "all" and spec.choices is not None:
        return tuple(spec.choices)
    if isinstance(raw, list):
        return tuple(spec.coerce(v, f"{where}[{i}]") for i, v in enumerate(raw))
    if isinstance(raw, dict):
        if not spec.numeric:
            raise ParameterError(where, raw, "ranges are only for numeric parameters")
        _check_keys(where, raw, RANGE_KEYS)
        start = float(spec.coerce(raw.get("start"), f"{where}.start"))
        stop = float(spec.coerce(raw.get("stop"), f"{where}.stop"))
        if ("num" in raw) == ("step" in raw):
            raise ParameterError(where, raw, "give exactly one of num or step")
        if "num" in raw:
            num = raw["num"]
            if isinstance(num, bool) or not isinstance(num, int) or num < 1:
                raise ParameterError(f"{where}.num", num, "must be an integer >= 1")
            if raw.get("log", False):
                if start <= 0 or stop <= 0:
                    raise ParameterError(where, raw, "a log range needs start, stop > 0")
                xs: np.ndarray = np.geomspace(start, stop, num)
            else:
                xs = np.linspace(start, stop, num)
        else:
            step = float(spec.coerce(raw["step"], f"{where}.step"))
            if step <= 0 or stop < start:
                raise ParameterError(where, raw, "needs step > 0 and stop >= start")
            count = math.floor((stop - start) / step + 1e-9) + 1
            xs = start + step * np.arange(count)
        if spec.kind is int:
            return tuple(dict.fromkeys(round(x) for x in xs))
        return tuple(float(x) for x in xs)
    return (spec.coerce(raw, f"{where}"),)


def _known_metrics(forms: Sequence[str]) -> tuple[str, ...]:
    from mecanum_mj.sweep_eval import metric_names

    return metric_names(tuple(forms))


def _known_forms() -> tuple[str, ...]:
    from analytic.forms import FORMS

    return tuple(FORMS)


def _validate_value(base: Mapping[str, Value], key: str, value: Value, where: str) -> None:
    try:
        resolve({**base, key: value})
    except ParameterError as exc:
        raise ParameterError(where, value, f"{exc.name}={exc.value!r}: {exc.valid}") from exc


def config_from_dict(data: Mapping[str, Any]) -> SweepConfig:
    """Validate a parsed sweep file.

    Raises:
      ParameterError: naming the key, its value and what is valid, for an unknown table
        or parameter, a wrong type, a value out of range, an empty axis or sample.
    """
    _check_keys("", data, TOP_KEYS)
    specs = param_specs()
    head = _table("sweep", data.get("sweep", {}))
    _check_keys("sweep", head, SWEEP_KEYS)

    base: dict[str, Value] = dict(SCENARIO_DEFAULTS)
    for key, raw in _flatten("base", _table("base", data.get("base", {})),
                             leaf_tables=False).items():
        base[key] = _spec(specs, "base", key, raw).coerce(raw, f"base.{key}")
    try:
        resolve(base)
    except ParameterError as exc:
        raise ParameterError(f"base.{exc.name}", exc.value, exc.valid) from exc

    axes = []
    for key, raw in _flatten("grid", _table("grid", data.get("grid", {})),
                             leaf_tables=True).items():
        spec = _spec(specs, "grid", key, raw)
        axis = Axis(key, _parse_grid_value(key, spec, raw))
        for value in axis.values:
            _validate_value(base, key, value, f"grid.{key}")
        axes.append(axis)

    sample = None
    if "sample" in data:
        table = _table("sample", data["sample"])
        _check_keys("sample", table, SAMPLE_KEYS)
        ranges = []
        for key, raw in _flatten("sample.ranges", _table("sample.ranges",
                                                         table.get("ranges", {})),
                                 leaf_tables=False).items():
            spec = _spec(specs, "sample.ranges", key, raw)
            where = f"sample.ranges.{key}"
            if not spec.numeric:
                raise ParameterError(where, raw, "only numeric parameters can be sampled; "
                                     "put categorical ones in [grid]")
            if any(a.key == key for a in axes):
                raise ParameterError(where, raw, "is already a grid axis")
            if not (isinstance(raw, list) and len(raw) == 2):
                raise ParameterError(where, raw, "must be [low, high]")
            low, high = (float(spec.coerce(v, where)) for v in raw)
            for value in (low, high):
                _validate_value(base, key, round(value) if spec.kind is int else value,
                                where)
            ranges.append((key, low, high))
        sample = SampleSpec(str(table.get("method", "sobol")), table.get("n", 0),
                            table.get("seed", 0), tuple(ranges))

    forms = head.get("forms", list(DEFAULT_FORMS))
    if not (isinstance(forms, list) and all(isinstance(f, str) for f in forms)):
        raise ParameterError("sweep.forms", forms, "must be a list of form names")
    known_forms = _known_forms()
    for form in forms:
        if form not in known_forms:
            raise ParameterError("sweep.forms", form, f"must be among {list(known_forms)}")
    metrics = head.get("metrics", ["*"])
    if not (isinstance(metrics, list) and all(isinstance(m, str) for m in metrics)):
        raise ParameterError("sweep.metrics", metrics, "must be a list of metric names")
    known = _known_metrics(forms)
    for pattern in metrics:
        if not fnmatch.filter(known, pattern):
            raise ParameterError("sweep.metrics", pattern,
                                 f"matches no metric; valid metrics are {list(known)}")

    swept = [a.key for a in axes] + ([k for k, _, _ in sample.ranges] if sample else [])
    plots = []
    raw_plots = data.get("plot", [])
    if isinstance(raw_plots, dict):
        raw_plots = [raw_plots]
    if not isinstance(raw_plots, list):
        raise ParameterError("plot", raw_plots, "must be a table or an array of tables")
    for i, raw in enumerate(raw_plots):
        where = f"plot[{i}]"
        table = _table(where, raw)
        _check_keys(where, table, PLOT_KEYS)
        for role in ("x", "hue", "panel"):
            chosen = table.get(role)
            if (role == "x" or chosen is not None) and chosen not in swept:
                raise ParameterError(f"{where}.{role}", chosen,
                                     f"must be a swept key: {swept}")
        metric = table.get("metric")
        if not isinstance(metric, str):
            raise ParameterError(f"{where}.metric", metric, "must name a kept metric")
        if metric not in select_metrics(metrics, known):
            raise ParameterError(f"{where}.metric", metric,
                                 f"must be a kept metric: {list(select_metrics(metrics, known))}")
        plots.append(PlotSpec(metric, table["x"], table.get("hue"), table.get("panel"),
                              str(table.get("file", f"plot_{i}.png")),
                              str(table.get("title", ""))))

    config = SweepConfig(
        name=str(head.get("name", "sweep")),
        description=str(head.get("description", "")),
        base=tuple((k, base[k]) for k in sorted(base)),
        axes=tuple(axes),
        sample=sample,
        forms=tuple(forms),
        metrics=tuple(metrics),
        batch=head.get("batch", DEFAULT_BATCH),
        plots=tuple(plots),
        source_hash=_canonical_hash(data),
    )
    _check_combinations(config)
    return config


def _check_combinations(config: SweepConfig) -> None:
    """Reject a grid value that is invalid in every point it appears in (in combination
    with the other axes, e.g. a scenario argument its kind does not take). Combinations
    that fail only for some points are recorded as ``invalid`` points when the sweep runs.
    """
    valid_with: dict[tuple[str, Value], bool] = {}
    first_error: dict[tuple[str, Value], ParameterError] = {}
    grid_keys = {a.key for a in config.axes}
    for point in config.points():
        err: ParameterError | None = None
        try:
            resolve(point.mapping)
        except ParameterError as exc:
            err = exc
        for key, value in point.varied:
            if key not in grid_keys:
                continue
            valid_with[(key, value)] = valid_with.get((key, value), False) or err is None
            if err is not None:
                first_error.setdefault((key, value), err)
    for (key, value), ok in valid_with.items():
        if not ok:
            first = first_error[(key, value)]
            raise ParameterError(f"grid.{key}", value,
                                 f"no point with this value is valid: {first.name}="
                                 f"{first.value!r}: {first.valid}")


def load_config(path: str | os.PathLike[str]) -> SweepConfig:
    """Read and validate a sweep TOML file.

    Raises:
      ParameterError: for a missing file, invalid TOML or an invalid sweep (see
        :func:`config_from_dict`).
    """
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError as exc:
        raise ParameterError("path", os.fspath(path), "no such sweep file") from exc
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError("path", os.fspath(path), f"is not valid TOML: {exc}") from exc
    return config_from_dict(data)


def select_metrics(patterns: Sequence[str], names: Sequence[str]) -> tuple[str, ...]:
    """The metric names matching any pattern, in the order of ``names``."""
    return tuple(n for n in names if any(fnmatch.fnmatchcase(n, p) for p in patterns))
