"""The parameter space a sweep can vary: every field of the vehicle, of the contact model and
of the scenario, under one dotted name each (``vehicle.m_roller``, ``contact.timestep``,
``scenario.mode``), and how a flat set of such values becomes the objects both models run.

A ``scenario.kind = "track"`` point is a closed-loop tracking run (:mod:`mecanum_mj.tracking`)
instead: ``scenario.path`` (tour, circle, figure_eight or a CSV file), ``scenario.controller``,
``scenario.design_form`` and ``scenario.duration`` choose it, and
the ``control.*`` keys set the loop (``control_rate``, ``torque_limit``), the gains of the
chosen law (:class:`~analytic.tracking.control.ComputedTorqueGains` or
:class:`~analytic.tracking.control.AdaptiveGains` fields) and the sensor noise
(:class:`~analytic.tracking.control.SensorNoise` fields, ``control.seed`` its seed). Its contact
model is ``contact.preset``'s (default ``reference``) with any ``contact.*`` changes, its step
shortened where needed to divide the control period.

Values are checked by the dataclasses' own ``__post_init__``: this module only converts
types (TOML integers to floats where a float is meant, a scalar friction force to all four
wheels) and names the sweep key in the error.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import types
import typing
from collections.abc import Mapping
from typing import Any

from analytic.core.bounds import check_steps
from analytic.core.errors import MecanumError, ParameterError, parameters_named
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.reduced.forms import FORMS
from analytic.tracking.control import (
    AdaptiveGains,
    ComputedTorqueGains,
    ControllerKind,
    LoopSettings,
    SensorNoise,
)
from mecanum_mj import scenarios
from mecanum_mj.model.params import (
    DEFAULT_PRESET,
    PRESET_OPTIONS,
    BuildParams,
    ContactParams,
    ContactSoftness,
    SolverParams,
)
from mecanum_mj.scenarios import Scenario
from mecanum_mj.tracking import DEFAULT_PARAMS, TrackSpec, contact_for

Value = bool | int | float | str
"""A parameter value as it appears in a sweep file and in the results table."""

SCENARIO_KINDS = ("mode", "tour", "coast", "csv", "track")
"""Scenario constructors of :mod:`mecanum_mj.scenarios` a sweep can name."""


@dataclasses.dataclass(frozen=True)
class ParamSpec:
    """One parameter a sweep may set.

    Attributes:
      key: Dotted name, ``namespace.field``.
      kind: Python type of a single value: ``bool``, ``int``, ``float`` or ``str``.
      choices: The allowed values for a categorical parameter, else None.
    """

    key: str
    kind: type
    choices: tuple[Value, ...] | None = None

    @property
    def numeric(self) -> bool:
        """Whether the parameter can be given as a range and sampled."""
        return self.kind in (int, float) and self.choices is None

    def coerce(self, value: Any, where: str) -> Value:
        """Convert a TOML value to this parameter's type.

        Raises:
          ParameterError: naming ``where`` when the value has the wrong type or is not
            one of ``choices``.
        """
        ok: bool
        if self.kind is bool:
            ok = isinstance(value, bool)
        elif self.kind is int:
            ok = isinstance(value, int) and not isinstance(value, bool)
            if not ok and isinstance(value, float) and value.is_integer():
                value, ok = int(value), True
        elif self.kind is float:
            ok = isinstance(value, (int, float)) and not isinstance(value, bool)
            if ok:
                value = float(value)
                ok = math.isfinite(value)
        else:
            ok = isinstance(value, str)
        if not ok:
            raise ParameterError(where, value, f"must be a finite {self.kind.__name__}")
        if self.choices is not None and value not in self.choices:
            raise ParameterError(where, value, f"must be one of {list(self.choices)}")
        return typing.cast(Value, value)


def _kind_of(hint: Any) -> tuple[type, tuple[Value, ...] | None] | None:
    """Map a dataclass field's type hint to (kind, choices); None if not sweepable."""
    if hint in (bool, int, float, str):
        return hint, None
    origin = typing.get_origin(hint)
    if origin is typing.Literal:
        args = typing.get_args(hint)
        return type(args[0]), tuple(args)
    if isinstance(hint, type) and issubclass(hint, enum.Enum):
        return str, tuple(str(m.value) for m in hint)
    if origin in (typing.Union, types.UnionType):
        members = [a for a in typing.get_args(hint) if a is not type(None)]
        if len(members) == 1:
            return _kind_of(members[0])
        if set(members) <= {int, float}:
            return float, None
    return None


