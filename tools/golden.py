"""Golden values of the pinned runs: small command-line runs reduced to the numbers a user
reads, each with a tolerance, and the structure of each output, kept in
``tests/golden/pinned.json`` and checked by ``tests/test_pinned_outputs.py``.

The cases are ``modes`` (four Table 2 modes, 0.5 s) and ``coast`` (0.5 s), whose
``summary.json`` gives final poses, velocities, headline errors and energy books, and a
sweep of four points, whose ``results.csv`` gives its metrics. Every contact setting the
runs depend on is given explicitly, so a change of the default presets does not move them.

Each number is checked within ``RTOL[model] * max(|golden|, scale)``: ``RTOL`` of the
reduced models (and ``finite_rollers``) or of anything the contact model enters, and
``scale`` the size of that kind of quantity in the run (its travel for a length, ...; see
:func:`run_scales`), the floor of a quantity that is zero by symmetry. The structure of the
output (its keys, list lengths, and every value that is not a float: names, counts, flags)
is compared exactly. The fixture records the versions it was made with.

After a deliberate change of behaviour (new physics, new defaults), regenerate the fixture
and commit it with the reason:

    .venv/bin/python tools/golden.py --write        # rerun every case, rewrite the fixture
    .venv/bin/python tools/golden.py                # rerun, report what moved (exit 1 if any)
    .venv/bin/python tools/golden.py --case coast   # only some cases
"""

from __future__ import annotations

import argparse
import dataclasses
import enum
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from analytic.core.errors import ParameterError, SimulationError
from analytic.core.params import VehicleParams
from mecanum_mj.files import write_json
from mecanum_mj.lifecycle import run_command
from mecanum_mj.outputs import SUMMARY
from mecanum_mj.provenance import NUMERICAL_PACKAGES, package_versions, platform_name
from mecanum_mj.sweep.store import ID_COLUMNS, RESULTS_FILE, VERSIONS_COLUMN, read_results

FIXTURE = Path(__file__).resolve().parents[1] / "tests" / "golden" / "pinned.json"
"""Where the golden values live."""


class Model(enum.Enum):
    """Which model a number comes from, which sets its tolerance (:data:`RTOL`)."""

    REDUCED = "reduced"
    """A reduced form or ``finite_rollers``: fixed-step RK4 in numpy float64."""
    CONTACT = "contact"
    """The contact model, or an error of a model against it: MuJoCo."""


RTOL = {
    # RK4 in float64 over a few hundred steps of O(1) states: a different SIMD path, BLAS
    # or libm changes a result by rounding only, ~1e-16 per operation (measured: numpy
    # 2.0.0 against 2.4.6 moves these numbers by at most 3.6e-15 of their scale). 1e-10 is
    # 3e4 times that, and far below the effect of any change of a parameter or a term.
    Model.REDUCED: 1e-10,
    # MuJoCo 4.0.1 against 4.1.0 (with numpy 2.0.0 against 2.4.6) moves these numbers by at
    # most 5.3e-14 of their scale; halving the timestep (2 ms -> 1 ms) moves those that are
    # not zero by symmetry by 1.5e-5 to 8e-3 of it (smallest: the coast's final heading).
    # 1e-6 is 1/15 of the smallest timestep-convergence change, so a change of the physics
    # or of its discretisation shows, and 2e7 times the difference between the releases.
    Model.CONTACT: 1e-6,
}
"""Relative tolerance of a golden number, by the model it comes from."""


class Unit(enum.Enum):
    """The unit of a golden number, which selects its scale (:func:`run_scales`)."""

    LENGTH = "m"
    ANGLE = "rad"
    DEGREE = "deg"
    SPEED = "m/s"
    YAW_RATE = "rad/s"
    ENERGY = "J"
    FRACTION = "1"


