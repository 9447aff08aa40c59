"""Benchmark the contact model: steps per second and real-time factor, one thread and
``mujoco.rollout`` on two threads, for n = 8, 10, 12 next to a four-wheel model without
rollers (the cost floor of any four-wheel MuJoCo model); the cost of each contact preset and
of the energy audit every run makes (``--energy``)."""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path
from typing import Any

import mujoco
import mujoco.rollout
import numpy as np

from analytic.core.params import VehicleParams
from mecanum_mj import sim
from mecanum_mj.model.params import ContactParams
from mecanum_mj.model.spec import compiled_model
from mecanum_mj.sim import simulate_contact
from mecanum_mj.sim.audit import EnergyAudit

TARGET_REALTIME = 100.0
TARGET_THREAD_GAIN = 1.8
TARGET_FLOOR_RATIO = 3.0
TARGET_LOG_OVERHEAD = 0.10
"""Logging the tour at 100 Hz may add at most this fraction to the comparison's time."""


def floor_model(params: VehicleParams, contact: ContactParams) -> mujoco.MjModel:
    """A box on four sphere wheels on hinges, same options: no rollers."""
    spec = mujoco.MjSpec()
    spec.option.timestep = contact.solver.timestep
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
    """Measure every row on the ``fast`` preset (2 ms; :func:`energy_overhead` has the
    cost of each preset); returns one dict per model."""
    nstep = 1000 if quick else 5000
    params = VehicleParams()
    contact = ContactParams.preset("fast", settle_time=0.1)
    rows: list[dict[str, float | str]] = []
    fm = floor_model(params, contact)
    fd = mujoco.MjData(fm)
    for _ in range(100):
        mujoco.mj_step(fm, fd)
    rows.append(_row("floor (no rollers)", fm, fd, nstep))
    for n in (8, 10, 12):
        p = params.replace(n_rollers=n)
        m = compiled_model(p, contact)
        d = sim.initial_data(p, contact, model=m)
        rows.append(_row(f"n = {n}", m, d, nstep))
    for r in rows:
        r["realtime"] = float(r["single"]) * contact.solver.timestep
        r["gain"] = float(r["two"]) / float(r["one_pool"])
        r["floor_ratio"] = float(rows[0]["single"]) / float(r["single"])
    return rows


EARLIER_DEFAULT: dict[str, object] = {
    "cone": "pyramidal", "impratio": 1.0, "damping": 20.0,
    "solimp": (0.99, 0.99, 0.001, 0.5, 2.0), "timestep": 0.002}
"""The contact settings before the presets (for the cost comparison only)."""


def energy_overhead(nstep_s: float = 0.5, repeats: int = 5) -> list[dict[str, float | str]]:
    """CPU time per step [us] of a plain ``mj_step`` loop and of the same steps audited
    (:class:`EnergyAudit` without the by-geom books, as every run uses it), north at
    0.5 N m from rest, for each preset and the earlier default; the least of ``repeats``
    interleaved runs of ``nstep_s`` simulated seconds each. Process CPU time, not wall
    time: on a shared machine other processes' load then moves it little."""
    params = VehicleParams()
    cases = [("reference", ContactParams.preset("reference", settle_time=0.1)),
             ("fast", ContactParams.preset("fast", settle_time=0.1)),
             ("earlier default", ContactParams.from_fields(settle_time=0.1, **EARLIER_DEFAULT))]
    rows: list[dict[str, float | str]] = []
    for label, contact in cases:
        m = compiled_model(params, contact)
        idx = sim.model_index(m, params)
        nstep = round(nstep_s / contact.solver.timestep)
        best = {"plain": float("inf"), "audited": float("inf")}
        for _ in range(repeats):
            for kind in best:
                d = sim.initial_data(params, contact, model=m)
                d.ctrl[idx.actuator] = 0.5 * np.array([-1.0, 1.0, 1.0, -1.0])
                audit = EnergyAudit(m, by_geom=False)
                start = time.process_time()
                if kind == "plain":
                    mujoco.mj_step(m, d, nstep)
                else:
                    audit.step(d, nstep)
                best[kind] = min(best[kind], (time.process_time() - start) / nstep)
        rows.append({"preset": label, "timestep": contact.solver.timestep,
                     "plain_us": 1e6 * best["plain"], "audited_us": 1e6 * best["audited"],
                     "overhead": best["audited"] / best["plain"] - 1.0,
                     "realtime_plain": contact.solver.timestep / best["plain"],
                     "realtime_audited": contact.solver.timestep / best["audited"]})
    return rows


def print_energy_overhead(rows: list[dict[str, float | str]]) -> None:
    """A markdown table of :func:`energy_overhead`."""
    print("| contact | step ms | us/step | x real time | audited us/step | x real time "
          "| audit overhead % |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['preset']} | {1e3 * float(r['timestep']):g} | {float(r['plain_us']):.1f} "
              f"| {float(r['realtime_plain']):.1f} | {float(r['audited_us']):.1f} "
              f"| {float(r['realtime_audited']):.1f} | {100 * float(r['overhead']):.0f} |")


