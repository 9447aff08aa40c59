"""Roller layouts measured in the contact and reduced models: the seed's observation and its
consequence.

For the ``diamond`` layout (the seed's) and the ``x`` layout (Lin & Shih's printed gamma
signs), from rest at constant torque per driven wheel:

- translations N, S, E, W: final displacement in {I}, contact model and reduced model
  (the seed's observation: on ``x``, E and W drive the other way along X_I, N and S do not);
- rotation patterns: yaw against time in both models, the yaw acceleration fitted to the
  first ``--fit`` seconds (theta = alpha t^2 / 2 from rest), and its ratio x / diamond next
  to the lever ratio |a - b| / (a + b), m33's wheel-spin term 4 I_w k^2 / r^2 and the
  singular values of r J;
- what only the contact model has at a near-zero lever: the ``x`` rotation's final yaw for
  other friction coefficients, roller counts, random roller phases and timesteps.

Writes a figure of yaw against time (both layouts, both models) and prints the tables.
"""

from __future__ import annotations

import argparse
import dataclasses
import pathlib
import time
from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

from analytic.core.layout import RollerLayout
from analytic.core.params import VehicleParams
from analytic.core.profiles import TorqueProfile
from analytic.modes import MODES, mode_effect
from analytic.reduced.dynamics import body_model
from analytic.reduced.forms import FORMS, ModelForm
from analytic.reduced.integrate import simulate
from analytic.reduced.kinematics import jacobian_rank
from mecanum_mj import style
from mecanum_mj.model.params import DEFAULT_PRESET, PRESET_OPTIONS, ContactParams
from mecanum_mj.sim.run import simulate_contact

REDUCED_FORMS = ("corrected", "corrected_rollers")
REDUCED_DT = 1e-3
"""RK4 step of the reduced model [s] (its error at 2 s is below 1e-9 of the result)."""
TRANSLATIONS = ("north", "south", "east", "west")
CONTACT = "contact"


@dataclasses.dataclass(frozen=True)
class Run:
    """One run: samples of yaw and the final displacement.

    Attributes:
      layout: Layout name.
      mode: Table 2 pattern name.
      model: ``"contact"`` or a reduced form name.
      t: Sample times (T,) [s].
      theta: Yaw (T,) [rad].
      displacement: Final (x, y) minus initial in {I} [m].
      wheel_turn: Mean |phi_end - phi_start| over the wheels [rad].
      wall_s: Wall-clock time of the run [s].
    """

    layout: str
    mode: str
    model: str
    t: np.ndarray
    theta: np.ndarray
    displacement: tuple[float, float]
    wheel_turn: float
    wall_s: float

    def yaw_acceleration(self, fit: float) -> float:
        """Least-squares alpha of theta = alpha t^2 / 2 over t <= ``fit`` [rad/s^2]."""
        sel = self.t <= fit + 1e-12
        basis = 0.5 * self.t[sel] ** 2
        d = self.theta[sel] - self.theta[0]
        return float(basis @ d / (basis @ basis))


def run_pattern(params: VehicleParams, contact: ContactParams, mode: str, torque: float,
                t_end: float, model: str | ModelForm) -> Run:
    """Run Table 2 pattern ``mode`` from rest on one model (contact or a reduced form)."""
    tau = MODES[mode].torque(torque)
    start = time.perf_counter()
    if model == CONTACT:
        tr = simulate_contact(params, contact, TorqueProfile.constant(tau), t_end,
                              record_dt=0.01)
        t, q, phi = tr.t - tr.t[0], tr.q, tr.phi
    else:
        traj = simulate(params, model, TorqueProfile.constant(tau), t_end=t_end,
                        dt=REDUCED_DT, decimation=10, squeeze=True)
        t, q, phi = traj.t, traj.q, traj.phi
    wall = time.perf_counter() - start
    disp = (float(q[-1, 0] - q[0, 0]), float(q[-1, 1] - q[0, 1]))
    turn = float(np.mean(np.abs(phi[-1] - phi[0])))
    name = model if isinstance(model, str) else model.name
    return Run(params.layout_name, mode, name, np.asarray(t), np.asarray(q[:, 2]), disp, turn,
               wall)