SWEEP_SCALES = {
    Unit.LENGTH: 0.1, Unit.ANGLE: 0.1, Unit.SPEED: 0.5, Unit.YAW_RATE: 1.0, Unit.FRACTION: 1.0,
}
"""Scales of the sweep's numbers, whose table holds errors but not the motion they are
errors of: the order of the travel and rates of its 0.3 s runs at 0.5 N m (0.09 m, 0.2 rad,
0.7 m/s, 1.5 rad/s; fractions are relative errors already)."""

METRIC_UNITS = {
    "final_position_error": Unit.LENGTH, "final_heading_error": Unit.ANGLE,
    "final_velocity_error": Unit.SPEED, "final_yaw_rate_error": Unit.YAW_RATE,
    "max_position_error": Unit.LENGTH, "max_heading_error": Unit.ANGLE,
    "rms_position_error": Unit.LENGTH, "distance_ratio": Unit.FRACTION,
    "turn_ratio": Unit.FRACTION, "headline": Unit.FRACTION,
}
"""Units of the comparison's metrics (:class:`mecanum_mj.comparison.FormMetrics`); a ``_rel``
metric is a fraction."""


class Output(enum.Enum):
    """The file of a case that holds its numbers."""

    SUMMARY = SUMMARY
    """``summary.json`` of a comparison command (one run, or one entry per mode)."""
    RESULTS = RESULTS_FILE
    """``results.csv`` of a sweep."""


@dataclasses.dataclass(frozen=True)
class Pick:
    """A named number of a ``summary.json``.

    Attributes:
      name: Its name in the fixture (``contact.final_x``).
      path: Keys and list indices from the run's summary to the number.
      model: The model it comes from.
      unit: Its unit.
    """

    name: str
    path: tuple[str | int, ...]
    model: Model
    unit: Unit


@dataclasses.dataclass(frozen=True)
class Case:
    """A pinned run.

    Attributes:
      name: The case's name.
      args: ``mecanum-mj`` arguments, without ``--out`` (``SWEEP`` stands for the sweep
        file :data:`SWEEP_FILE`, written beside the output).
      output: The file read.
      runs: Keys of the runs in ``summary.json`` (``()``: the summary is one run's).
      picks: The numbers of each run (for :attr:`Output.SUMMARY`); a sweep takes every
        float of its table.
    """

    name: str
    args: tuple[str, ...]
    output: Output
    runs: tuple[str, ...] = ()
    picks: tuple[Pick, ...] = ()


_CONTACT = ("--contact-preset", "fast", "--timestep", "0.002", "--rollers", "12",
            "--collision", "ellipsoid_fit")

SWEEP_FILE = """\
[sweep]
name = "pinned"
forms = ["corrected", "corrected_rollers"]
metrics = ["*.headline", "*.final_heading_error"]
batch = 4

[base]
contact.preset = "fast"
contact.roller_phase = "random"
vehicle.n_rollers = 10
scenario.duration = 0.3

[grid]
contact.seed = [0, 1]
scenario.mode = ["north", "rotate_ccw"]
"""
"""The sweep of the ``sweep`` case."""

_POSE = (("final_q", ("x", "y", "theta"), (Unit.LENGTH, Unit.LENGTH, Unit.ANGLE)),
         ("final_qdot", ("xdot", "ydot", "thetadot"), (Unit.SPEED, Unit.SPEED, Unit.YAW_RATE)))


def _state(model_name: str, model: Model, fields: Iterable[str]) -> tuple[Pick, ...]:
    """Final pose (``final_q``) and/or velocity (``final_qdot``) of one model, by component."""
    return tuple(Pick(f"{model_name}.{key}_{comp}", ("models", model_name, key, i), model, unit)
                 for key, comps, units in _POSE if key in fields
                 for i, (comp, unit) in enumerate(zip(comps, units, strict=True)))


def _velocity_turn(model_name: str, model: Model) -> Pick:
    return Pick(f"{model_name}.velocity_turn_deg", ("models", model_name, "velocity_turn_deg"),
                model, Unit.DEGREE)


