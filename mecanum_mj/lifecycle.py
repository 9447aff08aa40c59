"""How every ``mecanum-mj`` command ends: its exit status, its one-line message, and the
path that signals and errors take out of it.

The policy, the same for every command (:func:`run_command`):

- :attr:`ExitStatus.BAD_INPUT` (2): bad input (a :class:`~analytic.core.errors.MecanumError`
  other than a simulation failure), naming what and where: the option, the file and line,
  the valid range.
- :attr:`ExitStatus.FAILED` (1): a run that failed (a
  :class:`~analytic.core.errors.SimulationError`, which says when and where; an ``OSError``
  such as a full disk, named as such with the file).
- :attr:`ExitStatus.INTERRUPTED` (130) for SIGINT (Ctrl-C) and
  :attr:`ExitStatus.TERMINATED` (143) for SIGTERM (what ``timeout``, systemd, docker and
  Slurm send).

One cleanup path: SIGINT and SIGTERM both raise :class:`Interrupted`, a
``KeyboardInterrupt``, in the main thread, so they unwind exactly like an exception: every
:class:`~mecanum_mj.files.PartialFile` is discarded, with the run's whole
:func:`~mecanum_mj.files.output_set` (a failed run leaves none of its outputs), output
folders the run created and left empty are removed (:func:`mecanum_mj.files.claimed_folder`,
their parents too), pool workers are stopped (:func:`kill_workers`; they die with the
command however it ends, :func:`worker_init`).
A second signal during that unwinding is noted and not
raised, so cleanup runs to its end; :func:`deferred_signals` holds signals back over a
critical section (finishing an MCAP file) the same way. What a SIGKILL leaves behind is
removed by the next run into the same folder (:func:`mecanum_mj.files.remove_stale`).
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import ctypes
import enum
import errno
import os
import signal
import sys
import threading
import types
from collections.abc import Callable, Iterator

from analytic.core.errors import MecanumError, SimulationError

HANDLED_SIGNALS = (signal.SIGINT, signal.SIGTERM)
"""The signals that interrupt a command (and are cleaned up after)."""


class ExitStatus(enum.IntEnum):
    """Exit status of a ``mecanum-mj`` command."""

    OK = 0
    FAILED = 1
    BAD_INPUT = 2
    INTERRUPTED = 128 + signal.SIGINT
    TERMINATED = 128 + signal.SIGTERM


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM arrived; unwinds like Ctrl-C (a ``KeyboardInterrupt``).

    Attributes:
      signum: The signal number.
    """

    def __init__(self, signum: int) -> None:
        self.signum = signum
        super().__init__(signal.Signals(signum).name)

    @property
    def status(self) -> ExitStatus:
        """The exit status this signal ends a command with."""
        return ExitStatus(128 + self.signum)


class _SignalState:
    """What the handlers of :func:`signal_handlers` have seen."""

    def __init__(self) -> None:
        self.raised: int | None = None
        self.defer_depth = 0
        self.pending: int | None = None

    def handle(self, signum: int, frame: types.FrameType | None) -> None:
        if self.raised is not None:
            return  # already unwinding: let the cleanup finish
        if self.defer_depth:
            self.pending = self.pending or signum
            return
        self.raised = signum
        raise Interrupted(signum)


_STATE = _SignalState()


@contextlib.contextmanager
def signal_handlers() -> Iterator[None]:
    """For the length of the block, SIGINT and SIGTERM raise :class:`Interrupted` in the main
    thread; the previous handlers are put back after it. Elsewhere than in the main thread
    it changes nothing (Python runs handlers only there)."""
    global _STATE
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    outer = _STATE
    _STATE = _SignalState()
    previous = {s: signal.signal(s, _STATE.handle) for s in HANDLED_SIGNALS}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        _STATE = outer


@contextlib.contextmanager
def deferred_signals() -> Iterator[None]:
    """Hold SIGINT and SIGTERM back over a critical section: a signal that arrives in the
    block raises :class:`Interrupted` when it ends (only under :func:`signal_handlers`)."""
    state = _STATE
    state.defer_depth += 1
    try:
        yield
    finally:
        state.defer_depth -= 1
    if not state.defer_depth and state.pending is not None and state.raised is None:
        signum, state.pending = state.pending, None
        state.raised = signum
        raise Interrupted(signum)


def _os_message(exc: OSError) -> str:
    where = " ".join(f"{name}" for name in (exc.filename, exc.filename2) if name)
    if exc.errno == errno.ENOSPC:
        return "no space left on device" + (f" while writing {where}" if where else "")
    reason = exc.strerror or str(exc)
    return f"{reason}" + (f": {where}" if where else "")


def failure(exc: BaseException) -> tuple[ExitStatus, str] | None:
    """The exit status and the message (without the command's name) of an exception that
    ends a command, or None for an exception that is a bug (left to propagate)."""
    if isinstance(exc, Interrupted):
        return exc.status, f"interrupted by {signal.Signals(exc.signum).name}"
    if isinstance(exc, KeyboardInterrupt):
        return ExitStatus.INTERRUPTED, "interrupted"
    if isinstance(exc, SimulationError):
        return ExitStatus.FAILED, f"simulation failed: {exc}"
    if isinstance(exc, MecanumError):
        return ExitStatus.BAD_INPUT, f"error: {exc}"
    if isinstance(exc, OSError):
        return ExitStatus.FAILED, f"error: {_os_message(exc)}"
    if isinstance(exc, MemoryError):
        return ExitStatus.FAILED, "error: out of memory"
    return None


def run_command(name: str, command: Callable[[], int]) -> int:
    """Run one command under the policy of this module; returns its exit status.

    Args:
      name: The command, for the message (``tour``, ``sweep``).
      command: Does the work; returns the status of a finished run.
    """
    with signal_handlers():
        try:
            return command()
        except BaseException as exc:
            outcome = failure(exc)
            if outcome is None:
                raise
            status, message = outcome
            print(f"mecanum-mj {name}: {message}", file=sys.stderr)
            return int(status)


def default_workers() -> int:
    """Cores this process may use (the default of every ``--workers``)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


_PR_SET_PDEATHSIG = 1
"""``prctl`` option: the signal a process gets when its parent dies (Linux)."""


def _die_with_parent(parent: int) -> None:
    """Ask the kernel to SIGKILL this process when its parent dies; exit now if the parent
    already has (Linux; elsewhere only the check)."""
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent:
        os._exit(1)


def worker_init(parent: int) -> None:
    """Initialiser of a pool worker started by process ``parent``: on Linux the kernel kills
    it when the parent dies, however it dies (``PR_SET_PDEATHSIG``), and a worker started
    after its parent already died exits at once; it ignores SIGINT (Ctrl-C reaches the whole
    process group, and only the main process handles it)."""
    _die_with_parent(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def kill_workers(pool: concurrent.futures.ProcessPoolExecutor) -> None:
    """Cancel what has not started and SIGKILL the pool's worker processes."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.kill()
    for process in processes:
        process.join()


__all__ = ["HANDLED_SIGNALS", "ExitStatus", "Interrupted", "default_workers",
           "deferred_signals", "failure", "kill_workers", "run_command", "signal_handlers",
           "worker_init"]