def _dataclass_specs(namespace: str, cls: type) -> dict[str, ParamSpec]:
    hints = typing.get_type_hints(cls)
    specs: dict[str, ParamSpec] = {}
    for field in dataclasses.fields(cls):
        if not field.init:
            continue
        mapped = _kind_of(hints[field.name])
        if mapped is None and namespace == "vehicle" and field.name == "f":
            mapped = (float, None)  # one Coulomb force for all four wheels
        if mapped is None:
            continue
        kind, choices = mapped
        key = f"{namespace}.{field.name}"
        specs[key] = ParamSpec(key, kind, choices)
    return specs


PRESET_KEY = "contact.preset"
"""The sweep key of the contact preset (:meth:`ContactParams.preset`): it applies first, the
other ``contact.*`` keys on top of it."""


def mode_names() -> tuple[str, ...]:
    """The Table 2 mode names of :mod:`analytic.modes`, in its order."""
    from analytic import modes

    return tuple(modes.MODE_NAMES)


def param_specs() -> dict[str, ParamSpec]:
    """Every parameter a sweep may set, by dotted key."""
    specs = _dataclass_specs("vehicle", VehicleParams)
    specs[PRESET_KEY] = ParamSpec(PRESET_KEY, str, PRESET_OPTIONS)
    for part in (ContactSoftness, SolverParams, BuildParams):
        specs.update(_dataclass_specs("contact", part))
    for control in CONTROL_PARTS:
        specs.update(_dataclass_specs("control", control))
    modes: tuple[Value, ...] = mode_names()
    specs.update({
        "scenario.kind": ParamSpec("scenario.kind", str, SCENARIO_KINDS),
        "scenario.mode": ParamSpec("scenario.mode", str, modes),
        "scenario.torque": ParamSpec("scenario.torque", float),
        "scenario.duration": ParamSpec("scenario.duration", float),
        "scenario.friction": ParamSpec("scenario.friction", float),
        "scenario.speed": ParamSpec("scenario.speed", float),
        "scenario.spin": ParamSpec("scenario.spin", float),
        "scenario.path": ParamSpec("scenario.path", str),
        "scenario.controller": ParamSpec("scenario.controller", str,
                                         tuple(k.value for k in ControllerKind)),
        "scenario.design_form": ParamSpec("scenario.design_form", str, tuple(FORMS)),
    })
    return specs


CONTROL_PARTS = (LoopSettings, ComputedTorqueGains, AdaptiveGains, SensorNoise)
"""The dataclasses whose fields are the ``control.*`` keys of a track point."""


SCENARIO_ARGS: dict[str, tuple[str, ...]] = {
    "mode": ("mode", "torque", "duration"),
    "tour": ("torque", "friction"),
    "coast": ("speed", "spin", "duration"),
    "csv": ("path", "duration"),
    "track": ("path", "controller", "design_form", "duration"),
}
"""The ``scenario.*`` arguments each kind takes (those of :mod:`mecanum_mj.scenarios`);
arguments not given keep that module's defaults."""

SCENARIO_DEFAULTS: dict[str, Value] = {"scenario.kind": "mode"}
"""Scenario values used when a sweep file sets none (then ``mode_scenario``'s defaults:
``north``, 0.5 N m per driven wheel, 2 s)."""