_MODE_PICKS = (
    *_state("contact", Model.CONTACT, ("final_q", "final_qdot")),
    *_state("corrected_rollers", Model.REDUCED, ("final_q",)),
    *_state("finite_rollers", Model.REDUCED, ("final_q",)),
    Pick("corrected.headline", ("metrics", "corrected", "headline"), Model.CONTACT,
         Unit.FRACTION),
    Pick("contact.dissipated_fraction", ("energy", "contact", "dissipated_fraction"),
         Model.CONTACT, Unit.FRACTION),
)

_COAST_PICKS = (
    *_state("contact", Model.CONTACT, ("final_q", "final_qdot")),
    _velocity_turn("contact", Model.CONTACT),
    *_state("lin_shih", Model.REDUCED, ("final_q",)),
    *_state("corrected", Model.REDUCED, ("final_q",)),
    _velocity_turn("corrected", Model.REDUCED),
    _velocity_turn("corrected_rollers", Model.REDUCED),
    *_state("finite_rollers", Model.REDUCED, ("final_q",)),
    _velocity_turn("finite_rollers", Model.REDUCED),
    *(Pick(f"contact.dissipated_{part}_J", ("energy", "contact", "dissipated_J", f"contact_{part}"),
           Model.CONTACT, Unit.ENERGY) for part in ("normal", "tangential")),
    Pick("contact.kinetic_energy_change_J", ("energy", "contact", "kinetic_energy_change_J",
                                              "total"), Model.CONTACT, Unit.ENERGY),
    Pick("finite_rollers.handover_impact_J", ("energy", "finite_rollers", "dissipated_J",
                                               "handover_impact"), Model.REDUCED, Unit.ENERGY),
)

_MODES = ("north", "east", "north_east", "rotate_ccw")

CASES = {c.name: c for c in (
    Case("modes", ("modes", "--mode", *_MODES, "--duration", "0.5", *_CONTACT), Output.SUMMARY,
         runs=tuple(f"mode_{m}" for m in _MODES), picks=_MODE_PICKS),
    Case("coast", ("coast", "--duration", "0.5", *_CONTACT), Output.SUMMARY, picks=_COAST_PICKS),
    Case("sweep", ("sweep", "SWEEP", "--workers", "1", "--no-progress"), Output.RESULTS),
)}
"""The pinned runs, by name."""


@dataclasses.dataclass(frozen=True)
class Golden:
    """A named number of a case and how closely it must be reproduced.

    Attributes:
      value: The number (None where the output has none: NaN or infinite).
      model: The model it comes from (:data:`RTOL`).
      unit: Its unit.
      scale: The size of such a quantity in the run [unit]: the tolerance's floor.
    """

    value: float | None
    model: Model
    unit: Unit
    scale: float

    @property
    def tolerance(self) -> float:
        """``RTOL[model] * max(|value|, scale)`` [unit]."""
        return RTOL[self.model] * max(abs(self.value or 0.0), self.scale)

    def as_dict(self) -> dict[str, Any]:
        return {"value": self.value, "model": self.model.value, "unit": self.unit.value,
                "scale": self.scale}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Golden:
        return cls(data["value"], Model(data["model"]), Unit(data["unit"]), float(data["scale"]))


@dataclasses.dataclass(frozen=True)
class Observed:
    """What a case's output holds.

    Attributes:
      structure: One line per leaf of the output: its path and, for a value that is not a
        float, the value (compared exactly).
      values: The named numbers.
    """

    structure: tuple[str, ...]
    values: dict[str, Golden]


