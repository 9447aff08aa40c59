"""Files that appear only when complete: write to a temporary name beside the target, then
rename it onto the target (``os.replace`` is atomic within a folder)."""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Iterator
from pathlib import Path


def temporary_beside(path: Path) -> Path:
    """A new empty file ``.<stem>.<random>.<suffix>`` beside ``path``.

    The suffix is kept so that encoders that go by the file name (imageio, numpy) write the
    right format.
    """
    for _ in range(100):
        tmp = path.parent / f".{path.stem}.{secrets.token_hex(4)}{path.suffix}"
        try:
            # Mode 0o666 less the umask, like the file a plain open() would create.
            os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
        except FileExistsError:
            continue
        return tmp
    raise FileExistsError(f"no free temporary name beside {path}")


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """A temporary path beside ``path``, renamed onto it when the block succeeds and
    removed whatever happens otherwise."""
    target = Path(path)
    tmp = temporary_beside(target)
    try:
        yield tmp
        os.replace(tmp, target)
    finally:
        tmp.unlink(missing_ok=True)
