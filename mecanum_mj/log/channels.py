"""The per-step signals of a run's MCAP file in their two channel layouts, one class each:
typed ``/<model>/state``, ``/torques`` and ``/errors`` (:class:`PerModelSignals`), or one
JSON ``/state`` (:class:`CombinedSignals`); their fields: ``docs/mcap.md``."""

from __future__ import annotations

import enum
from collections.abc import Sequence
from typing import Any

from analytic.core.errors import ParameterError
from analytic.core.params import WHEEL_NAMES
from mecanum_mj.log.frames import Write
from mecanum_mj.log.registry import ChannelRegistry
from mecanum_mj.log.signals import SignalSchema


class ChannelLayout(enum.StrEnum):
    """Channel layout of the per-step signals."""

    PER_MODEL = "per_model"
    """One typed (protobuf) ``/<model>/state`` channel per model, plus ``/torques`` and
    ``/errors``."""
    COMBINED = "combined"
    """One nested JSON ``/state`` channel."""


LAYOUTS = tuple(ChannelLayout)
"""Channel layouts of the per-step signals (:class:`ChannelLayout`)."""

STATE_FIELDS: tuple[tuple[str, str], ...] = (
    ("x", "x of G in {I} [m]"),
    ("y", "y of G in {I} [m]"),
    ("theta", "Yaw of {R} in {I}, counter-clockwise from above, continuous [rad]"),
    ("xdot", "Velocity of G along X_I [m/s]"),
    ("ydot", "Velocity of G along Y_I [m/s]"),
    ("thetadot", "Yaw rate [rad/s]"),
    ("u", "Velocity of G along X_R (right) [m/s]"),
    ("v", "Velocity of G along Y_R (forward) [m/s]"),
    ("z", "Height of the chassis frame above the floor [m]"),
    *((f"phi_{w}", f"Angle of wheel {w}, clockwise looking outward [rad]") for w in WHEEL_NAMES),
    *((f"phidot_{w}", f"Speed of wheel {w}, clockwise looking outward [rad/s]")
      for w in WHEEL_NAMES),
    *((f"tau_{w}", f"Torque on wheel {w}, clockwise looking outward [N m]") for w in WHEEL_NAMES),
)
"""Fields of one model's state, in the order :meth:`ModelFrames.write
<mecanum_mj.log.frames.ModelFrames.write>` returns them."""
ERROR_FIELDS: tuple[tuple[str, str], ...] = (
    ("dx", "x minus the reference's x [m]"),
    ("dy", "y minus the reference's y [m]"),
    ("dpos", "Distance from the reference's G [m]"),
    ("dtheta", "Heading minus the reference's heading, not wrapped [rad]"),
    ("dthetadot", "Yaw rate minus the reference's yaw rate [rad/s]"),
)
"""Pose errors of each model but the reference, against the reference."""
TORQUE_FIELDS: tuple[tuple[str, str], ...] = tuple(
    (f"tau_{w}", f"Torque on wheel {w} of the reference model (clockwise looking outward) "
     "[N m]") for w in WHEEL_NAMES)
"""The reference model's applied wheel torques."""

JSON_SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"
"""The JSON Schema draft every ``jsonschema`` channel's schema declares."""


def error_fields(models: Sequence[str], extra: Sequence[tuple[str, str]]
                 ) -> list[tuple[str, str]]:
    """The fields of ``/errors``: :data:`ERROR_FIELDS` of each model but the first
    (``<model>_<name>``), then the ``extra`` (name, unit) signals.

    Raises:
      ParameterError: an extra name is one of the pose errors'.
    """
    fields = [(f"{m}_{name}", f"{m}: {desc}") for m in models[1:] for name, desc in ERROR_FIELDS]
    taken = {name for name, _ in fields}
    for name, _ in extra:
        if name in taken:
            raise ParameterError("extra_errors", name, "the writer already logs this "
                                 f"pose error; extra names must avoid {sorted(taken)}")
    return fields + [(name, f"[{unit}]") for name, unit in extra]


