"""Where a sweep's batches run: in this process, over a local process pool, or on a Dask
cluster. The same picklable function runs every batch in all three, so the results do not
depend on where (or on how many workers) they ran.

Threads and processes share the cores: ``workers`` cores are split into ``nproc``
processes of ``nthread`` threads each (``nproc * nthread <= workers``). With fewer
batches than cores, the spare cores become ``mujoco.rollout`` threads inside a batch.

Pool workers die with the sweep and leave Ctrl-C to it (:func:`mecanum_mj.lifecycle.worker_init`);
a stream closed by an exception, an interrupt included, kills its workers instead of waiting
for their batches (:func:`mecanum_mj.lifecycle.kill_workers`).
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import functools
import multiprocessing
import os
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

from analytic.core.errors import MecanumError, ParameterError, SimulationError, check_integer
from mecanum_mj.lifecycle import kill_workers, worker_init

T = TypeVar("T")
R = TypeVar("R")

CLUSTER_HINT = "pip install 'mecanum-mj[cluster]'"
CONNECT_TIMEOUT = "10s"
"""How long to try reaching a Dask scheduler given by address."""


@dataclasses.dataclass(frozen=True)
class ExecPlan:
    """How the cores are split.

    Attributes:
      workers: Cores to use (>= 1).
      scheduler: Dask scheduler address, ``"local"`` for a ``LocalCluster``, or None for
        the local process pool.
    """

    workers: int
    scheduler: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "workers", check_integer("workers", self.workers, 1))

    def check(self) -> None:
        """Check the scheduler address before any work (and before any file is written).

        Raises:
          ParameterError: an address that is no Dask address (``tcp://host:port``).
          MecanumError: Dask was asked for but is not installed.
        """
        if self.scheduler is None or self.scheduler == "local":
            if self.scheduler == "local":
                _dask()
            return
        _dask()
        from distributed.comm import registry
        from distributed.comm.addressing import parse_address, parse_host_port

        try:
            scheme, location = parse_address(self.scheduler, strict=True)
            registry.get_backend(scheme)
            if scheme != "inproc":
                parse_host_port(location)
        except (ValueError, TypeError) as exc:
            raise ParameterError("--scheduler", self.scheduler,
                                 f"must be a Dask scheduler address like tcp://host:8786 "
                                 f"({exc})") from None

    def split(self, n_tasks: int) -> tuple[int, int]:
        """(processes, threads per process) for ``n_tasks`` batches."""
        nproc = max(1, min(self.workers, n_tasks))
        return nproc, max(1, self.workers // nproc)


def _dask() -> Any:
    try:
        import dask.distributed as distributed
    except ImportError as exc:
        raise MecanumError(
            f"the Dask scheduler needs the optional 'cluster' extra: {CLUSTER_HINT}"
        ) from exc
    return distributed


class TaskStream(Iterator[tuple[int, R]]):
    """Results of started tasks, (task index, result) in completion order.

    Use it as a context manager (or call :meth:`close`): closing cancels what has not
    started and releases the pool or the Dask client and cluster, also when the caller
    stops early.
    """

    def __init__(self, results: Iterator[tuple[int, R]],
                 release: Callable[[], None] = lambda: None,
                 abort: Callable[[], None] | None = None) -> None:
        self._results = results
        self._release = release
        self._abort = abort
        self._closed = False

    def __next__(self) -> tuple[int, R]:
        if self._closed:
            raise StopIteration
        return next(self._results)

    def close(self) -> None:
        """Cancel pending tasks and release the workers (idempotent)."""
        if not self._closed:
            self._closed = True
            self._release()

    def __enter__(self) -> TaskStream[R]:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, *exc: object) -> None:
        if exc_type is not None and self._abort is not None and not self._closed:
            self._abort()  # an error or an interrupt: stop the workers, do not wait
        self.close()


def run_tasks(
    fn: Callable[..., R],
    tasks: Sequence[T],
    plan: ExecPlan,
) -> TaskStream[R]:
    """Start ``fn(task, nthread=...)`` for every task now; the returned stream yields
    (task index, result) as each finishes (in completion order).

    Pool tasks are submitted before this returns, so the caller can do other work while
    they run. ``fn`` must be picklable (a module-level function, or a
    ``functools.partial`` of one) and must not raise for a failing point: it records
    point failures in its result. An exception that escapes it is a bug or a dead worker
    and stops the run.

    Args:
      fn: The batch function.
      tasks: The batches.
      plan: Cores and scheduler.

    Raises:
      SimulationError: (while iterating) a worker process died.
      MecanumError: Dask was asked for but is not installed.
    """
    if not tasks:
        return TaskStream(iter(()))
    if plan.scheduler is not None:
        return _run_dask(fn, tasks, plan)
    nproc, nthread = plan.split(len(tasks))
    call = functools.partial(fn, nthread=nthread)
    if nproc == 1:
        return TaskStream((i, call(task)) for i, task in enumerate(tasks))
    ctx = multiprocessing.get_context("fork" if os.name == "posix" else "spawn")
    pool = concurrent.futures.ProcessPoolExecutor(nproc, mp_context=ctx,
                                                  initializer=worker_init,
                                                  initargs=(os.getpid(),))
    futures = {pool.submit(call, task): i for i, task in enumerate(tasks)}
    return TaskStream(_drain_pool(futures),
                      lambda: pool.shutdown(wait=True, cancel_futures=True),
                      lambda: kill_workers(pool))


def _drain_pool(futures: dict[concurrent.futures.Future[Any], int]
                ) -> Iterator[tuple[int, Any]]:
    for future in concurrent.futures.as_completed(futures):
        try:
            result = future.result()
        except concurrent.futures.process.BrokenProcessPool as exc:
            raise SimulationError(
                f"a worker process died while running batch {futures[future]}; "
                "finished points are saved, run the sweep again to resume"
            ) from exc
        yield futures[future], result


def _run_dask(fn: Callable[..., R], tasks: Sequence[T], plan: ExecPlan) -> TaskStream[R]:
    distributed = _dask()
    cluster = None
    if plan.scheduler == "local":
        cluster = distributed.LocalCluster(
            n_workers=min(plan.workers, len(tasks)), threads_per_worker=1, processes=True,
            dashboard_address=None, silence_logs=50,  # a worker that outlives
            # the scheduler by a heartbeat at shutdown logs a harmless ERROR; task errors still
            # come back through the futures
        )
        client = distributed.Client(cluster)
    else:
        try:
            client = distributed.Client(plan.scheduler, timeout=CONNECT_TIMEOUT)
        except ValueError as exc:
            raise ParameterError("--scheduler", plan.scheduler,
                                 f"must be a Dask scheduler address ({exc})") from None
        except (OSError, TimeoutError) as exc:
            raise MecanumError(f"cannot reach the Dask scheduler at {plan.scheduler!r} "
                               f"within {CONNECT_TIMEOUT}: {exc}") from exc
    call = functools.partial(fn, nthread=1)
    futures = {client.submit(call, task, pure=False): i for i, task in enumerate(tasks)}

    def release() -> None:
        client.cancel(list(futures))
        client.close()
        if cluster is not None:
            cluster.close()

    results = ((futures[f], f.result()) for f in distributed.as_completed(list(futures)))
    return TaskStream(results, release)
