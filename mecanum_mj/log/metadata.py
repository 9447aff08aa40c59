"""The metadata records of a run's MCAP file, each str -> str (their reference:
``docs/mcap.md``)."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

from analytic.core.params import VehicleParams
from mecanum_mj.provenance import provenance


def versions_metadata() -> dict[str, str]:
    """The MCAP ``versions`` record: :func:`mecanum_mj.provenance.provenance` as str -> str
    (package versions by name, ``git_commit``, ``python``, ``platform``)."""
    record = provenance()
    return {**record["versions"], "git_commit": record["git_commit"] or "none",
            "python": record["python"], "platform": record["platform"]}


def params_metadata(params: VehicleParams) -> dict[str, str]:
    """The fields of ``params`` as a str -> str mapping (``repr`` of each value)."""
    return {f.name: repr(getattr(params, f.name)) for f in dataclasses.fields(params)}


def run_metadata(*, interrupted: bool, steps: int, t_last: float,
                 models: Sequence[str]) -> dict[str, str]:
    """The ``run`` record written when the file is finished: ``status`` (``complete`` or
    ``interrupted``), the step count, the last step's time [s], the reference model (the
    first of ``models``) and every model, comma-separated."""
    return {
        "status": "interrupted" if interrupted else "complete",
        "steps": str(steps),
        "t_last": repr(t_last),
        "reference": models[0],
        "models": ",".join(models),
    }


__all__ = ["params_metadata", "run_metadata", "versions_metadata"]
