"""A parameter sweep as described by a TOML file: base values, a grid and/or a
space-filling sample, the model forms to compare and the metrics to keep.

File layout (every table but ``[sweep]`` optional)::

    [sweep]
    name = "rollers_by_mode"
    vehicle = "fitted.toml"                      # a vehicle file (as fit writes), relative
                                                 # to this file; [base] and the axes override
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
import json
import math
import os
import tomllib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from analytic.core.errors import ParameterError, check_integer
from mecanum_mj.comparison import DEFAULT_FORMS, MODEL_NAMES, metric_names
from mecanum_mj.files import read_input
from mecanum_mj.fit.vehicle_file import read_vehicle
from mecanum_mj.sweep.grid import (
    MAX_POINTS,
    Axis,
    Point,
    SampleSpec,
    expand,
    parse_axis,
    point_hash,
)
from mecanum_mj.sweep.space import (
    SCENARIO_DEFAULTS,
    ParamSpec,
    Value,
    param_specs,
    resolve_point,
)
from mecanum_mj.sweep.tracking import tracking_metric_names
from mecanum_mj.tracking import PATH_NAMES

__all__ = ["Axis", "PlotSpec", "Point", "SampleSpec", "SweepConfig", "all_metric_names",
           "config_from_dict",
           "find_sweep", "load_config", "point_hash", "select_metrics", "shipped_sweeps"]

TOP_KEYS = ("sweep", "base", "grid", "sample", "plot")
SWEEP_KEYS = ("name", "description", "forms", "metrics", "batch", "vehicle")
SAMPLE_KEYS = ("method", "n", "seed", "ranges")
PLOT_KEYS = ("metric", "x", "hue", "panel", "file", "title")
DEFAULT_BATCH = 8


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


def _meant(key: str, specs: Mapping[str, ParamSpec]) -> list[str]:
    """The known keys an unknown ``key`` most likely means: the same field under another
    namespace (``scenario.n_rollers``: ``vehicle.n_rollers``) or a key written into the
    field (``scenario.contact_preset``: ``contact.preset``)."""
    field = key.partition(".")[2]
    return [k for k in specs if k != key and field in (k.partition(".")[2],
                                                        k.replace(".", "_"))]


def _spec(specs: Mapping[str, ParamSpec], where: str, key: str, value: Any) -> ParamSpec:
    if key not in specs:
        meant = _meant(key, specs)
        hint = f"; did you mean {' or '.join(map(repr, meant))}?" if meant else ""
        raise ParameterError(f"{where}.{key}", value,
                             f"unknown parameter{hint} valid parameters are {sorted(specs)}")
    return specs[key]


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
      forms: Models to compare with the contact model: reduced-model forms and
        ``finite_rollers`` (:data:`mecanum_mj.comparison.MODEL_NAMES`).
      metrics: Names or fnmatch patterns of the metrics to keep.
      batch: Points per contact-model batch (one ``mujoco.rollout`` call).
      plots: Extra small-multiples figures.
      source_hash: SHA-256 of the parsed file (comments and layout do not count) and of
        the values of the vehicle file it names.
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
        check_integer("sweep.batch", self.batch, 1)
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
        return expand(dict(self.base), self.axes, self.sample)


def all_metric_names(forms: Sequence[str]) -> tuple[str, ...]:
    """Every metric a point may record: the comparison metrics
    (:func:`mecanum_mj.comparison.metric_names`), then those of track points
    (:func:`mecanum_mj.sweep.tracking.tracking_metric_names`)."""
    return metric_names(tuple(forms)) + tracking_metric_names(tuple(forms))


def _known_forms() -> tuple[str, ...]:
    return MODEL_NAMES


def _validate_value(base: Mapping[str, Value], key: str, value: Value, where: str) -> None:
    try:
        resolve_point({**base, key: value})
    except ParameterError as exc:
        raise ParameterError(where, value, f"{exc.name}={exc.value!r}: {exc.valid}") from exc


def _anchor(key: str, value: Value, root: Path | None) -> Value:
    """A relative ``scenario.path`` is relative to the sweep file's folder (a built-in
    desired path's name stays a name)."""
    if key == "scenario.path" and root is not None and isinstance(value, str) \
            and value not in PATH_NAMES and not Path(value).is_absolute():
        return str(root / value)
    return value


VEHICLE_KEY = "sweep.vehicle"
"""The sweep key naming a vehicle file (:func:`mecanum_mj.fit.read_vehicle`)."""


