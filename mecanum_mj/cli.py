"""The ``mecanum-mj`` command line."""

from __future__ import annotations


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``mecanum-mj`` console script."""
    raise SystemExit("mecanum-mj: not yet wired")
