"""What produced an output: the package and its git commit, the versions of the numerical
libraries, the platform, and the contact settings a run used.

Every output a user compares (``summary.json`` of a run or a tracking run, a sweep's
``sweep.json`` and rows, the MCAP's ``versions`` metadata record) carries
:func:`provenance`, so two results that differ can be told apart by what made them:
a MuJoCo release, a numpy build, another commit or another contact preset.
"""

from __future__ import annotations

import functools
import importlib.metadata
import platform
import subprocess
import sys
from pathlib import Path
from typing import Any

from mecanum_mj.model.params import PRESET_TIMESTEP, ContactParams

PACKAGE = "mecanum-mj"
"""The distribution name of this package."""

NUMERICAL_PACKAGES = ("mujoco", "numpy", "scipy")
"""Packages whose versions can change a result's numbers (MuJoCo's solver and collision,
numpy's SIMD and BLAS dispatch, scipy's interpolation and linear algebra)."""

_OUTPUT_PACKAGES = ("trimesh", "mcap", "mcap-protobuf-support", "foxglove-schemas-protobuf",
                    "foxglove-sdk")
"""Packages that build the model geometry or write the logs, recorded beside them."""

_GIT_TIMEOUT_S = 5.0
"""Longest wait for ``git`` to answer [s]; a slow or absent git means no commit is named."""


def package_versions(packages: tuple[str, ...] = (PACKAGE, *NUMERICAL_PACKAGES,
                                                 *_OUTPUT_PACKAGES)) -> dict[str, str]:
    """Installed versions of ``packages`` (``"not installed"`` where absent)."""
    versions = {}
    for package in packages:
        try:
            versions[package] = importlib.metadata.version(package)
        except importlib.metadata.PackageNotFoundError:
            versions[package] = "not installed"
    return versions


@functools.cache
def git_commit() -> str | None:
    """The commit of the source tree this package runs from, with ``-dirty`` when it has
    uncommitted changes; None outside a git checkout (an installed wheel) or without git."""
    source = Path(__file__).resolve().parent.parent
    if not (source / ".git").exists():
        return None
    try:
        head = subprocess.run(["git", "-C", str(source), "rev-parse", "HEAD"],
                              capture_output=True, text=True, timeout=_GIT_TIMEOUT_S,
                              check=True).stdout.strip()
        status = subprocess.run(["git", "-C", str(source), "status", "--porcelain",
                                 "--untracked-files=no"], capture_output=True, text=True,
                                timeout=_GIT_TIMEOUT_S, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return f"{head}-dirty" if status else head


def platform_name() -> str:
    """The Python implementation and version, the OS and the machine, in one line."""
    return (f"{platform.python_implementation()} {platform.python_version()}, "
            f"{platform.system()} {platform.release()}, {platform.machine()}")


def contact_provenance(contact: ContactParams) -> dict[str, Any]:
    """The contact settings of a run: the preset they equal (None when they equal none)
    and every resolved setting by its flat name."""
    preset = next((p.value for p in PRESET_TIMESTEP if ContactParams.preset(p) == contact),
                  None)
    return {"preset": preset, "settings": contact.flat()}


def provenance(contact: ContactParams | None = None) -> dict[str, Any]:
    """What produced an output, JSON-ready.

    Args:
      contact: The contact settings of the run, when it ran the contact model.

    Returns:
      ``{"versions": {package: version}, "git_commit": str | None, "python": str,
      "platform": str}``, and ``"contact"`` (:func:`contact_provenance`) when given.
    """
    out: dict[str, Any] = {"versions": package_versions(), "git_commit": git_commit(),
                           "python": sys.version.split()[0], "platform": platform_name()}
    if contact is not None:
        out["contact"] = contact_provenance(contact)
    return out


def provenance_line() -> str:
    """:func:`provenance` without the contact settings, as one line of text: what files
    without structured metadata carry (a PNG's ``Software`` text, an MP4's or a GIF's
    comment)."""
    record = provenance()
    versions = record["versions"]
    commit = record["git_commit"]
    own = f"{PACKAGE} {versions[PACKAGE]}" + (f" ({commit})" if commit else "")
    libraries = ", ".join(f"{p} {versions[p]}" for p in NUMERICAL_PACKAGES)
    return f"{own}; {libraries}; {record['platform']}"


def numerical_versions(record: dict[str, Any]) -> dict[str, str]:
    """The versions in a :func:`provenance` record that can change numbers (the package
    itself and :data:`NUMERICAL_PACKAGES`): what a resumed sweep must share with its rows."""
    versions = record.get("versions", {})
    return {p: versions.get(p, "unknown") for p in (PACKAGE, *NUMERICAL_PACKAGES)}


__all__ = ["NUMERICAL_PACKAGES", "PACKAGE", "contact_provenance", "git_commit",
           "numerical_versions", "package_versions", "platform_name", "provenance",
           "provenance_line"]
