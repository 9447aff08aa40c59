"""The errors every model raises, and the checks that refuse a bad parameter naming it, its
value and the valid range."""

from __future__ import annotations

import contextlib
import functools
import inspect
import math
import numbers
from collections.abc import Callable, Iterator, Mapping
from typing import Any, ParamSpec, TypeVar

import numpy as np


class MecanumError(Exception):
    """Base class of every error this project raises on purpose."""


class ParameterError(MecanumError, ValueError):
    """A parameter is out of its valid range, of the wrong shape, or unknown.

    The message names the parameter, the value given and what is valid.
    """

    def __init__(self, name: str, value: Any, valid: str) -> None:
        self.name = name
        self.value = value
        self.valid = valid
        super().__init__(f"{name}={value!r} is invalid: {valid}")

    def __reduce__(self) -> tuple[type[ParameterError], tuple[str, Any, str]]:
        """Pickle by the three constructor arguments (worker processes return errors)."""
        return (type(self), (self.name, self.value, self.valid))


class SimulationError(MecanumError, RuntimeError):
    """A run diverged, produced NaN, or MuJoCo raised a warning.

    The message says when (simulated time) and where (body, joint or state).
    """


def check_positive(name: str, value: float, unit: str = "") -> None:
    """Raise :class:`ParameterError` unless ``value`` is a finite number > 0."""
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        suffix = f" {unit}" if unit else ""
        raise ParameterError(name, value, f"must be a finite number > 0{suffix}")


def check_range(
    name: str,
    value: float,
    low: float,
    high: float,
    *,
    low_open: bool = False,
    high_open: bool = False,
    unit: str = "",
) -> None:
    """Raise :class:`ParameterError` unless ``low <= value <= high`` (ends open as asked)."""
    ok = isinstance(value, (int, float)) and math.isfinite(value)
    if ok:
        ok = (value > low if low_open else value >= low) and (
            value < high if high_open else value <= high
        )
    if not ok:
        left = "(" if low_open else "["
        right = ")" if high_open else "]"
        suffix = f" {unit}" if unit else ""
        raise ParameterError(name, value, f"must lie in {left}{low:g}, {high:g}{right}{suffix}")


def is_integer(value: Any) -> bool:
    """Whether ``value`` is an integer (Python or numpy), not a bool."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool | np.bool_)


def check_integer(name: str, value: Any, low: int, high: int | None = None, *,
                  unit: str = "") -> int:
    """``value`` as an ``int`` (numpy integers accepted, bools refused); ParameterError
    unless it is an integer >= ``low`` (and <= ``high``, given; ``unit`` names what it
    counts in the message)."""
    if high is None:
        if not is_integer(value) or int(value) < low:
            raise ParameterError(name, value, f"must be an integer >= {low}")
    elif not is_integer(value) or not low <= int(value) <= high:
        suffix = f" {unit}" if unit else ""
        raise ParameterError(name, value, f"must be an integer in [{low}, {high}]{suffix}")
    return int(value)


def float_array(name: str, value: Any, what: str = "numbers") -> np.ndarray:
    """``value`` as a float array; ParameterError (not a bare ValueError or TypeError) when
    it holds something that is not a number."""
    if isinstance(value, str | bytes):
        raise ParameterError(name, value, f"must be {what}, not text")
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(name, value, f"must be {what}") from None


def check_work(name: str, value: Any, count: float, bound: float, what: str, *,
               valid: str = "") -> None:
    """Refuse, before any work, a request of ``count`` units of work (steps, samples,
    points) above ``bound``, naming the bound.

    Args:
      name: The parameter to blame.
      value: Its value.
      count: The work it asks for.
      bound: The most accepted.
      what: The unit of work and how it was counted, e.g. "contact steps (duration /
        timestep)".
      valid: What values are valid, said after the bound (e.g. "at most 2500 s at this
        timestep").
    """
    if not count <= bound:
        raise ParameterError(name, value, f"asks for {count:.3g} {what}, above the bound of "
                             f"{bound:.3g}" + (f"; valid: {valid}" if valid else ""))


@contextlib.contextmanager
def parameters_named(names: Mapping[str, str]) -> Iterator[None]:
    """Within the block, a :class:`ParameterError` of a parameter in ``names`` is raised
    again under the name it maps to (the command-line option or the sweep key that set
    it: ``t_end`` as ``--duration``), its value and valid range unchanged."""
    try:
        yield
    except ParameterError as exc:
        if exc.name not in names:
            raise
        raise ParameterError(names[exc.name], exc.value, exc.valid) from None


P = ParamSpec("P")
R = TypeVar("R")


def keywords_checked(fn: Callable[P, R], hint: str = "") -> Callable[P, R]:
    """Wrap ``fn`` so that an unknown, repeated or missing argument raises
    :class:`ParameterError` naming it and listing the valid names (and ``hint``, how to
    fix it), instead of Python's ``TypeError``."""
    signature = inspect.signature(fn)
    owner = getattr(fn, "__qualname__", "the call").removesuffix(".__init__")
    valid = [p for p in signature.parameters if p != "self"]

    @functools.wraps(fn)
    def checked(*args: P.args, **kwargs: P.kwargs) -> R:
        try:
            signature.bind(*args, **kwargs)
        except TypeError as exc:
            unknown = [k for k in kwargs if k not in signature.parameters]
            name, value = (unknown[0], kwargs[unknown[0]]) if unknown else (owner, str(exc))
            problem = "is no argument" if unknown else "wrong arguments"
            raise ParameterError(name, value, f"{problem} of {owner}; valid: {', '.join(valid)}"
                                 + (f"; {hint}" if hint else "")) from None
        return fn(*args, **kwargs)

    return checked
