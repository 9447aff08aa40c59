"""The points of a sweep: grid axes (value lists or ranges), a space-filling sample over
numeric ranges (``scipy.stats.qmc``), their product, and the stable key of each point."""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import warnings
from collections.abc import Mapping
from typing import Any

import numpy as np
from scipy.stats import qmc

from analytic.core.errors import ParameterError, check_integer, check_work
from mecanum_mj.sweep.space import ParamSpec, Value, param_specs

SAMPLE_METHODS = ("sobol", "halton", "lhs")
RANGE_KEYS = ("start", "stop", "num", "step", "log")
MAX_POINTS = 100_000
"""Most points of one sweep (grid times sample), and so most values on one axis: a typo in
a range should not plan a year of work."""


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
        check_integer("sample.n", self.n, 1)
        check_work("sample.n", self.n, self.n, MAX_POINTS, "sample points")
        check_integer("sample.seed", self.seed, 0)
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


def expand(base: Mapping[str, Value], axes: tuple[Axis, ...],
           sample: SampleSpec | None) -> tuple[Point, ...]:
    """Every point: the grid (cartesian product of ``axes``, last fastest) times the
    sample points, each on top of ``base``. Sampled integer parameters are rounded."""
    specs = param_specs()
    grid = list(itertools.product(*(a.values for a in axes)))
    samples: list[tuple[Value, ...]] = [()]
    if sample is not None:
        samples = []
        for row in sample.unit_points():
            values: list[Value] = []
            for (key, low, high), u in zip(sample.ranges, row, strict=True):
                x = low + float(u) * (high - low)
                values.append(round(x) if specs[key].kind is int else x)
            samples.append(tuple(values))
    keys = tuple(a.key for a in axes) + (tuple(k for k, _, _ in sample.ranges)
                                         if sample else ())
    out = []
    for i, (g, s) in enumerate(itertools.product(grid, samples)):
        varied = tuple(zip(keys, g + s, strict=True))
        params = {**base, **dict(varied)}
        ordered = tuple((k, params[k]) for k in sorted(params))
        out.append(Point(i, varied, ordered, point_hash(params)))
    return tuple(out)


def _check_range_keys(where: str, table: Mapping[str, Any]) -> None:
    for key in table:
        if key not in RANGE_KEYS:
            raise ParameterError(f"{where}.{key}", table[key],
                                 f"unknown key; valid keys are {list(RANGE_KEYS)}")


def parse_axis(key: str, spec: ParamSpec, raw: Any) -> tuple[Value, ...]:
    """The values of one grid axis: a list, a range table (``start``, ``stop`` and
    ``num`` (linspace; ``log = true`` for geomspace) or ``step``), ``"all"`` for every
    choice of a categorical parameter, or a single value.

    Raises:
      ParameterError: naming ``grid.<key>`` for a wrong type or a malformed range.
    """
    where = f"grid.{key}"
    if raw == "all" and spec.choices is not None:
        return tuple(spec.choices)
    if isinstance(raw, list):
        return tuple(spec.coerce(v, f"{where}[{i}]") for i, v in enumerate(raw))
    if isinstance(raw, dict):
        if not spec.numeric:
            raise ParameterError(where, raw, "ranges are only for numeric parameters")
        _check_range_keys(where, raw)
        start = float(spec.coerce(raw.get("start"), f"{where}.start"))
        stop = float(spec.coerce(raw.get("stop"), f"{where}.stop"))
        if ("num" in raw) == ("step" in raw):
            raise ParameterError(where, raw, "give exactly one of num or step")
        if "num" in raw:
            num = raw["num"]
            check_integer(f"{where}.num", num, 1)
            check_work(f"{where}.num", num, num, MAX_POINTS, "values on one axis")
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
            check_work(f"{where}.step", step, (stop - start) / step + 1, MAX_POINTS,
                       "values on one axis ((stop - start) / step + 1)")
            count = math.floor((stop - start) / step + 1e-9) + 1
            xs = start + step * np.arange(count)
        if spec.kind is int:
            return tuple(dict.fromkeys(round(x) for x in xs))
        return tuple(float(x) for x in xs)
    return (spec.coerce(raw, f"{where}"),)
