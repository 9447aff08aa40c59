"""The reduced forms against ``finite_rollers``: the tables of docs/roller_memory.md.

Every reduced form (:data:`analytic.reduced.forms.FORMS`) and the roller-memory budget steps
(:data:`mecanum_mj.comparison.BUDGET_STEPS` after ``corrected_rollers``) run with
``finite_rollers`` on the same torques, and each prints its headline error against it
(:attr:`mecanum_mj.comparison.FormMetrics.headline`, percent): the ten Table 2 modes from rest
at each torque and duration asked for, the seed's 25 s tour, the coast, and the modes with
random roller phases. The contact model is not run (``--contact`` adds it, against
``finite_rollers`` and each form against it, at ``ContactParams.preset("reference")``, with
the same random roller phases in ``random``).

    .venv/bin/python tools/roller_memory_table.py                       # 0.5 and 0.2 N m, 2 s
    .venv/bin/python tools/roller_memory_table.py --torque 0.05 2 --duration 2 10
    .venv/bin/python tools/roller_memory_table.py --set tour coast random
    .venv/bin/python tools/roller_memory_table.py --compartments 1 2 6 0   # store sizes
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from collections.abc import Sequence

import numpy as np

from analytic.core.params import VehicleParams
from analytic.modes import MODE_NAMES
from analytic.reduced.forms import FORMS, ModelForm
from mecanum_mj.comparison import BUDGET_STEPS, FINITE_ROLLERS
from mecanum_mj.comparison.comparison import budget_forms
from mecanum_mj.comparison.metrics import metrics_against, motions
from mecanum_mj.comparison.models import model_tracks
from mecanum_mj.model.params import ContactParams, RollerPhase
from mecanum_mj.scenarios import Scenario, coast, mode_scenario, tour
from mecanum_mj.sim import CONTACT, simulate_contact

RECORD_DT = 0.01
"""Sampling of every model [s] (the comparisons' default)."""

PRESET = "reference"
"""The contact preset of ``--contact``."""

MEMORY_STEPS = tuple(label for label, _ in BUDGET_STEPS[6:])
"""The budget's roller-memory steps (after the finite-roller kinematics step)."""


@dataclasses.dataclass(frozen=True)
class Row:
    """One scenario's headline errors [-].

    Attributes:
      name: Scenario label.
      vs_finite: Model or budget step -> headline against ``finite_rollers``.
      vs_contact: Model -> headline against the contact model (empty without ``--contact``).
      seconds: Wall time [s].
      finite_end: ``finite_rollers``' final heading [rad] and yaw rate [rad/s].
    """

    name: str
    vs_finite: dict[str, float]
    vs_contact: dict[str, float]
    seconds: float
    finite_end: tuple[float, float] = (0.0, 0.0)


def compartment_forms(counts: Sequence[int]) -> list[tuple[str, ModelForm]]:
    """``roller_memory`` with each store size of ``counts`` (0: n - 1), labelled."""
    return [(f"roller_memory m={m or 'n-1'}",
             dataclasses.replace(FORMS["roller_memory"], store_compartments=m)) for m in counts]


def measure(params: VehicleParams, scenario: Scenario, name: str, *,
            contact: ContactParams | None, phases: ContactParams,
            compartments: Sequence[int] = ()) -> Row:
    """Headline errors of every form, memory budget step and store size on ``scenario``."""
    start = time.perf_counter()
    vehicle = scenario.vehicle(params)
    n = round(scenario.duration / RECORD_DT)
    grid = np.arange(n + 1) * RECORD_DT
    steps = [(f"budget/{label}", form) for label, form in budget_forms()
             if label in MEMORY_STEPS] + compartment_forms(compartments)
    runs = model_tracks(vehicle, phases, scenario, [*FORMS, FINITE_ROLLERS], grid,
                        extra_forms=steps)
    tracks = dict(runs.tracks)
    ref = tracks[FINITE_ROLLERS]
    vs_contact: dict[str, float] = {}
    if contact is not None:
        crun = simulate_contact(vehicle, contact, scenario.torque, scenario.duration,
                                record_dt=RECORD_DT, q0=scenario.q0, qdot0=scenario.qdot0)
        tracks = {CONTACT: crun.track(), **tracks}
    planar, yaw = motions(scenario, tracks.get(CONTACT, ref))
    vs = metrics_against(FINITE_ROLLERS, tracks, planar=planar, yaw=yaw)
    vs_finite = {k.removeprefix("budget/"): m.headline for k, m in vs.items()}
    if contact is not None:
        vs_contact = {k: m.headline for k, m in
                      metrics_against(CONTACT, {k: tracks[k] for k in
                                                (CONTACT, *FORMS, FINITE_ROLLERS)},
                                      planar=planar, yaw=yaw).items()}
    return Row(name=name, vs_finite=vs_finite, vs_contact=vs_contact,
               seconds=time.perf_counter() - start,
               finite_end=(float(ref.q[-1, 2]), float(ref.qdot[-1, 2])))


def _pct(x: float | None) -> str:
    return "" if x is None else f"{100 * x:.2f}"


def print_table(title: str, rows: Sequence[Row], columns: Sequence[str],
                against: str) -> None:
    """A markdown table of the rows' headlines [%] against ``against``."""
    print(f"\n### {title}\n")
    print("| run | " + " | ".join(f"`{c}`" for c in columns) + " |")
    print("|---|" + "---|" * len(columns))
    for r in rows:
        src = r.vs_finite if against == FINITE_ROLLERS else r.vs_contact
        print(f"| {r.name} | " + " | ".join(_pct(src.get(c)) for c in columns) + " |")
    for c in columns:
        values = [(r.vs_finite if against == FINITE_ROLLERS else r.vs_contact).get(c)
                  for r in rows]
        finite = [v for v in values if v is not None]
        if finite:
            print(f"\nworst `{c}`: {_pct(max(finite))} %", end="")
    print()


def main(argv: Sequence[str] | None = None) -> int:
    """Run the sets asked for and print their tables."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--set", nargs="+", default=["modes"],
                   choices=("modes", "tour", "coast", "random"))
    p.add_argument("--torque", nargs="+", type=float, default=[0.5, 0.2])
    p.add_argument("--duration", nargs="+", type=float, default=[2.0])
    p.add_argument("--mode", nargs="+", default=list(MODE_NAMES), choices=MODE_NAMES)
    p.add_argument("--seed", type=int, default=1, help="seed of the random roller phases")
    p.add_argument("--compartments", nargs="+", type=int, default=[],
                   help="also roller_memory with these store sizes (0: n - 1)")
    p.add_argument("--contact", action="store_true",
                   help=f"also run the contact model (preset {PRESET!r})")
    args = p.parse_args(argv)
    params = VehicleParams()
    in_phase = ContactParams()
    random = ContactParams.from_fields(roller_phase=RollerPhase.RANDOM, seed=args.seed)
    rows: list[Row] = []
    for which in args.set:
        contact = None if not args.contact else ContactParams.preset(PRESET) if (
            which != "random") else ContactParams.preset(PRESET, roller_phase=RollerPhase.RANDOM,
                                                         seed=args.seed)
        if which in ("modes", "random"):
            phases = random if which == "random" else in_phase
            for duration in args.duration:
                for torque in args.torque:
                    for mode in args.mode:
                        label = f"{mode} {torque:g} N m {duration:g} s" + (
                            f" random phases (seed {args.seed})" if which == "random" else "")
                        sc = mode_scenario(mode, torque=torque, duration=duration)
                        rows.append(measure(params, sc, label, contact=contact, phases=phases,
                                            compartments=args.compartments))
        elif which == "tour":
            rows.append(measure(params, tour(), "tour (25 s)", contact=contact,
                                phases=in_phase, compartments=args.compartments))
        else:
            rows.append(measure(params, coast(), "coast (1 m/s, 2 rad/s, 3 s)",
                                contact=contact, phases=in_phase,
                                compartments=args.compartments))
    print_table("headline error against finite_rollers [%]", rows, list(FORMS), FINITE_ROLLERS)
    print_table("roller-memory budget against finite_rollers [%]", rows, MEMORY_STEPS,
                FINITE_ROLLERS)
    if args.compartments:
        print_table("store sizes against finite_rollers [%]", rows,
                    [label for label, _ in compartment_forms(args.compartments)],
                    FINITE_ROLLERS)
    if args.contact:
        print_table("against the contact model [%]", rows, [FINITE_ROLLERS, *FORMS], CONTACT)
    print("\n### finite_rollers at the end: heading [rad], yaw rate [rad/s]\n")
    print("| run | heading | yaw rate |\n|---|---|---|")
    for r in rows:
        print(f"| {r.name} | {r.finite_end[0]:+.4f} | {r.finite_end[1]:+.4f} |")
    print(f"\n({sum(r.seconds for r in rows):.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
