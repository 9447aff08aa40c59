"""The result of :func:`analytic.simulate`: sampled runs of a batch of vehicles, each with the
reduced form it was integrated in."""

from __future__ import annotations

import dataclasses

from analytic.core.errors import ParameterError
from analytic.core.samples import Samples
from analytic.reduced.forms import ModelForm


@dataclasses.dataclass(frozen=True, eq=False)
class Trajectory(Samples):
    """Sampled reduced-model runs (:class:`~analytic.core.samples.Samples`), with the form
    of each vehicle; the wheel speeds are J nu.

    Attributes:
      forms: The model form of each vehicle, length B.
    """

    forms: tuple[ModelForm, ...]

    def __post_init__(self) -> None:
        if len(self.forms) != len(self.params):
            raise ParameterError("params", len(self.params),
                                 f"needs one VehicleParams per vehicle ({len(self.forms)})")
        super().__post_init__()
