"""One constructor for every controller kind."""

from __future__ import annotations

from analytic.core.errors import ParameterError
from analytic.core.params import VehicleParams
from analytic.reduced.forms import ModelForm
from analytic.tracking.control.adaptive import Adaptive
from analytic.tracking.control.base import Controller
from analytic.tracking.control.computed_torque import ComputedTorque
from analytic.tracking.control.feedforward import Feedforward
from analytic.tracking.control.gains import AdaptiveGains, ComputedTorqueGains
from analytic.tracking.control.settings import ControllerKind, LoopSettings
from analytic.tracking.paths import DesiredPath


def make_controller(kind: str | ControllerKind, path: DesiredPath, *,
                    params: VehicleParams = VehicleParams(),  # noqa: B008
                    design_form: str | ModelForm = "corrected_rollers",
                    loop: LoopSettings = LoopSettings(),  # noqa: B008
                    gains: ComputedTorqueGains | AdaptiveGains | None = None) -> Controller:
    """A controller of ``kind`` for ``path``, designed on ``design_form`` with ``params``.

    ``gains`` must match the kind (:class:`ComputedTorqueGains` for computed torque,
    :class:`AdaptiveGains` for the adaptive law, None for feed-forward); None gives the
    kind's defaults.
    """
    k = ControllerKind.parse(kind)
    if k is ControllerKind.FEEDFORWARD:
        if gains is not None:
            raise ParameterError("gains", type(gains).__name__, "feed-forward takes no gains")
        return Feedforward(path, params=params, design_form=design_form, loop=loop)
    if k is ControllerKind.COMPUTED_TORQUE:
        ct = ComputedTorqueGains() if gains is None else gains
        if not isinstance(ct, ComputedTorqueGains):
            raise ParameterError("gains", type(gains).__name__,
                                 "computed torque takes ComputedTorqueGains")
        return ComputedTorque(path, params=params, design_form=design_form, loop=loop, gains=ct)
    ad = AdaptiveGains() if gains is None else gains
    if not isinstance(ad, AdaptiveGains):
        raise ParameterError("gains", type(gains).__name__, "the adaptive law takes AdaptiveGains")
    return Adaptive(path, params=params, design_form=design_form, loop=loop, gains=ad)
