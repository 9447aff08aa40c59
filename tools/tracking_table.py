"""Closed-loop tracking: design form x plant, per path and law.

Every controller is designed on one reduced form and run on every reduced form (same vehicle,
with the tour's wheel friction, 2.6 N), at the default 200 Hz control rate, 1 N m torque limit
and 1 ms physics step. Prints one Markdown table per path and controller: RMS and maximum
position error [mm], RMS and maximum heading error [deg], RMS and peak torque [N m], and
whether the limit was hit.

With ``--contact PRESET`` the plant is the MuJoCo contact model instead
(:mod:`mecanum_mj.tracking`, settings of that preset), one table per controller with a row per
path and design form, then the goal of issue 15 checked on the tour: computed torque designed
on ``corrected_rollers`` within 5 mm RMS, 15 mm maximum, 0.5 degrees RMS heading and
|tau| <= 1 N m.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from collections.abc import Sequence

from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.reduced.forms import FORMS
from analytic.tracking.control import ControllerKind, make_controller
from analytic.tracking.loop import TrackingMetrics, run_closed_loop
from analytic.tracking.paths import CirclePath, DesiredPath, FigureEightPath, tour_path

TOUR_FRICTION = 2.6
"""Wheel friction f_i of the plants and designs [N] (``mecanum_mj.scenarios.TOUR_FRICTION``)."""

PATHS: dict[str, DesiredPath] = {"tour": tour_path(), "circle": CirclePath(),
                                 "figure_eight": FigureEightPath()}


@dataclasses.dataclass(frozen=True)
class Cell:
    """One run: the path, controller kind, design form, plant form and its metrics."""

    path: str
    controller: str
    design: str
    plant: str
    metrics: TrackingMetrics


def tracking_table(paths: Sequence[str], controllers: Sequence[str],
                   params: VehicleParams) -> list[Cell]:
    """Run every (path, controller, design form, plant form)."""
    cells = []
    for name in paths:
        for kind in controllers:
            for design in FORMS:
                controller = make_controller(kind, PATHS[name], params=params,
                                             design_form=design)
                for plant in FORMS:
                    run = run_closed_loop(controller, plant_form=plant)
                    cells.append(Cell(name, kind, design, plant, run.metrics))
    return cells


def format_cells(cells: Sequence[Cell]) -> str:
    """Markdown tables, one per (path, controller)."""
    out: list[str] = []
    groups: dict[tuple[str, str], list[Cell]] = {}
    for c in cells:
        groups.setdefault((c.path, c.controller), []).append(c)
    for (path, kind), rows in groups.items():
        out += [f"\n{path}, {kind}\n",
                "| design \\ plant | RMS pos mm | max pos mm | RMS head deg | max head deg "
                "| RMS tau N m | peak tau N m | saturated |",
                "|---|---|---|---|---|---|---|---|"]
        for c in rows:
            m = c.metrics
            out.append(f"| {c.design} \\ {c.plant} | {1e3 * m.rms_position_error_m:.3f} "
                       f"| {1e3 * m.max_position_error_m:.3f} "
                       f"| {math.degrees(m.rms_heading_error_rad):.4f} "
                       f"| {math.degrees(m.max_heading_error_rad):.4f} "
                       f"| {m.rms_torque_Nm:.3f} | {m.peak_torque_Nm:.3f} "
                       f"| {'yes' if m.saturated else 'no'} |")
    return "\n".join(out)


GOAL = {"rms_position_error_m": 5e-3, "max_position_error_m": 15e-3,
        "rms_heading_error_rad": math.radians(0.5), "peak_torque_Nm": 1.0}
"""Issue 15's goal for the contact model on the tour (computed torque on corrected_rollers)."""


def plant_table(paths: Sequence[str], controllers: Sequence[str], plant: str, preset: str,
                params: VehicleParams) -> list[Cell]:
    """Every (path, controller, design form) on one ``mecanum_mj.tracking`` plant: the contact
    model (at ``preset``) or ``finite_rollers`` (its roller phases those of ``preset``'s
    contact model)."""
    from analytic.tracking.control import LoopSettings
    from mecanum_mj.tracking import TrackSpec, contact_for, run_tracking

    contact = contact_for(preset, LoopSettings())
    label = f"contact ({preset})" if plant == "contact" else plant
    cells = []
    for name in paths:
        for kind in controllers:
            for design in FORMS:
                spec = TrackSpec(path=name, controller=kind, design_form=design,
                                 plants=(plant,), params=params, contact=contact)
                run = run_tracking(spec).runs[plant]
                cells.append(Cell(name, kind, design, label, run.metrics))
    return cells


def goal_line(cells: Sequence[Cell]) -> str:
    """Whether the contact model met :data:`GOAL` on the tour with computed torque on
    corrected_rollers (empty if that cell was not run)."""
    for c in cells:
        if (c.path, c.controller, c.design) == ("tour", "computed_torque",
                                                "corrected_rollers"):
            d = c.metrics.as_dict()
            parts = [f"{k} {d[k]:.4g} <= {v:.4g}: {'met' if d[k] <= v else 'MISSED'}"
                     for k, v in GOAL.items()]
            return "\ngoal (tour, computed_torque on corrected_rollers): " + "; ".join(parts)
    return ""


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--paths", nargs="+", default=list(PATHS), choices=list(PATHS))
    parser.add_argument("--controllers", nargs="+", default=["computed_torque", "feedforward"],
                        choices=[k.value for k in ControllerKind])
    parser.add_argument("--friction", type=float, default=TOUR_FRICTION,
                        help="wheel Coulomb friction f_i [N] (default %(default)s)")
    parser.add_argument("--contact", choices=["reference", "fast"], default=None,
                        help="run on the contact model with this preset instead")
    parser.add_argument("--finite-rollers", action="store_true",
                        help="run on the rigid finite-roller model instead")
    args = parser.parse_args(argv)
    params = VehicleParams(f=(args.friction,) * NUM_WHEELS)
    if args.contact or args.finite_rollers:
        plant = "finite_rollers" if args.finite_rollers else "contact"
        cells = plant_table(args.paths, args.controllers, plant, args.contact or "reference",
                            params)
        print(format_cells(cells))
        if plant == "contact":
            print(goal_line(cells))
        return
    print(format_cells(tracking_table(args.paths, args.controllers, params)))


if __name__ == "__main__":
    main()
