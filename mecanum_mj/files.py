"""Files that appear only when complete: written under a temporary name beside the target,
then renamed onto it (``os.replace`` is atomic within a folder).

One home for every write of the package:

- :class:`PartialFile`: a file streamed under a temporary name (an MCAP, a video), moved
  onto its target by :meth:`PartialFile.commit` and removed by :meth:`PartialFile.discard`;
  as a context manager it commits when the block succeeds and discards on any exception,
  ``KeyboardInterrupt`` included.
- :func:`atomic_path`: the temporary path of a :class:`PartialFile`, for writers that take a
  file name (matplotlib, Pillow, numpy, csv).
- :func:`write_bytes` and :func:`write_json`: whole files in one call.
- :func:`output_set`: the files of one run as one transaction: every file above completes
  under its temporary name and all are renamed together when the run succeeds, or all
  removed (:class:`OutputSet`).

And of the folders they go to, and the files read from the user:

- :func:`claimed_folder`: an output folder for the length of a run, locked against a second
  run (:class:`FolderLock`), cleared of what a killed run left (:func:`remove_stale`), and
  removed again if the run fails and leaves it empty (:func:`made_folder`).
- :func:`read_input` (from :mod:`analytic.core.inputs`): an input file, refused unless it is a
  regular file, decoded as UTF-8 (with or without a byte-order mark) with a message naming
  the file and the byte.
- :func:`safe_name`: a name from a file made fit to be part of a path.
"""

from __future__ import annotations

import contextlib
import contextvars
import errno
import fcntl
import json
import math
import os
import re
import secrets
import tempfile
import types
from collections.abc import Iterator
from enum import Enum
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from analytic.core.errors import ParameterError
from analytic.core.inputs import read_input, read_input_bytes
from mecanum_mj.lifecycle import deferred_signals

NAME_MAX = 255
"""Longest file name [bytes] of the usual file systems (ext4, xfs, tmpfs, btrfs)."""


def temporary_beside(path: str | os.PathLike[str]) -> Path:
    """A new empty file ``.<stem>.<random>.<suffix>`` beside ``path``.

    The suffix is kept so that encoders that go by the file name (imageio, numpy) write the
    right format.
    """
    path = Path(path)
    # A name of NAME_MAX bytes less the dot, the random part and the suffix: a target whose
    # own name is near the limit still gets a temporary beside it.
    room = NAME_MAX - len(f"..{secrets.token_hex(4)}{path.suffix}".encode())
    stem = path.stem.encode()[:max(room, 1)].decode(errors="ignore")
    for _ in range(100):
        tmp = path.parent / f".{stem}.{secrets.token_hex(4)}{path.suffix}"
        try:
            # Mode 0o666 less the umask, like the file a plain open() would create.
            os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
        except FileExistsError:
            continue
        return tmp
    raise FileExistsError(f"no free temporary name beside {path}")


class PartialFile:
    """A file being written under a temporary name, moved onto ``target`` when complete.

    Args:
      target: The file to produce.
      temp: The temporary name (default: a new hidden file beside ``target`` with its
        suffix, :func:`temporary_beside`); it must be in the target's folder.

    Attributes:
      target: The file to produce.
      temp: Where the content is written until :meth:`commit`.
    """

    def __init__(self, target: str | os.PathLike[str], *,
                 temp: str | os.PathLike[str] | None = None) -> None:
        self.target = Path(target)
        self.temp = temporary_beside(self.target) if temp is None else Path(temp)
        self._done = False

    def commit(self) -> Path:
        """Rename the temporary file onto the target (once); returns the target. Within an
        :func:`output_set` the file is complete but the rename waits for the set's end:
        the set owns it from here on."""
        if not self._done:
            self._done = True
            current = _OUTPUT_SET.get()
            if current is not None:
                current.add(self)
                return self.target
            self._rename()
        return self.target

    def _rename(self) -> None:
        try:
            os.replace(self.temp, self.target)
        finally:
            self.temp.unlink(missing_ok=True)

    def discard(self) -> None:
        """Remove the temporary file; the target is left as it was (idempotent; nothing
        once committed)."""
        if not self._done:
            self._done = True
            self.temp.unlink(missing_ok=True)

    def __enter__(self) -> PartialFile:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: types.TracebackType | None) -> None:
        if exc_type is None:
            self.commit()
        else:
            self.discard()


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """A temporary path beside ``path``, renamed onto it when the block succeeds and
    removed whatever happens otherwise."""
    with PartialFile(path) as part:
        yield part.temp