def run_scales(summary: Mapping[str, Any], params: VehicleParams) -> dict[Unit, float]:
    """The scale of each unit in one run of a ``summary.json``, from the contact model's motion.

    A length is the travel of a wheel centre, path length + l |turned angle| (l = |G to a
    wheel centre|), so a pure rotation has a length scale too; an angle is that over l; a
    speed is that travel over the run's duration, a yaw rate that over l; an energy the
    largest of motor work, kinetic-energy change and dissipation; a degree is one radian's
    scale in degrees; a fraction is 1 (relative errors are fractions of the motion already).
    """
    contact = summary["models"]["contact"]
    travel = contact["path_length_m"] + params.l * abs(contact["turned_angle_rad"])
    speed = travel / summary["t_end_s"]
    books = summary.get("energy", {}).get("contact", {})
    energy = max([abs(books.get("motor_work_J") or 0.0),
                  abs(books.get("kinetic_energy_change_J", {}).get("total") or 0.0),
                  *(abs(v or 0.0) for v in books.get("dissipated_J", {}).values())])
    return {Unit.LENGTH: travel, Unit.ANGLE: travel / params.l,
            Unit.DEGREE: math.degrees(travel / params.l), Unit.SPEED: speed,
            Unit.YAW_RATE: speed / params.l, Unit.ENERGY: energy, Unit.FRACTION: 1.0}


def _float_or_none(value: Any) -> float | None:
    return float(value) if value is not None and math.isfinite(value) else None


PROVENANCE = "provenance"
"""The key under which a summary records what produced it
(:func:`mecanum_mj.provenance.provenance`): its keys are structure, its values (versions,
commit, platform) differ by machine by design."""


def _leaves(data: Any, path: str = "") -> Iterable[str]:
    """One line per leaf of parsed JSON: ``path: float`` for a float (a list of floats is one
    line, ``float[n]``), ``path = value`` for anything else, ``path: recorded`` for a leaf of
    :data:`PROVENANCE` (present, whatever its value)."""
    if PROVENANCE in path.split("/") and not isinstance(data, dict):
        yield f"{path}: recorded"
    elif isinstance(data, dict):
        if not data:
            yield f"{path} = {{}}"
        for key, value in data.items():
            yield from _leaves(value, f"{path}/{key}")
    elif isinstance(data, list):
        if data and all(isinstance(v, float) for v in data):
            yield f"{path}: float[{len(data)}]"
        elif not data:
            yield f"{path} = []"
        else:
            for i, value in enumerate(data):
                yield from _leaves(value, f"{path}/{i}")
    elif isinstance(data, float):
        yield f"{path}: float"
    else:
        yield f"{path} = {json.dumps(data)}"


def _lookup(data: Any, path: Sequence[str | int], where: str) -> Any:
    for key in path:
        try:
            data = data[key]
        except (KeyError, IndexError, TypeError):
            raise ParameterError(where, "/".join(map(str, path)),
                                 "a number of the output; it has none there: update the "
                                 "case's picks in tools/golden.py") from None
    return data


def observe_summary(case: Case, path: Path, params: VehicleParams) -> Observed:
    """The structure and the picked numbers of a case's ``summary.json``."""
    summary = json.loads(path.read_text())
    values: dict[str, Golden] = {}
    for run in case.runs or ("",):
        data = summary[run] if run else summary
        scales = run_scales(data, params)
        for pick in case.picks:
            value = _lookup(data, pick.path, f"{case.name} {run}".strip())
            name = f"{run}.{pick.name}" if run else pick.name
            values[name] = Golden(_float_or_none(value), pick.model, pick.unit,
                                  scales[pick.unit])
    return Observed(tuple(_leaves(summary)), values)


