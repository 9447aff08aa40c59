"""Where batches run: the core split, the process pool, Dask and its missing-extra error."""

from __future__ import annotations

import builtins
import os

import pytest

from analytic.core.errors import MecanumError, ParameterError, SimulationError
from mecanum_mj.sweep.execute import CLUSTER_HINT, ExecPlan, run_tasks


def _square(task: int, *, nthread: int) -> tuple[int, int, int]:
    return task, task * task, nthread


def _die(task: int, *, nthread: int) -> int:
    os._exit(3)


def test_cores_split_into_processes_then_threads():
    assert ExecPlan(4).split(10) == (4, 1)
    assert ExecPlan(4).split(2) == (2, 2)
    assert ExecPlan(4).split(1) == (1, 4)
    assert ExecPlan(1).split(10) == (1, 1)
    with pytest.raises(ParameterError, match="workers"):
        ExecPlan(0)


@pytest.mark.parametrize("workers", [1, 2])
def test_every_task_runs_once(workers):
    out = dict(run_tasks(_square, list(range(7)), ExecPlan(workers)))
    assert sorted(out) == list(range(7))
    assert all(out[i][:2] == (i, i * i) for i in out)
    assert all(nthread == 1 for _, _, nthread in out.values())


def test_spare_cores_become_threads():
    (_, (_, _, nthread)), = run_tasks(_square, [3], ExecPlan(2))
    assert nthread == 2


def test_a_dead_worker_is_a_simulation_error():
    with pytest.raises(SimulationError, match="resume"), run_tasks(_die, [1, 2],
                                                                   ExecPlan(2)) as stream:
        list(stream)


def test_closing_early_cancels_the_rest():
    with run_tasks(_square, list(range(50)), ExecPlan(2)) as stream:
        first = next(stream)
    assert first[1][:2] == (first[0], first[0] ** 2)
    with pytest.raises(StopIteration):
        next(stream)


def test_missing_dask_names_the_extra(monkeypatch):
    real_import = builtins.__import__

    def no_dask(name, *args, **kwargs):
        if name.startswith("dask"):
            raise ImportError(name)
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_dask)
    with pytest.raises(MecanumError, match=CLUSTER_HINT.replace("[", r"\[").replace("]", r"\]")):
        run_tasks(_square, [1], ExecPlan(1, "local"))