class OutputSet:
    """The files of one run, each complete under its temporary name, renamed onto their
    targets together when the run succeeds (:func:`output_set`), all removed when it fails,
    with the folders made for them.

    A run thus leaves all its outputs or none: a full disk at the last file leaves no
    ``run.npz`` of a run without its ``summary.json``. The renames run with signals held
    back (:func:`~mecanum_mj.lifecycle.deferred_signals`); a rename that fails (a target
    turned into a folder meanwhile) removes the temporaries not yet renamed.
    """

    def __init__(self) -> None:
        self.parts: list[PartialFile] = []
        self.folders: list[Path] = []

    def add(self, part: PartialFile) -> None:
        """Take over a complete :class:`PartialFile`, renamed at :meth:`commit`."""
        self.parts.append(part)

    def add_folders(self, folders: list[Path]) -> None:
        """Folders made for the set's files (deepest first), removed at :meth:`discard`
        when left empty."""
        self.folders[:0] = folders

    def commit(self) -> None:
        """Rename every file onto its target, in the order they were completed."""
        with deferred_signals():
            done = 0
            try:
                for part in self.parts:
                    part._rename()
                    done += 1
            except BaseException:
                self.parts = self.parts[done:]
                self.discard()
                raise

    def discard(self) -> None:
        """Remove every temporary, then the set's folders left empty."""
        for part in self.parts:
            part.temp.unlink(missing_ok=True)
        self.parts = []
        remove_empty(self.folders)
        self.folders = []


_OUTPUT_SET: contextvars.ContextVar[OutputSet | None] = contextvars.ContextVar(
    "mecanum_mj_output_set", default=None)


@contextlib.contextmanager
def output_set() -> Iterator[OutputSet]:
    """For the length of the block, every :class:`PartialFile` (so every write of this
    module) and every folder :func:`writable_folder` makes belongs to one
    :class:`OutputSet`: committed together when the block succeeds, discarded when it
    raises (interrupts included). A block inside another joins the outer set."""
    outer = _OUTPUT_SET.get()
    if outer is not None:
        yield outer
        return
    current = OutputSet()
    token = _OUTPUT_SET.set(current)
    try:
        yield current
    except BaseException:
        _OUTPUT_SET.reset(token)
        current.discard()
        raise
    _OUTPUT_SET.reset(token)
    current.commit()


def write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; returns the path."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def json_default(value: Any) -> Any:
    """``json.dumps``'s ``default``: numpy scalars and arrays, tuples, enums and paths as
    JSON values; anything else raises ``TypeError``."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, tuple):
        return list(value)
    if isinstance(value, Enum):
        return value.value
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def _finite(value: Any) -> Any:
    """Replace non-finite floats by None so the JSON stays standard."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    return value


def _json_text(data: Any) -> str:
    """``data`` as indented, standard JSON (NaN and infinities as null; numpy scalars and
    arrays, tuples, enums and paths as their JSON values), ending in a newline."""
    return json.dumps(_finite(json.loads(json.dumps(data, default=json_default))),
                      indent=2) + "\n"


def write_json(path: str | os.PathLike[str], data: Any) -> Path:
    """Atomically write ``data`` as indented, standard JSON (NaN and infinities as null,
    numpy values, tuples, enums and paths as their JSON values); returns the path."""
    return write_bytes(path, _json_text(data).encode())


TEMPORARY_NAME = re.compile(r"\..+\.[0-9a-f]{8}(\.[A-Za-z0-9]+)?|.+\.part|\.write-test-.+")
"""Names of the temporaries of this module (:func:`temporary_beside`, ``<file>.part``) and
of :func:`writable_folder`'s probe: what a killed run leaves behind."""

LOCK_FILE = ".mecanum-mj.lock"
"""The lock file of an output folder (holds the PID of the run that uses it)."""


def remove_stale(folder: str | os.PathLike[str]) -> list[Path]:
    """Remove the temporaries (:data:`TEMPORARY_NAME`) a killed run left in ``folder``
    and its subfolders one level down; returns what was removed.

    Call it only while holding the folder's :class:`FolderLock`, so no live run's
    temporaries are touched.
    """
    root = Path(folder)
    removed = []
    for parent in [root, *(p for p in root.iterdir() if p.is_dir() and not p.is_symlink())]:
        for path in parent.iterdir():
            if path.name != LOCK_FILE and TEMPORARY_NAME.fullmatch(path.name) \
                    and path.is_file() and not path.is_symlink():
                path.unlink(missing_ok=True)
                removed.append(path)
    return removed


def missing_folders(path: str | os.PathLike[str]) -> list[Path]:
    """``path`` and those of its parents that do not exist, deepest first (what making it
    creates). A name the system refuses (too long) counts as missing."""
    missing = []
    for folder in [Path(path), *Path(path).parents]:
        try:
            if folder.exists():
                break
        except OSError:
            pass
        missing.append(folder)
    return missing


