"""Exceptions shared by the reduced model and the contact model."""

from __future__ import annotations

import math
from typing import Any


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
