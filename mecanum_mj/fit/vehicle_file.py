"""Vehicle files: a :class:`~analytic.core.params.VehicleParams` as TOML, which
``mecanum-mj fit`` writes and every command reads with ``--vehicle FILE``."""

from __future__ import annotations

import dataclasses
import enum
import os
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from analytic.core.errors import MecanumError, ParameterError
from analytic.core.params import VehicleParams
from mecanum_mj.files import PartialFile, read_input

TABLE = "vehicle"
"""The TOML table holding the fields of :class:`VehicleParams`."""


def _toml_value(value: Any) -> str:
    if isinstance(value, enum.Enum):
        value = value.value
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"no TOML form for {value!r}")


def vehicle_toml(params: VehicleParams, comments: Mapping[str, str] = {}) -> str:
    """The TOML text of a vehicle: a ``[vehicle]`` table with every field (None fields
    left out), each followed by its comment in ``comments``, if any."""
    lines = ["# A mecanum-mj vehicle (analytic.VehicleParams, SI units); use it with",
             "# --vehicle FILE.", f"[{TABLE}]"]
    for field in dataclasses.fields(params):
        value = getattr(params, field.name)
        if value is None:
            continue
        note = f"  # {comments[field.name]}" if field.name in comments else ""
        lines.append(f"{field.name} = {_toml_value(value)}{note}")
    return "\n".join(lines) + "\n"


def write_vehicle(path: str | os.PathLike[str], params: VehicleParams,
                  comments: Mapping[str, str] = {}) -> Path:
    """Write :func:`vehicle_toml` to ``path`` (complete or not at all)."""
    with PartialFile(path) as part:
        part.temp.write_text(vehicle_toml(params, comments))
    return Path(path)


def read_vehicle(path: str | os.PathLike[str], name: str = "--vehicle") -> VehicleParams:
    """The vehicle of a vehicle file.

    Raises:
      ParameterError: not TOML, no ``[vehicle]`` table, an unknown field (the valid ones
        listed) or a value the vehicle refuses, naming ``name``, the file and the field.
    """
    text = read_input(path, name)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(name, os.fspath(path), f"is not TOML ({exc})") from None
    table = data.get(TABLE)
    if not isinstance(table, dict):
        raise ParameterError(name, os.fspath(path), f"has no [{TABLE}] table")
    fields = {f.name for f in dataclasses.fields(VehicleParams)}
    unknown = sorted(set(table) - fields)
    if unknown:
        raise ParameterError(name, os.fspath(path), f"has unknown field {unknown[0]!r}; "
                             f"valid: {', '.join(sorted(fields))}")
    values: dict[str, Any] = {k: tuple(v) if isinstance(v, list) else v for k, v in table.items()}
    try:
        return VehicleParams(**values)
    except MecanumError as exc:
        raise ParameterError(name, os.fspath(path), str(exc)) from None