def translation_table(params_by_layout: dict[str, VehicleParams], contact: ContactParams,
                      torque: float, t_end: float) -> list[str]:
    """Markdown rows: final displacement of N, S, E, W per layout and model."""
    lines = ["| layout | pattern | Eq. 1 says | contact dx, dy [m] | "
             "corrected_rollers dx, dy [m] |", "|---|---|---|---|---|"]
    for layout, params in params_by_layout.items():
        for mode in TRANSLATIONS:
            c = run_pattern(params, contact, mode, torque, t_end, CONTACT)
            r = run_pattern(params, contact, mode, torque, t_end, "corrected_rollers")
            lines.append(f"| {layout} | {mode} ({MODES[mode].label}) | "
                         f"{mode_effect(params, mode).compass} | "
                         f"{c.displacement[0]:+.4f}, {c.displacement[1]:+.4f} | "
                         f"{r.displacement[0]:+.4f}, {r.displacement[1]:+.4f} |")
    return lines


def rotation_runs(params_by_layout: dict[str, VehicleParams], contact: ContactParams,
                  torque: float, t_end: float) -> list[Run]:
    """The ``rotate_ccw`` pattern on every layout and model."""
    return [run_pattern(params, contact, "rotate_ccw", torque, t_end, model)
            for params in params_by_layout.values()
            for model in (CONTACT, *REDUCED_FORMS)]


def rotation_table(params_by_layout: dict[str, VehicleParams], runs: Sequence[Run],
                   torque: float, fit: float) -> list[str]:
    """Markdown rows: yaw acceleration per layout and model, ratios, m33 and J's rank."""
    lines = ["| layout | lever k [m] | m33 [kg m^2] | m33 wheel spin 4 I_w k^2/r^2 | "
             "singular values of r J | Eq. 1 yaw acc [rad/s^2] | "
             + " | ".join(f"{m} fitted [rad/s^2]" for m in (CONTACT, *REDUCED_FORMS))
             + " |", "|---" * 9 + "|"]
    acc: dict[tuple[str, str], float] = {}
    for layout, params in params_by_layout.items():
        rank = jacobian_rank(params)
        k = float(rank.yaw_levers[0])
        m33 = float(body_model(params).M[2, 2])
        spin = 4 * params.I_w * k * k / params.r**2
        eq1 = torque * mode_effect(params, "rotate_ccw").acceleration[2]
        fitted = []
        for model in (CONTACT, *REDUCED_FORMS):
            run = next(r for r in runs if r.layout == layout and r.model == model)
            acc[(layout, model)] = run.yaw_acceleration(fit)
            fitted.append(f"{acc[(layout, model)]:+.4f}")
        sv = ", ".join(f"{s:.4f}" for s in rank.singular_values)
        lines.append(f"| {layout} | {k:+.3f} | {m33:.4f} | {spin:.5f} | {sv} | {eq1:+.4f} | "
                     + " | ".join(fitted) + " |")
    d, x = params_by_layout["diamond"], params_by_layout["x"]
    lines.append("")
    lines.append(f"lever ratio |a - b| / (a + b) = {abs(x.a - x.b) / (d.a + d.b):.5f}")
    for model in (CONTACT, *REDUCED_FORMS):
        ratio = acc[("x", model)] / acc[("diamond", model)]
        lines.append(f"yaw acceleration x / diamond, {model}: {ratio:+.5f}")
    return lines


