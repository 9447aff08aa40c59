"""Files read from the user: refused unless regular files, decoded as UTF-8 with a message
naming the file and the byte."""

from __future__ import annotations

import os
import stat

from analytic.core.errors import ParameterError


def read_input(path: str | os.PathLike[str], what: str) -> str:
    """The text of an input file, decoded as UTF-8 (a leading byte-order mark, as
    spreadsheets write it, is dropped).

    Args:
      path: The file.
      what: What it is, for messages (``csv``, ``sweep file``).

    Raises:
      ParameterError: the file is missing, unreadable, not a regular file (a FIFO, a
        device, a folder: reading those could block or never end), or not UTF-8 text
        (names the byte).
    """
    data = read_input_bytes(path, what)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ParameterError(what, os.fspath(path),
                             f"is not UTF-8 text (byte 0x{data[exc.start]:02x} at offset "
                             f"{exc.start})") from None
    if "\0" in text:
        raise ParameterError(what, os.fspath(path),
                             f"is binary, not text (NUL byte at offset {text.index(chr(0))})")
    return text


def read_input_bytes(path: str | os.PathLike[str], what: str) -> bytes:
    """The bytes of an input file; see :func:`read_input` for what is refused."""
    try:
        # O_NONBLOCK: opening a FIFO must not wait for a writer before it is refused.
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except OSError as exc:
        raise ParameterError(what, os.fspath(path),
                             f"cannot be read ({exc.strerror})") from None
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        kind = ("a folder" if stat.S_ISDIR(mode) else "a FIFO" if stat.S_ISFIFO(mode)
                else "not a regular file")
        raise ParameterError(what, os.fspath(path), f"is {kind}; give a regular file")
    os.set_blocking(fd, True)
    with open(fd, "rb") as fh:
        try:
            return fh.read()
        except OSError as exc:
            raise ParameterError(what, os.fspath(path),
                                 f"cannot be read ({exc.strerror})") from None


__all__ = ["read_input", "read_input_bytes"]