def remove_empty(folders: list[Path]) -> None:
    """Remove those of ``folders`` (deepest first, so a parent after its children) that
    are empty."""
    for folder in folders:
        with contextlib.suppress(OSError):
            folder.rmdir()


def _made(out: str | os.PathLike[str], name: str) -> tuple[Path, list[Path]]:
    path = Path(out)
    created = missing_folders(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path, prefix=".write-test-"):
            pass
    except OSError as exc:
        remove_empty(created)
        reason = exc.strerror or type(exc).__name__
        raise ParameterError(name, str(path), f"must be a writable folder ({reason})") from None
    return path, created


def writable_folder(out: str | os.PathLike[str], name: str = "--out") -> Path:
    """Create ``out`` if needed and make sure files can be written there; within an
    :func:`output_set` the folders made belong to the set.

    Raises:
      ParameterError: the folder cannot be created or written (names ``name``, the folder
        and why).
    """
    path, created = _made(out, name)
    current = _OUTPUT_SET.get()
    if current is not None:
        current.add_folders(created)
    return path


@contextlib.contextmanager
def made_folder(out: str | os.PathLike[str], name: str = "--out") -> Iterator[Path]:
    """:func:`writable_folder` for the length of a block: the folders this call created
    (``out`` and its missing parents, ``runs/`` of ``runs/coast``) are removed again if the
    block fails (any exception, interrupts included) and leaves them empty; within an
    :func:`output_set`, when the set is discarded."""
    current = _OUTPUT_SET.get()
    if current is not None:
        yield writable_folder(out, name)
        return
    path, created = _made(out, name)
    try:
        yield path
    except BaseException:
        remove_empty(created)
        raise


class FolderLock:
    """An exclusive lock on an output folder (``flock`` on :data:`LOCK_FILE` in it).

    The lock ends with the process that holds it, however it ends, so a killed run never
    leaves a folder locked. The holder's PID is written into the file for the message a
    second run gets. Re-entrant within a process.

    Args:
      folder: The folder (it must exist).
      name: The option or argument naming it, for messages.
    """

    _held: ClassVar[dict[Path, int]] = {}
    """Folder -> lock file descriptor of the locks this process holds."""

    def __init__(self, folder: str | os.PathLike[str], name: str = "--out") -> None:
        self.folder = Path(folder).resolve()
        self.name = name
        self.path = self.folder / LOCK_FILE
        self._fd: int | None = None
        self._owner = False

    def acquire(self) -> None:
        """Take the lock.

        Raises:
          ParameterError: another process holds it (names the process).
        """
        if self.folder in self._held:
            self._fd = self._held[self.folder]
            return
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "unknown"
                os.close(fd)
                if exc.errno not in (errno.EAGAIN, errno.EACCES):
                    raise
                raise ParameterError(self.name, str(self.folder),
                                     f"is in use by another mecanum-mj run (process "
                                     f"{holder}); wait for it to end or choose another "
                                     "folder") from None
            # A holder that was releasing may have removed the file we opened: lock the
            # file that is at the path now.
            try:
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self._fd = fd
        self._owner = True
        self._held[self.folder] = fd

    def release(self) -> None:
        """Remove the lock file and release the lock (idempotent)."""
        if self._fd is None:
            return
        if self._owner:
            del self._held[self.folder]
            with contextlib.suppress(OSError):
                self.path.unlink()
            os.close(self._fd)
        self._fd = None

    def __enter__(self) -> FolderLock:
        self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


@contextlib.contextmanager
def claimed_folder(out: str | os.PathLike[str], name: str = "--out") -> Iterator[Path]:
    """An output folder for the length of a run: created if needed (and removed again if
    the run fails and leaves it empty), locked against other runs, cleared of the
    temporaries a killed run left.

    Raises:
      ParameterError: the folder cannot be written, or another run holds it.
    """
    with made_folder(out, name) as path, FolderLock(path, name):
        remove_stale(path)
        yield path


_UNSAFE = re.compile(r"[^A-Za-z0-9_.-]+")


def safe_name(name: object, default: str = "run") -> str:
    """``name`` fit to be one component of a path: characters other than letters, digits,
    ``_``, ``-`` and ``.`` become ``_``, and leading dots go (no ``..``, no hidden file,
    no folder separator); ``default`` when nothing is left."""
    cleaned = _UNSAFE.sub("_", str(name)).lstrip(".")
    return cleaned[:100] or default


__all__ = ["LOCK_FILE", "NAME_MAX", "TEMPORARY_NAME", "FolderLock", "OutputSet", "PartialFile",
           "atomic_path", "claimed_folder", "json_default", "made_folder", "missing_folders",
           "output_set", "read_input", "read_input_bytes", "remove_empty", "remove_stale",
           "safe_name", "temporary_beside", "writable_folder", "write_bytes", "write_json"]
