"""How far the reduced model can be trusted: the three-way comparison on Table 2's modes.

For every mode of Table 2 from rest at each torque, one :func:`mecanum_mj.comparison.compare`
with the default models (the three reduced forms and ``finite_rollers``) and the error budget,
printed as markdown:

- the headline error (:attr:`mecanum_mj.comparison.FormMetrics.headline`, percent) of each
  reduced form against ``finite_rollers`` (the modelling error of the reduced equations), of
  the contact model against ``finite_rollers`` (the soft-contact artefact) and of each
  reduced form against the contact model (what a MuJoCo user sees);
- the error budget (:data:`mecanum_mj.comparison.BUDGET_STEPS`) against ``finite_rollers``:
  each erratum's share, mode by mode;
- the signed travel of each model against ``finite_rollers`` (path length for a
  translation, turned angle for a rotation, minus 1: > 0 goes further), which says who is
  fast and who is slow;
- the finite-roller model's hand-over impact loss as a share of its motor work.

The contact model runs ``ContactParams.preset("reference")`` (named explicitly, so the
numbers do not move with the package's default preset).
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from collections.abc import Sequence

from analytic.core.params import VehicleParams
from analytic.modes import MODE_NAMES
from analytic.reduced.forms import FORMS
from mecanum_mj.comparison import BUDGET_STEPS, FINITE_ROLLERS, Comparison, compare
from mecanum_mj.model.params import ContactParams
from mecanum_mj.scenarios import mode_scenario
from mecanum_mj.sim import CONTACT

REDUCED = tuple(FORMS)
"""The reduced forms of the table, as printed first."""

PRESET = "reference"
"""The contact preset every measurement runs."""


@dataclasses.dataclass(frozen=True, eq=False)
class ModeTrust:
    """One mode's three-way comparison.

    Attributes:
      mode: Mode name (``analytic.MODES``).
      comparison: The :class:`~mecanum_mj.comparison.Comparison` (all default models, budget).
      seconds: Wall time of the comparison [s].
    """

    mode: str
    comparison: Comparison
    seconds: float

    def vs_finite(self, model: str) -> float:
        """Headline error of ``model`` (a reduced form or ``contact``) against
        ``finite_rollers`` [-]."""
        return self.comparison.metrics_vs_finite_rollers[model].headline

    def vs_contact(self, form: str) -> float:
        """Headline error of ``form`` against the contact model [-]."""
        return self.comparison.metrics[form].headline

    @property
    def impact_fraction(self) -> float:
        """Hand-over impact loss over motor work in the finite-roller model [-]."""
        run = self.comparison.finite_rollers
        assert run is not None
        return float(run.energy.impact[-1] / run.energy.work[-1])


def measure(params: VehicleParams, contact: ContactParams, torque: float, *, t_end: float,
            modes: Sequence[str]) -> list[ModeTrust]:
    """The three-way comparison of each of ``modes`` at ``torque`` [N m] for ``t_end`` [s]."""
    out = []
    for mode in modes:
        start = time.perf_counter()
        c = compare(params, contact, mode_scenario(mode, torque=torque, duration=t_end))
        out.append(ModeTrust(mode, c, time.perf_counter() - start))
    return out


def _pct(value: float) -> str:
    return f"{100 * value:.2f}"


def three_way_table(rows: Sequence[ModeTrust]) -> str:
    """Markdown: per mode, headline errors [%] against ``finite_rollers`` and the contact
    model."""
    head = ([f"{f} vs FR" for f in REDUCED] + [f"{CONTACT} vs FR"]
            + [f"{f} vs {CONTACT}" for f in REDUCED])
    lines = ["| mode | " + " | ".join(head) + " |", "|---" * (len(head) + 1) + "|"]
    for r in rows:
        cells = ([_pct(r.vs_finite(f)) for f in REDUCED] + [_pct(r.vs_finite(CONTACT))]
                 + [_pct(r.vs_contact(f)) for f in REDUCED])
        lines.append(f"| {r.mode} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def travel_table(rows: Sequence[ModeTrust]) -> str:
    """Markdown: per mode, each model's travel over ``finite_rollers``' minus 1 [%]
    (``distance_ratio`` of a translation, ``turn_ratio`` of a rotation)."""
    models = [*REDUCED, CONTACT]
    lines = ["| mode | " + " | ".join(models) + " |", "|---" * (len(models) + 1) + "|"]
    for r in rows:
        _, yaw = r.comparison.motions
        cells = []
        for model in models:
            m = r.comparison.metrics_vs_finite_rollers[model]
            cells.append(f"{100 * (m.turn_ratio if yaw else m.distance_ratio):+.2f}")
        lines.append(f"| {r.mode} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def budget_table(rows: Sequence[ModeTrust]) -> str:
    """Markdown: per mode, the headline error [%] against ``finite_rollers`` after each step
    of :data:`BUDGET_STEPS`, and the finite-roller model's impact loss [% of motor work]."""
    labels = [label for label, _ in BUDGET_STEPS]
    lines = ["| mode | " + " | ".join(labels) + " | FR impact loss % |",
             "|---" * (len(labels) + 2) + "|"]
    for r in rows:
        cells = [_pct(m.headline) for _, m in r.comparison.budget_vs_finite_rollers]
        lines.append(f"| {r.mode} | " + " | ".join(cells)
                     + f" | {_pct(r.impact_fraction)} |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--torque", type=float, nargs="+", default=[0.5, 0.2],
                        help="torque per driven wheel [N m] (default 0.5 0.2)")
    parser.add_argument("--t-end", type=float, default=2.0, help="duration [s] (default 2)")
    parser.add_argument("--mode", nargs="+", choices=MODE_NAMES, default=list(MODE_NAMES),
                        help="modes (default all ten)")
    args = parser.parse_args(argv)
    params = VehicleParams()
    contact = ContactParams.preset(PRESET)
    print(f"contact: preset {PRESET!r}, timestep {contact.solver.timestep:g} s; "
          f"n = {params.n_rollers}; {args.t_end:g} s from rest; FR = {FINITE_ROLLERS}; "
          "headline errors in %")
    for torque in args.torque:
        rows = measure(params, contact, torque, t_end=args.t_end, modes=args.mode)
        print(f"\n### {torque:g} N m per driven wheel\n")
        print(three_way_table(rows))
        print(f"\nTravel against {FINITE_ROLLERS} (signed, %), {torque:g} N m:\n")
        print(travel_table(rows))
        print(f"\nError budget against {FINITE_ROLLERS}, {torque:g} N m:\n")
        print(budget_table(rows))
        print(f"\n({sum(r.seconds for r in rows):.0f} s of wall time)")


if __name__ == "__main__":
    main()