@dataclasses.dataclass(frozen=True)
class PointSetup:
    """The objects one sweep point runs: vehicle, contact model and scenario."""

    vehicle: VehicleParams
    contact: ContactParams
    scenario: Scenario


def _split(params: Mapping[str, Value]) -> dict[str, dict[str, Value]]:
    out: dict[str, dict[str, Value]] = {"vehicle": {}, "contact": {}, "scenario": {},
                                        "control": {}}
    for key, value in params.items():
        namespace, _, field = key.partition(".")
        out[namespace][field] = value
    return out


def build_vehicle(fields: Mapping[str, Value]) -> VehicleParams:
    """A :class:`VehicleParams` from sweep values (``f`` may be one force for all wheels)."""
    kwargs: dict[str, Any] = dict(fields)
    if "f" in kwargs and not isinstance(kwargs["f"], (tuple, list)):
        kwargs["f"] = (float(kwargs["f"]),) * NUM_WHEELS
    return VehicleParams(**kwargs)


def build_contact(fields: Mapping[str, Value]) -> ContactParams:
    """A :class:`ContactParams` from sweep values named by their flat field names: the
    preset (``preset``, default :data:`~mecanum_mj.model.params.DEFAULT_PRESET`) first,
    then every other field over it (so ``contact.timestep`` overrides the preset's)."""
    rest = dict(fields)
    preset = rest.pop(PRESET_KEY.partition(".")[2], DEFAULT_PRESET)
    return ContactParams.preset(str(preset), **rest)


def build_scenario(fields: Mapping[str, Value]) -> Scenario:
    """A ``Scenario`` of ``kind`` (default ``"mode"``) from the arguments that kind takes
    (:data:`SCENARIO_ARGS`); an argument the kind does not take is an error."""
    kind = str(fields.get("kind", "mode"))
    if kind not in SCENARIO_ARGS:
        raise ParameterError("scenario.kind", kind, f"must be one of {list(SCENARIO_ARGS)}")
    if kind == "track":
        raise ParameterError("scenario.kind", kind, "a track point has no torque scenario "
                             "(build_track makes its run)")
    args = {k: v for k, v in fields.items() if k != "kind"}
    for name in args:
        if name not in SCENARIO_ARGS[kind]:
            raise ParameterError(f"scenario.{name}", args[name],
                                 f"a {kind!r} scenario takes only {list(SCENARIO_ARGS[kind])}")
    if kind == "mode":
        return scenarios.mode_scenario(str(args.pop("mode", "north")), **args)  # type: ignore[arg-type]
    if kind == "csv":
        if "path" not in args:
            raise ParameterError("scenario.path", None, "a csv scenario needs a file path")
        return scenarios.csv_scenario(**args)  # type: ignore[arg-type]
    if kind == "tour":
        return scenarios.tour(**args)  # type: ignore[arg-type]
    return scenarios.coast(**args)  # type: ignore[arg-type]


def is_track(params: Mapping[str, Value]) -> bool:
    """Whether the point is a closed-loop tracking run (``scenario.kind = "track"``)."""
    return params.get("scenario.kind") == "track"


def _fields_of(cls: type, values: Mapping[str, Value]) -> dict[str, Value]:
    names = {f.name for f in dataclasses.fields(cls)}
    return {k: v for k, v in values.items() if k in names}