def _is_float(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return not cell.lstrip("+-").isdigit()


def _metric_unit(column: str) -> Unit:
    metric = column.rsplit(".", 1)[-1]
    if metric.endswith("_rel"):
        return Unit.FRACTION
    if metric not in METRIC_UNITS:
        raise ParameterError("sweep metric", column,
                             f"one of {sorted(METRIC_UNITS)} or *_rel: add its unit to "
                             "METRIC_UNITS in tools/golden.py")
    return METRIC_UNITS[metric]


def observe_results(path: Path) -> Observed:
    """The structure (header, and every cell that is not a float) and the numbers of a
    sweep's ``results.csv``; a number is named by its point's parameters and its column."""
    table = read_results(path.parent)
    structure = [f"columns = {json.dumps(list(table.columns))}"]
    values: dict[str, Golden] = {}
    for row in table.rows:
        # The version set a row was computed under names the machine's libraries, not a result.
        exact = {c: row[c] if c != VERSIONS_COLUMN else "recorded" for c in table.columns
                 if not _is_float(row[c])}
        structure.append(f"row {row['index']} = {json.dumps(exact)}")
        label = " ".join(f"{c}={v}" for c, v in exact.items()
                         if c not in (*ID_COLUMNS, VERSIONS_COLUMN))
        for column in table.columns:
            if _is_float(row[column]):
                unit = _metric_unit(column)
                values[f"{label}: {column}"] = Golden(_float_or_none(float(row[column])),
                                                      Model.CONTACT, unit, SWEEP_SCALES[unit])
    return Observed(tuple(structure), values)


def command(case: Case) -> list[str]:
    """The command line of a case (``SWEEP`` for its sweep file), without ``--out``."""
    return ["mecanum-mj", *case.args]


def run_case(case: Case, workdir: Path, *, timeout_s: float = 600.0) -> Observed:
    """Run a case's command in a subprocess (the installed package, this interpreter) into
    ``workdir`` and read its output.

    Raises:
      SimulationError: The command failed (with its exit status and last error line), or
        ran past ``timeout_s`` [s] (the cases take seconds).
    """
    out = workdir / case.name
    args = list(case.args)
    if "SWEEP" in args:
        sweep = workdir / f"{case.name}.toml"
        sweep.write_text(SWEEP_FILE)
        args[args.index("SWEEP")] = str(sweep)
    cmd = [sys.executable, "-m", "mecanum_mj.cli", *args, "--out", str(out)]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False,
                              timeout=timeout_s)
    except subprocess.TimeoutExpired:
        raise SimulationError(f"case {case.name}: {' '.join(command(case))} ran past "
                              f"{timeout_s:g} s") from None
    if proc.returncode != 0:
        last = (proc.stderr.strip().splitlines() or ["(no message)"])[-1]
        raise SimulationError(f"case {case.name}: {' '.join(command(case))} exited "
                              f"{proc.returncode}: {last}")
    if case.output is Output.RESULTS:
        return observe_results(out / case.output.value)
    return observe_summary(case, out / case.output.value, VehicleParams())


def versions() -> dict[str, str]:
    """The versions the numbers depend on (:data:`mecanum_mj.provenance.NUMERICAL_PACKAGES`),
    python and the platform."""
    return {**package_versions(NUMERICAL_PACKAGES), "python": platform.python_version(),
            "platform": platform_name()}


def golden(cases: Iterable[Case], workdir: Path) -> dict[str, Any]:
    """Run ``cases`` in ``workdir``; the fixture: per case its command, the versions it ran
    with, its output file, structure and golden numbers."""
    out: dict[str, Any] = {"about": "golden values of tests/test_pinned_outputs.py: "
                                    "regenerate with .venv/bin/python tools/golden.py --write",
                           "cases": {}}
    for case in cases:
        seen = run_case(case, workdir)
        out["cases"][case.name] = {
            "command": " ".join(command(case)), "versions": versions(),
            "output": case.output.value, "structure": list(seen.structure),
            "values": {name: g.as_dict() for name, g in seen.values.items()},
        }
    return out


def _describe(name: str, golden: Golden, now: float | None) -> str:
    unit = golden.unit.value
    if golden.value is None or now is None:
        return f"{name} moved from {golden.value} to {now} [{unit}]"
    diff = now - golden.value
    return (f"{name} moved from {golden.value!r} to {now!r} [{unit}]: by {diff:+.3e}, "
            f"{abs(diff) / golden.tolerance:#.3g}x its tolerance {golden.tolerance:.2e} "
            f"({golden.model.value} model: {RTOL[golden.model]:g} of max(|golden|, "
            f"scale {golden.scale:.3g}))")