def logging_overhead(repeats: int = 3, rate_hz: float = 100.0) -> dict[str, float]:
    """Time the tour's comparison with and without its MCAP log, side by side.

    Each repeat runs (a) ``compare`` of :func:`mecanum_mj.scenarios.tour` and (b) the same
    followed by ``write_run`` of its tracks at ``rate_hz`` with the vehicle meshes, as
    :func:`mecanum_mj.outputs.write_outputs` logs it. The best of ``repeats`` of each is
    kept (the machine is shared: the minimum is the least disturbed run).

    Returns:
      ``compare`` and ``compare_logged`` [s] (a and b), ``contact`` [s] (the contact
      simulation inside a), ``log`` [s] (the ``write_run`` call inside b, meshes
      included), ``log_combined`` [s] (the same call with ``layout="combined"``, timed
      after b), ``steps`` (logged steps), ``us_per_step`` (log / steps [us]),
      ``overhead`` ((b - a) / a) and ``overhead_contact`` (log / contact).
    """
    from mecanum_mj import outputs, scenarios
    from mecanum_mj.comparison import compare
    from mecanum_mj.log import write_run

    params = VehicleParams()
    scenario = scenarios.tour()
    best = {"compare": np.inf, "compare_logged": np.inf, "contact": np.inf, "log": np.inf,
            "log_combined": np.inf}
    steps = 0

    def timed_contact(*args: Any, **kwargs: Any) -> Any:
        start = time.perf_counter()
        out = simulate_contact(*args, **kwargs)
        best["contact"] = min(best["contact"], time.perf_counter() - start)
        return out

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "run.mcap"
        for _ in range(repeats):
            start = time.perf_counter()
            compare(params, None, scenario, run=timed_contact)
            best["compare"] = min(best["compare"], time.perf_counter() - start)

            start = time.perf_counter()
            comparison = compare(params, None, scenario, run=timed_contact)
            mid = time.perf_counter()
            phases = scenario.phase_starts()
            write_run(path, list(comparison.tracks.values()), params=comparison.params,
                      meshes=outputs.vehicle_meshes(comparison.params, comparison.contact),
                      rate_hz=rate_hz, phases=phases)
            end = time.perf_counter()
            best["compare_logged"] = min(best["compare_logged"], end - start)
            best["log"] = min(best["log"], end - mid)
            start = time.perf_counter()
            write_run(path, list(comparison.tracks.values()), params=comparison.params,
                      meshes=outputs.vehicle_meshes(comparison.params, comparison.contact),
                      rate_hz=rate_hz, phases=phases, layout="combined")
            best["log_combined"] = min(best["log_combined"], time.perf_counter() - start)
            duration = min(tr.t[-1] - tr.t[0] for tr in comparison.tracks.values())
            steps = int(np.floor(duration * rate_hz + 1e-9)) + 1
    result = dict(best)
    result["steps"] = float(steps)
    result["us_per_step"] = best["log"] / steps * 1e6
    result["overhead"] = (best["compare_logged"] - best["compare"]) / best["compare"]
    result["overhead_contact"] = best["log"] / best["contact"]
    result["overhead_combined"] = best["log_combined"] / best["compare"]
    return result


def print_logging_overhead(r: dict[str, float], rate_hz: float = 100.0) -> None:
    """Print :func:`logging_overhead`'s result as a small table."""
    print()
    print(f"{'logging the tour at ' + format(rate_hz, 'g') + ' Hz':<34}{'seconds':>10}")
    print(f"{'(a) compare':<34}{r['compare']:>10.3f}")
    print(f"{'(b) compare + write_run':<34}{r['compare_logged']:>10.3f}")
    print(f"{'    of which write_run':<34}{r['log']:>10.3f}"
          f"   ({r['us_per_step']:.1f} us per step, {r['steps']:.0f} steps)")
    print(f"{'    write_run, combined layout':<34}{r['log_combined']:>10.3f}"
          f"   ({r['log_combined'] / r['steps'] * 1e6:.1f} us per step; "
          f"{100 * r['overhead_combined']:.1f} % of a)")
    print(f"{'contact simulation alone':<34}{r['contact']:>10.3f}")
    print(f"overhead (b - a) / a = {100 * r['overhead']:.1f} % "
          f"(target < {100 * TARGET_LOG_OVERHEAD:g} %); "
          f"write_run / contact simulation = {100 * r['overhead_contact']:.1f} %")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="fewer steps")
    parser.add_argument("--logging-only", action="store_true",
                        help="only the logging-overhead measurement")
    parser.add_argument("--energy", action="store_true",
                        help="only the cost of each contact preset and of its energy audit")
    args = parser.parse_args(argv)
    if args.energy:
        print_energy_overhead(energy_overhead())
        return 0
    if args.logging_only:
        print_logging_overhead(logging_overhead())
        return 0
    rows = run(args.quick)
    print(f"{'model':<20}{'steps/s':>10}{'x realtime':>12}{'2-thread steps/s':>18}"
          f"{'2-thr gain':>12}{'cost vs floor':>15}")
    for r in rows:
        print(f"{r['model']:<20}{r['single']:>10.0f}{r['realtime']:>12.1f}{r['two']:>18.0f}"
              f"{r['gain']:>12.2f}{r['floor_ratio']:>15.2f}")
    print(f"targets (default n = 12): >= {TARGET_REALTIME:g}x realtime single-threaded, "
          f">= {TARGET_THREAD_GAIN:g}x on 2 threads, <= {TARGET_FLOOR_RATIO:g}x the floor")
    print_logging_overhead(logging_overhead())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