def build_track(parts: Mapping[str, Mapping[str, Value]], plants: tuple[str, ...]
                ) -> TrackSpec:
    """The :class:`~mecanum_mj.tracking.TrackSpec` of a track point (module docstring) on
    ``plants``; a ``control.*`` key of the other law is an error."""
    scen = {k: v for k, v in parts["scenario"].items() if k != "kind"}
    for name in scen:
        if name not in SCENARIO_ARGS["track"]:
            raise ParameterError(f"scenario.{name}", scen[name],
                                 f"a 'track' scenario takes only {list(SCENARIO_ARGS['track'])}")
    control = dict(parts["control"])
    kind = ControllerKind.parse(str(scen.get("controller", "computed_torque")))
    gain_cls = {ControllerKind.COMPUTED_TORQUE: ComputedTorqueGains,
                ControllerKind.ADAPTIVE: AdaptiveGains}.get(kind)
    for other in (ComputedTorqueGains, AdaptiveGains):
        if other is not gain_cls:
            for key in _fields_of(other, control):
                raise ParameterError(f"control.{key}", control[key],
                                     f"is not a gain of the {kind.value} controller")
    loop = LoopSettings(noise=SensorNoise(**_fields_of(SensorNoise, control)),  # type: ignore[arg-type]
                        **_fields_of(LoopSettings, control))  # type: ignore[arg-type]
    gains = None if gain_cls is None else gain_cls(**_fields_of(gain_cls, control))
    vehicle = build_vehicle({"f": DEFAULT_PARAMS.f[0], **parts["vehicle"]})
    contact_fields = dict(parts["contact"])
    preset = contact_fields.pop(PRESET_KEY.partition(".")[2], DEFAULT_PRESET)
    contact = contact_for(str(preset), loop, **contact_fields)
    duration = scen.get("duration")
    with parameters_named(_TRACK_KEYS):  # the spec's checks of work, by the sweep's keys
        return TrackSpec(path=str(scen.get("path", "tour")), controller=kind,
                         design_form=str(scen.get("design_form", "corrected_rollers")),
                         plants=plants, loop=loop, gains=gains, params=vehicle,
                         contact=contact, t_end=None if duration is None else float(duration))


_TRACK_KEYS = {"t_end": "scenario.duration", "path": "scenario.path",
               "control_rate": "control.control_rate"}
"""The sweep key of each :class:`~mecanum_mj.tracking.TrackSpec` field its checks name."""


def resolve_point(params: Mapping[str, Value], *, plants: tuple[str, ...] = ("contact",)
                  ) -> PointSetup | TrackSpec:
    """Build the vehicle, the contact model and the scenario of one point, or for a track
    point (:func:`is_track`) its :class:`~mecanum_mj.tracking.TrackSpec` on ``plants``.

    A scenario that carries its own wheel friction (the tour, coasting) sets ``vehicle.f``
    unless the sweep sets ``vehicle.f`` itself.

    Args:
      params: Flat dotted values, e.g. ``{"vehicle.n_rollers": 10, "scenario.mode": "E"}``;
        fields not given keep their dataclass defaults.

    Raises:
      ParameterError: when the values are invalid alone or in combination.
    """
    parts = _split(params)
    try:
        if is_track(params):
            return build_track(parts, plants)
        if parts["control"]:
            key = next(iter(parts["control"]))
            raise ParameterError(f"control.{key}", parts["control"][key],
                                 "only a 'track' scenario takes control.* keys")
        vehicle = build_vehicle(parts["vehicle"])
        contact = build_contact(parts["contact"])
        scenario = build_scenario(parts["scenario"])
        if "f" not in parts["vehicle"]:
            vehicle = scenario.vehicle(vehicle)
        check_steps("contact.timestep", contact.solver.timestep, scenario.duration,
                    contact.solver.timestep)
    except ParameterError:
        raise
    except (MecanumError, TypeError, ValueError) as exc:
        raise ParameterError("point", dict(params), str(exc)) from exc
    return PointSetup(vehicle, contact, scenario)


def resolve(params: Mapping[str, Value]) -> PointSetup:
    """:func:`resolve_point` for a point that compares the models on torques (any kind
    but ``track``, which :mod:`mecanum_mj.sweep.tracking` runs)."""
    setup = resolve_point(params)
    if not isinstance(setup, PointSetup):
        raise ParameterError("scenario.kind", "track", "is run by mecanum_mj.sweep.tracking")
    return setup