class PerModelSignals:
    """:attr:`ChannelLayout.PER_MODEL`: ``/<model>/state`` (``mecanum_mj.ModelState``) per
    model, ``/torques`` (``mecanum_mj.WheelTorques``) and, when there are errors,
    ``/errors`` (``mecanum_mj.PoseErrors``), each protobuf (:mod:`mecanum_mj.log.signals`).

    Args:
      channels: The file's channels; these are registered on it.
      models: Model names, the reference first.
      errors: The fields of ``/errors`` (:func:`error_fields`); none: no ``/errors``.
    """

    def __init__(self, channels: ChannelRegistry, models: Sequence[str],
                 errors: Sequence[tuple[str, str]]) -> None:
        state = SignalSchema.numbers("ModelState", STATE_FIELDS)
        encoders = channels.encoders
        self._states = [(ch, encoders[ch]) for ch in
                        [channels.signal(f"/{m}/state", state) for m in models]]
        torque = channels.signal("/torques", SignalSchema.numbers("WheelTorques",
                                                                  TORQUE_FIELDS))
        self._torques = (torque, encoders[torque])
        self._errors = None
        if errors:
            channel = channels.signal("/errors", SignalSchema.numbers("PoseErrors", errors))
            self._errors = (channel, encoders[channel])

    def write(self, write: Write, states: Sequence[Sequence[float]], torques: Sequence[float],
              errors: Sequence[float]) -> None:
        """Write one step: each model's state, the reference's torques and the errors."""
        for (channel, encoder), state in zip(self._states, states, strict=True):
            write(channel, encoder.encode(state))
        channel, encoder = self._torques
        write(channel, encoder.encode(torques))
        if self._errors is not None:
            channel, encoder = self._errors
            write(channel, encoder.encode(errors))


def _json_schema_object(title: str, fields: Sequence[tuple[str, str]]) -> dict[str, Any]:
    return {
        "title": title,
        "type": "object",
        "properties": {name: {"type": "number", "description": desc} for name, desc in fields},
        "required": [name for name, _ in fields],
        "additionalProperties": False,
    }


def _json_template(names: Sequence[str]) -> str:
    """A %-format string writing ``names`` as a JSON object of numbers, 10 significant
    digits (1e-10 relative: far below what a plot resolves, and half the formatting cost of
    the 17 digits that round-trip a float64)."""
    return "{" + ",".join(f'"{name}":%.10g' for name in names) + "}"


class CombinedSignals:
    """:attr:`ChannelLayout.COMBINED`: one JSON ``/state`` message per step (``jsonschema``,
    Draft 2020-12, ``mecanum_mj.RunState``), ``{"<model>": {...}, ..., "torques": {...},
    "errors": {...}}`` with the fields of :class:`PerModelSignals`.

    Args:
      channels: The file's channels; ``/state`` is registered on it.
      models: Model names, the reference first; ``torques`` and ``errors`` are reserved.
      errors: The fields of ``errors`` (:func:`error_fields`); none: no ``errors``.

    Raises:
      ParameterError: a model is named ``torques`` or ``errors``.
    """

    def __init__(self, channels: ChannelRegistry, models: Sequence[str],
                 errors: Sequence[tuple[str, str]]) -> None:
        groups: list[tuple[str, str, Sequence[tuple[str, str]]]] = [
            (m, "mecanum_mj.ModelState", STATE_FIELDS) for m in models]
        groups.append(("torques", "mecanum_mj.WheelTorques", TORQUE_FIELDS))
        if errors:
            groups.append(("errors", "mecanum_mj.PoseErrors", errors))
        keys = [g[0] for g in groups]
        if len(set(keys)) != len(keys):
            raise ParameterError("models", tuple(models), "the combined layout reserves "
                                 "the names 'torques' and 'errors'")
        schema = {"$schema": JSON_SCHEMA_DIALECT, "title": "mecanum_mj.RunState",
                  "type": "object",
                  "properties": {key: _json_schema_object(title, fields)
                                 for key, title, fields in groups},
                  "required": keys, "additionalProperties": False}
        self._channel = channels.json("/state", "mecanum_mj.RunState", schema)
        self._template = "{" + ",".join(
            f'"{key}":{_json_template([n for n, _ in fields])}'
            for key, _, fields in groups) + "}"

    def write(self, write: Write, states: Sequence[Sequence[float]], torques: Sequence[float],
              errors: Sequence[float]) -> None:
        """Write one step: each model's state, the reference's torques and the errors."""
        values: list[float] = []
        for state in states:
            values += state
        values += torques
        values += errors
        write(self._channel, (self._template % tuple(values)).encode())


def step_signals(layout: ChannelLayout, channels: ChannelRegistry, models: Sequence[str],
                 errors: Sequence[tuple[str, str]]) -> PerModelSignals | CombinedSignals:
    """The per-step signals of ``layout``, registered on ``channels``."""
    kind = PerModelSignals if layout is ChannelLayout.PER_MODEL else CombinedSignals
    return kind(channels, models, errors)


__all__ = ["ERROR_FIELDS", "JSON_SCHEMA_DIALECT", "LAYOUTS", "STATE_FIELDS", "TORQUE_FIELDS",
           "ChannelLayout", "CombinedSignals", "PerModelSignals", "error_fields",
           "step_signals"]
