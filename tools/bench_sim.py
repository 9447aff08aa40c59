"""Benchmark the contact model: steps per second and real-time factor, one thread and
``mujoco.rollout`` on two threads, for n = 8, 10, 12 next to a four-wheel model without
rollers (the cost floor of any four-wheel MuJoCo model)."""

from __future__ import annotations

import argparse
import time

import mujoco
import mujoco.rollout
import numpy as np

from analytic.params import VehicleParams
from mecanum_mj import sim
from mecanum_mj.contact_params import ContactParams

TARGET_REALTIME = 100.0
TARGET_THREAD_GAIN = 1.8
TARGET_FLOOR_RATIO = 3.0


def floor_model(params: VehicleParams, contact: ContactParams) -> mujoco.MjModel:
    """A box on four sphere wheels on hinges, same options: no rollers."""
    spec = mujoco.MjSpec()
    spec.option.timestep = contact.timestep
    spec.option.jacobian = mujoco.mjtJacobian.mjJAC_SPARSE
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 1])
    body = spec.worldbody.add_body(pos=[0, 0, params.r])
    body.add_freejoint()
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.2, 0.3, 0.04], mass=params.m_b,
                  contype=0, conaffinity=0)
    for i, (x, y) in enumerate(params.wheel_positions):
        wheel = body.add_body(pos=[x, y, 0])
        wheel.add_joint(name=f"w{i}", axis=[1, 0, 0])
        wheel.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[params.r], mass=params.m_w)
        spec.add_actuator(target=f"w{i}", trntype=mujoco.mjtTrn.mjTRN_JOINT)
    return spec.compile()


def single_thread(model: mujoco.MjModel, data: mujoco.MjData, nstep: int) -> float:
    """Steps per second of a plain ``mj_step`` loop under constant torque."""
    data.ctrl[:] = 0.3 * np.array([-1, 1, 1, -1] * (model.nu // 4))
    start = time.perf_counter()
    for _ in range(nstep):
        mujoco.mj_step(model, data)
    return nstep / (time.perf_counter() - start)


def threaded(model: mujoco.MjModel, data: mujoco.MjData, nstep: int, nthread: int,
             nbatch: int = 8) -> float:
    """Total steps per second of ``mujoco.rollout`` over ``nthread`` threads."""
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.zeros(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state, spec)
    init = np.tile(state, (nbatch, 1))
    ctrl = np.tile(0.3 * np.array([-1, 1, 1, -1] * (model.nu // 4)), (nbatch, nstep, 1))
    datas = [mujoco.MjData(model) for _ in range(max(1, nthread))]
    with mujoco.rollout.Rollout(nthread=nthread) as pool:
        start = time.perf_counter()
        pool.rollout(model, datas, init, ctrl)
        wall = time.perf_counter() - start
    return nbatch * nstep / wall


def _row(label: str, model: mujoco.MjModel, data: mujoco.MjData, nstep: int
         ) -> dict[str, float | str]:
    """One model's measurements: single thread, rollout on 2 threads and on the caller."""
    return {"model": label, "single": single_thread(model, data, nstep),
            "two": threaded(model, data, nstep // 4, 2),
            "one_pool": threaded(model, data, nstep // 4, 0)}


def run(quick: bool = False) -> list[dict[str, float | str]]:
    """Measure every row; returns one dict per model."""
    nstep = 1000 if quick else 5000
    params = VehicleParams()
    contact = ContactParams(settle_time=0.1)
    rows: list[dict[str, float | str]] = []
    fm = floor_model(params, contact)
    fd = mujoco.MjData(fm)
    for _ in range(100):
        mujoco.mj_step(fm, fd)
    rows.append(_row("floor (no rollers)", fm, fd, nstep))
    for n in (8, 10, 12):
        p = params.replace(n_rollers=n)
        m = sim.compiled_model(p, contact)
        d = sim.initial_data(p, contact, model=m)
        rows.append(_row(f"n = {n}", m, d, nstep))
    for r in rows:
        r["realtime"] = float(r["single"]) * contact.timestep
        r["gain"] = float(r["two"]) / float(r["one_pool"])
        r["floor_ratio"] = float(rows[0]["single"]) / float(r["single"])
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="fewer steps")
    args = parser.parse_args(argv)
    rows = run(args.quick)
    print(f"{'model':<20}{'steps/s':>10}{'x realtime':>12}{'2-thread steps/s':>18}"
          f"{'2-thr gain':>12}{'cost vs floor':>15}")
    for r in rows:
        print(f"{r['model']:<20}{r['single']:>10.0f}{r['realtime']:>12.1f}{r['two']:>18.0f}"
              f"{r['gain']:>12.2f}{r['floor_ratio']:>15.2f}")
    print(f"targets (default n = 12): >= {TARGET_REALTIME:g}x realtime single-threaded, "
          f">= {TARGET_THREAD_GAIN:g}x on 2 threads, <= {TARGET_FLOOR_RATIO:g}x the floor")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