def _vehicle_base(head: Mapping[str, Any], specs: Mapping[str, ParamSpec],
                  root: Path | None) -> dict[str, Value]:
    """The ``vehicle.*`` values of the vehicle file ``[sweep] vehicle`` names (relative to
    ``root``), every field as a base value; empty without the key.

    Raises:
      ParameterError: the key is not a string, the file is not a vehicle file, or it holds
        what a sweep point cannot carry (four different wheel frictions, a roller
        handedness), naming the key and the field.
    """
    raw = head.get("vehicle")
    if raw is None:
        return {}
    if not isinstance(raw, str) or not raw:
        raise ParameterError(VEHICLE_KEY, raw, "must be the path of a vehicle file (TOML, "
                             "as mecanum-mj fit writes), relative to the sweep file")
    path = Path(raw) if root is None or Path(raw).is_absolute() else root / raw
    if not path.is_file():
        raise ParameterError(VEHICLE_KEY, raw, f"is not a file ({path} is "
                             f"{'a folder' if path.is_dir() else 'missing'}); give a vehicle "
                             "file relative to the sweep file")
    vehicle = read_vehicle(path, VEHICLE_KEY)
    out: dict[str, Value] = {}
    for field in dataclasses.fields(vehicle):
        value = getattr(vehicle, field.name)
        key = f"vehicle.{field.name}"
        if value is None:
            continue
        if field.name == "f":
            if len(set(value)) != 1:
                raise ParameterError(VEHICLE_KEY, raw, f"sets f = {list(value)}; a sweep point "
                                     "carries one Coulomb friction for all four wheels")
            value = value[0]
        if key not in specs:
            raise ParameterError(VEHICLE_KEY, raw, f"sets {field.name} = {value!r}, which a "
                                 "sweep point cannot carry; remove it from the file")
        out[key] = specs[key].coerce(getattr(value, "value", value), f"{VEHICLE_KEY}: {key}")
    return out


def _parse_base(data: Mapping[str, Any], specs: Mapping[str, ParamSpec],
                root: Path | None, vehicle: Mapping[str, Value]) -> dict[str, Value]:
    base: dict[str, Value] = {**SCENARIO_DEFAULTS, **vehicle}
    for key, raw in _flatten("base", _table("base", data.get("base", {})),
                             leaf_tables=False).items():
        value = _spec(specs, "base", key, raw).coerce(raw, f"base.{key}")
        base[key] = _anchor(key, value, root)
    try:
        resolve_point(base)
    except ParameterError as exc:
        raise ParameterError(f"base.{exc.name}", exc.value, exc.valid) from exc
    return base


def _parse_grid(data: Mapping[str, Any], specs: Mapping[str, ParamSpec],
                base: Mapping[str, Value], root: Path | None) -> tuple[Axis, ...]:
    axes = []
    for key, raw in _flatten("grid", _table("grid", data.get("grid", {})),
                             leaf_tables=True).items():
        spec = _spec(specs, "grid", key, raw)
        axis = Axis(key, tuple(_anchor(key, v, root) for v in parse_axis(key, spec, raw)))
        for value in axis.values:
            _validate_value(base, key, value, f"grid.{key}")
        axes.append(axis)
    return tuple(axes)


