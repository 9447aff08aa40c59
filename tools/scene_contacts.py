"""The contact model's rollers colliding through MuJoCo's broadphase (the vehicle drops into
any scene) against the explicit floor-roller ``<pair>`` per roller of earlier versions: the
Table 2 modes' final speed (or yaw rate) and the cost of a step, side by side in one run.

The paired model is rebuilt here from today's spec: the roller collision geoms lose their
contype/conaffinity and one pair per roller carries the same friction, solref and solimp,
as ``mecanum_mj.model.spec.add_floor_pairs`` did. Speeds are the process CPU time of a plain
``mj_step`` loop (north at 0.5 N m from the settled start), the least of ``--repeats`` runs,
the two models alternating so that a shared machine loads both alike.

    .venv/bin/python tools/scene_contacts.py                   # reference preset
    .venv/bin/python tools/scene_contacts.py --contact-preset fast
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time

import mujoco
import numpy as np

from analytic.core.params import WHEEL_NAMES, VehicleParams
from analytic.modes import MODES
from mecanum_mj.model import names
from mecanum_mj.model.params import DEFAULT_PRESET, PRESET_OPTIONS, ContactParams
from mecanum_mj.model.spec import build_spec
from mecanum_mj.sim import initial_data, model_index

MODELS = ("pairs", "broadphase")
"""The two ways the rollers meet the floor, as the table names them."""
TORQUES = (0.5, 0.2)
"""Torques per driven wheel [N m], those of ``docs/contact_model.md``."""


def paired_spec(params: VehicleParams, contact: ContactParams) -> mujoco.MjSpec:
    """Today's scene with the earlier collisions: no roller passes the contype/conaffinity
    filter, one explicit pair floor-roller per roller carries the contact instead."""
    spec = build_spec(params, contact)
    soft = contact.softness
    for wheel in WHEEL_NAMES:
        for k in range(params.n_rollers):
            geom = spec.geom(names.roller_collision(wheel, k))
            geom.contype = geom.conaffinity = 0
            spec.add_pair(name=f"{names.roller_body(wheel, k)}_floor", geomname1=names.FLOOR,
                          geomname2=geom.name, condim=3,
                          friction=[soft.friction, soft.friction, 0.0, 0.0, 0.0],
                          solref=list(soft.solref), solimp=list(soft.solimp))
    return spec


def models(params: VehicleParams, contact: ContactParams) -> dict[str, mujoco.MjModel]:
    """The compiled scene of each of :data:`MODELS`."""
    return {"pairs": paired_spec(params, contact).compile(),
            "broadphase": build_spec(params, contact).compile()}


@dataclasses.dataclass(frozen=True)
class ModeRow:
    """One mode at one torque in both models.

    Attributes:
      mode: Table 2 mode name.
      torque: Torque per driven wheel [N m].
      final: Final planar speed [m/s] (yaw rate [rad/s] for rotations) per model.
      qpos_gap: Largest difference of the final generalised positions between the models.
    """

    mode: str
    torque: float
    final: dict[str, float]
    qpos_gap: float

    @property
    def change(self) -> float:
        """Broadphase against pairs, relative [%]."""
        return 100.0 * (self.final["broadphase"] / self.final["pairs"] - 1.0)


def _run(model: mujoco.MjModel, params: VehicleParams, contact: ContactParams,
         torque: np.ndarray, seconds: float) -> mujoco.MjData:
    data = initial_data(params, contact, model=model)
    data.ctrl[model_index(model, params).actuator] = torque
    mujoco.mj_step(model, data, round(seconds / model.opt.timestep))
    return data


def mode_rows(params: VehicleParams, contact: ContactParams, compiled: dict[str, mujoco.MjModel],
              *, seconds: float = 2.0) -> list[ModeRow]:
    """Every Table 2 mode at each of :data:`TORQUES`, ``seconds`` from rest, in both models."""
    rows = []
    for torque in TORQUES:
        for name, mode in MODES.items():
            final, qpos = {}, {}
            for label, model in compiled.items():
                data = _run(model, params, contact, mode.torque(torque), seconds)
                final[label] = (abs(float(data.qvel[5])) if mode.yaw
                                else math.hypot(data.qvel[0], data.qvel[1]))
                qpos[label] = np.array(data.qpos)
            rows.append(ModeRow(name, torque, final,
                                float(np.max(np.abs(qpos["broadphase"] - qpos["pairs"])))))
    return rows


def step_costs(params: VehicleParams, contact: ContactParams,
               compiled: dict[str, mujoco.MjModel], *, repeats: int = 7,
               seconds: float = 0.5) -> dict[str, float]:
    """Least process CPU time per step [us] of each model, north at 0.5 N m, alternating."""
    best = dict.fromkeys(compiled, math.inf)
    torque = MODES["north"].torque(0.5)
    for _ in range(repeats):
        for label, model in compiled.items():
            data = initial_data(params, contact, model=model)
            data.ctrl[model_index(model, params).actuator] = torque
            steps = round(seconds / model.opt.timestep)
            start = time.process_time()
            mujoco.mj_step(model, data, steps)
            best[label] = min(best[label], 1e6 * (time.process_time() - start) / steps)
    return best


def report(rows: list[ModeRow], costs: dict[str, float], contact: ContactParams) -> str:
    """Both tables as text."""
    lines = [f"timestep {contact.solver.timestep:g} s; final speed [m/s] or yaw rate [rad/s] "
             "after 2 s from rest", "",
             f"{'mode':<12}{'N m':>5}{'pairs':>12}{'broadphase':>12}{'change %':>11}"
             f"{'max |dqpos|':>13}"]
    for row in rows:
        lines.append(f"{row.mode:<12}{row.torque:>5.1f}{row.final['pairs']:>12.6f}"
                     f"{row.final['broadphase']:>12.6f}{row.change:>+11.5f}"
                     f"{row.qpos_gap:>13.2e}")
    worst = max(abs(row.change) for row in rows)
    lines += [f"largest change: {worst:.5f} %", "",
              f"{'model':<12}{'us/step':>10}{'x real time':>13}"]
    for label, us in costs.items():
        lines.append(f"{label:<12}{us:>10.2f}{1e6 * contact.solver.timestep / us:>13.1f}")
    lines.append(f"broadphase / pairs: {costs['broadphase'] / costs['pairs']:.3f}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--contact-preset", choices=PRESET_OPTIONS,
                        default=DEFAULT_PRESET.value)
    parser.add_argument("--repeats", type=int, default=7, help="timed runs per model")
    args = parser.parse_args(argv)
    params = VehicleParams()
    contact = ContactParams.preset(args.contact_preset)
    compiled = models(params, contact)
    rows = mode_rows(params, contact, compiled)
    costs = step_costs(params, contact, compiled, repeats=args.repeats)
    print(report(rows, costs, contact))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
