"""Feed-forward only: the design form's inverse dynamics along the desired path."""

from __future__ import annotations

import numpy as np

from analytic.tracking.control.base import Controller
from analytic.tracking.control.settings import ControllerKind
from analytic.tracking.inverse_dynamics import body_rates, wheel_torques


class Feedforward(Controller):
    """tau = P (M nudot_d + c(nu_d)) + r f sgn(J nu_d), evaluated at the sample time.

    The measured state is ignored (it is still sampled and logged): run open loop, the
    drift against the desired path measures the design form's model error.
    """

    kind = ControllerKind.FEEDFORWARD

    def _law(self, t: float, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        nu_d, nudot_d = body_rates(*self.desired(t))
        return wheel_torques(self.model, nu_d, nudot_d)