def _parse_sample(data: Mapping[str, Any], specs: Mapping[str, ParamSpec],
                  base: Mapping[str, Value], axes: tuple[Axis, ...]) -> SampleSpec | None:
    if "sample" not in data:
        return None
    table = _table("sample", data["sample"])
    _check_keys("sample", table, SAMPLE_KEYS)
    ranges = []
    for key, raw in _flatten("sample.ranges", _table("sample.ranges", table.get("ranges", {})),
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
            _validate_value(base, key, round(value) if spec.kind is int else value, where)
        ranges.append((key, low, high))
    return SampleSpec(str(table.get("method", "sobol")), table.get("n", 0),
                      table.get("seed", 0), tuple(ranges))


def _string_list(where: str, value: Any) -> list[str]:
    if not (isinstance(value, list) and all(isinstance(v, str) for v in value)):
        raise ParameterError(where, value, "must be a list of names")
    return value


def _parse_forms_and_metrics(head: Mapping[str, Any]) -> tuple[list[str], list[str],
                                                               tuple[str, ...]]:
    """(forms, metric patterns, every metric name those forms record)."""
    forms = _string_list("sweep.forms", head.get("forms", list(DEFAULT_FORMS)))
    known_forms = _known_forms()
    for form in forms:
        if form not in known_forms:
            raise ParameterError("sweep.forms", form, f"must be among {list(known_forms)}")
    metrics = _string_list("sweep.metrics", head.get("metrics", ["*"]))
    known = all_metric_names(forms)
    for pattern in metrics:
        if not fnmatch.filter(known, pattern):
            raise ParameterError("sweep.metrics", pattern,
                                 f"matches no metric; valid metrics are {list(known)}")
    return forms, metrics, known


def _parse_plots(data: Mapping[str, Any], swept: Sequence[str],
                 kept: Sequence[str]) -> tuple[PlotSpec, ...]:
    raw_plots = data.get("plot", [])
    if isinstance(raw_plots, dict):
        raw_plots = [raw_plots]
    if not isinstance(raw_plots, list):
        raise ParameterError("plot", raw_plots, "must be a table or an array of tables")
    plots = []
    for i, raw in enumerate(raw_plots):
        where = f"plot[{i}]"
        table = _table(where, raw)
        _check_keys(where, table, PLOT_KEYS)
        for role in ("x", "hue", "panel"):
            chosen = table.get(role)
            if (role == "x" or chosen is not None) and chosen not in swept:
                raise ParameterError(f"{where}.{role}", chosen,
                                     f"must be a swept key: {list(swept)}")
        metric = table.get("metric")
        if not isinstance(metric, str) or metric not in kept:
            raise ParameterError(f"{where}.metric", metric,
                                 f"must be a kept metric: {list(kept)}")
        plots.append(PlotSpec(metric, table["x"], table.get("hue"), table.get("panel"),
                              str(table.get("file", f"plot_{i}.png")),
                              str(table.get("title", ""))))
    return tuple(plots)


def config_from_dict(data: Mapping[str, Any], *, root: Path | None = None) -> SweepConfig:
    """Validate a parsed sweep file.

    Args:
      data: The parsed TOML.
      root: Folder that relative ``scenario.path`` and ``[sweep] vehicle`` values are
        relative to (the sweep file's; None: the working directory).

    Raises:
      ParameterError: naming the key, its value and what is valid, for an unknown table
        or parameter, a wrong type, a value out of range, an empty axis or sample, or a
        grid value with which no point is valid.
    """
    _check_keys("", data, TOP_KEYS)
    specs = param_specs()
    head = _table("sweep", data.get("sweep", {}))
    _check_keys("sweep", head, SWEEP_KEYS)
    vehicle = _vehicle_base(head, specs, root)
    base = _parse_base(data, specs, root, vehicle)
    axes = _parse_grid(data, specs, base, root)
    sample = _parse_sample(data, specs, base, axes)
    forms, metrics, known = _parse_forms_and_metrics(head)
    swept = [a.key for a in axes] + ([k for k, _, _ in sample.ranges] if sample else [])
    config = SweepConfig(
        name=str(head.get("name", "sweep")),
        description=str(head.get("description", "")),
        base=tuple((k, base[k]) for k in sorted(base)),
        axes=axes,
        sample=sample,
        forms=tuple(forms),
        metrics=tuple(metrics),
        batch=head.get("batch", DEFAULT_BATCH),
        plots=_parse_plots(data, swept, select_metrics(metrics, known)),
        # The vehicle file's values count, not only its name.
        source_hash=_canonical_hash({**data, VEHICLE_KEY: vehicle} if vehicle else data),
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
            resolve_point(point.mapping)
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


SHIPPED_DIR = Path(__file__).resolve().parent / "sweeps"
"""The example sweeps shipped with the package (``mecanum_mj/sweep/sweeps/*.toml``)."""


def shipped_sweeps() -> dict[str, Path]:
    """Name -> path of every shipped sweep file."""
    return {p.stem: p for p in sorted(SHIPPED_DIR.glob("*.toml"))}


def find_sweep(name_or_path: str | os.PathLike[str]) -> Path:
    """A sweep file by path, or by the name of a shipped sweep (``"rollers_by_mode"``).

    Raises:
      ParameterError: neither a file nor a shipped name (the message lists the names).
    """
    path = Path(name_or_path)
    if path.exists():  # what is not a regular file is refused when read
        return path
    shipped = shipped_sweeps()
    if str(name_or_path) in shipped:
        return shipped[str(name_or_path)]
    raise ParameterError("path", os.fspath(name_or_path),
                         f"no such sweep file, nor a shipped sweep: {sorted(shipped)}")


def load_config(path: str | os.PathLike[str]) -> SweepConfig:
    """Read and validate a sweep TOML file (a path, or a shipped sweep's name).

    Raises:
      ParameterError: for a missing file, invalid TOML or an invalid sweep (see
        :func:`config_from_dict`).
    """
    path = find_sweep(path)
    text = read_input(path, "sweep file")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError("path", os.fspath(path), f"is not valid TOML: {exc}") from exc
    return config_from_dict(data, root=path.resolve().parent)


def select_metrics(patterns: Sequence[str], names: Sequence[str]) -> tuple[str, ...]:
    """The metric names matching any pattern, in the order of ``names``."""
    return tuple(n for n in names if any(fnmatch.fnmatchcase(n, p) for p in patterns))