def sensitivity_table(params: VehicleParams, contact: ContactParams, torque: float,
                      t_end: float) -> list[str]:
    """Markdown rows: final yaw of ``rotate_ccw`` in the contact model against
    ``corrected_rollers`` for variations only the contact model has."""
    cases: list[tuple[str, VehicleParams, ContactParams]] = [
        ("default", params, contact),
        ("friction 0.45", params, contact.replace(friction=0.45)),
        ("friction 1.5", params, contact.replace(friction=1.5)),
        ("n = 10 rollers", params.replace(n_rollers=10), contact),
        ("n = 8 rollers", params.replace(n_rollers=8), contact),
        ("random roller phases, seed 0", params, contact.replace(roller_phase="random")),
        ("random roller phases, seed 1", params,
         contact.replace(roller_phase="random", seed=1)),
        ("timestep 0.5 ms", params, contact.replace(timestep=0.0005)),
    ]
    averaged = dataclasses.replace(FORMS["corrected_rollers"], roller_kinematics=True)
    lines = [f"| {params.layout_name} rotate_ccw, {torque:g} N m, {t_end:g} s | contact yaw "
             "[rad] | corrected_rollers yaw [rad] | contact / reduced - 1 [%] | "
             "+ averaged finite-roller J [%] | contact wheel turn [rad] | "
             "no-slip wheel turn [rad] | contact x, y drift [mm] | wall [s] |",
             "|---" * 9 + "|"]
    for label, p, c in cases:
        run = run_pattern(p, c, "rotate_ccw", torque, t_end, CONTACT)
        ref = run_pattern(p, c, "rotate_ccw", torque, t_end, "corrected_rollers")
        avg = run_pattern(p, c, "rotate_ccw", torque, t_end, averaged)
        yaw, ryaw = run.theta[-1] - run.theta[0], ref.theta[-1] - ref.theta[0]
        ayaw = avg.theta[-1] - avg.theta[0]
        lines.append(f"| {label} | {yaw:+.4f} | {ryaw:+.4f} | {100 * (yaw / ryaw - 1):+.2f} | "
                     f"{100 * (ayaw / ryaw - 1):+.2f} | {run.wheel_turn:.3f} | "
                     f"{ref.wheel_turn:.3f} | "
                     f"{1e3 * run.displacement[0]:+.2f}, {1e3 * run.displacement[1]:+.2f} | "
                     f"{run.wall_s:.2f} |")
    return lines


def plot_yaw(runs: Sequence[Run], path: pathlib.Path) -> pathlib.Path:
    """Yaw against time of ``rotate_ccw``: one panel per layout, one line per model."""
    layouts = list(dict.fromkeys(r.layout for r in runs))
    fig, axes = plt.subplots(1, len(layouts), figsize=(10, 4), constrained_layout=True)
    styles = {CONTACT: "-", "corrected": "--", "corrected_rollers": ":"}
    colors = style.model_colors(dict.fromkeys(r.model for r in runs))
    for ax, layout in zip(np.atleast_1d(axes), layouts, strict=True):
        for r in runs:
            if r.layout == layout:
                ax.plot(r.t, r.theta, styles.get(r.model, "-"), color=colors[r.model],
                        label=r.model)
        ax.set_title(f"{layout} layout, Table 2 CCW pattern (-,-,-,-)")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("yaw theta [rad]")
        ax.grid(True, alpha=0.3)
        ax.legend()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--torque", type=float, default=0.5,
                        help="torque per driven wheel [N m] (default 0.5)")
    parser.add_argument("--t-end", type=float, default=2.0, help="duration [s] (default 2)")
    parser.add_argument("--fit", type=float, default=0.5,
                        help="fit the yaw acceleration over [0, FIT] s (default 0.5)")
    parser.add_argument("--out", default="tools/figures/layouts_yaw.png",
                        help="figure path (default: the figure of docs/layouts.md)")
    parser.add_argument("--no-sensitivity", action="store_true",
                        help="skip the contact-model variations of the x rotation")
    parser.add_argument("--contact-preset", choices=PRESET_OPTIONS,
                        default=DEFAULT_PRESET.value, help="contact-model preset")
    args = parser.parse_args(argv)
    base = VehicleParams()
    params_by_layout = {layout.value: base.replace(roller_layout=layout)
                        for layout in RollerLayout}
    contact = ContactParams.preset(args.contact_preset)
    print(f"contact model: timestep {contact.solver.timestep:g} s, "
          f"friction {contact.softness.friction:g}, "
          f"n = {base.n_rollers}; torque {args.torque:g} N m per driven wheel, "
          f"{args.t_end:g} s from rest\n")
    print("\n".join(translation_table(params_by_layout, contact, args.torque, args.t_end)))
    print()
    runs = rotation_runs(params_by_layout, contact, args.torque, args.t_end)
    print("\n".join(rotation_table(params_by_layout, runs, args.torque, args.fit)))
    for r in runs:
        if r.model == CONTACT:
            print(f"contact run {r.layout}: {r.wall_s:.2f} s wall for {args.t_end:g} s")
    print()
    if not args.no_sensitivity:
        for layout in ("x", "diamond"):
            print("\n".join(sensitivity_table(params_by_layout[layout], contact, args.torque,
                                              args.t_end)))
            print()
    print(f"figure: {plot_yaw(runs, pathlib.Path(args.out))}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