def _structure_diff(expected: Sequence[str], seen: Sequence[str]) -> list[str]:
    missing = [line for line in expected if line not in set(seen)]
    extra = [line for line in seen if line not in set(expected)]
    out = [f"structure: expected {line!r}, not in the output" for line in missing[:10]]
    out += [f"structure: new {line!r}" for line in extra[:10]]
    if len(missing) + len(extra) > 20:
        out.append(f"structure: {len(missing)} lines missing and {len(extra)} new in all")
    if not out and list(expected) != list(seen):
        out.append("structure: the same lines in another order")
    return out


def check(fixture_case: Mapping[str, Any], seen: Observed) -> list[str]:
    """What moved between a case of the fixture and its output now: one line per structure
    line lost or new and per number outside its tolerance (empty: the case reproduces)."""
    problems = _structure_diff(fixture_case["structure"], seen.structure)
    expected = {name: Golden.from_dict(g) for name, g in fixture_case["values"].items()}
    for name, g in expected.items():
        if name not in seen.values:
            problems.append(f"{name}: in the fixture, not in the output")
            continue
        now = seen.values[name].value
        if g.value is None or now is None:
            if g.value is not now:
                problems.append(_describe(name, g, now))
        elif not abs(now - g.value) <= g.tolerance:
            problems.append(_describe(name, g, now))
    problems += [f"{name}: new number {seen.values[name].value!r}, not in the fixture"
                 for name in seen.values if name not in expected]
    return problems


def load_fixture(path: Path = FIXTURE) -> dict[str, Any]:
    """The fixture (:func:`golden`'s output as written)."""
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ParameterError("fixture", str(path),
                             f"a readable JSON fixture ({exc}): regenerate it with "
                             "tools/golden.py --write") from None
    return data


def _main(args: argparse.Namespace) -> int:
    cases = [CASES[name] for name in args.case]
    with tempfile.TemporaryDirectory(prefix="golden-") as tmp:
        if args.write:
            fresh = golden(cases, Path(tmp))
            if set(args.case) != set(CASES) and args.fixture.exists():
                kept = load_fixture(args.fixture)["cases"]  # the other cases stay as they were
                fresh["cases"] = {**kept, **fresh["cases"]}
            args.fixture.parent.mkdir(parents=True, exist_ok=True)
            write_json(args.fixture, fresh)
            print(f"wrote {args.fixture} ({', '.join(args.case)}; {versions()})")
            return 0
        fixture = load_fixture(args.fixture)
        moved = 0
        for case in cases:
            if case.name not in fixture["cases"]:
                raise ParameterError("--case", case.name,
                                     f"a case of {args.fixture}: "
                                     f"{sorted(fixture['cases'])} (or --write)")
            problems = check(fixture["cases"][case.name], run_case(case, Path(tmp)))
            moved += bool(problems)
            made = fixture["cases"][case.name]["versions"]
            print(f"{case.name} (fixture made with {made}): " + (
                "reproduced" if not problems else "\n  " + "\n  ".join(problems)))
    print(f"now: {versions()}")
    return 1 if moved else 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--write", action="store_true",
                        help="rerun the cases and rewrite the fixture (default: check it)")
    parser.add_argument("--case", nargs="+", choices=sorted(CASES), default=sorted(CASES),
                        help="cases to run (default all)")
    parser.add_argument("--fixture", type=Path, default=FIXTURE,
                        help=f"the fixture (default {os.path.relpath(FIXTURE)})")
    args = parser.parse_args(argv)
    return run_command("golden", lambda: _main(args))


if __name__ == "__main__":
    sys.exit(main())
