"""Stand-alone entry point of the sweep command, ``python -m mecanum_mj.sweep.cli FILE --out
DIR``; the command's options and what it runs are :mod:`mecanum_mj.cli.sweep`."""

from __future__ import annotations

from mecanum_mj.cli.sweep import main

__all__ = ["main"]

if __name__ == "__main__":
    raise SystemExit(main())
