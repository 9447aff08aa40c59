"""Tracking controllers designed on a reduced form, sampled with a zero-order hold.

Every controller has ``reset()`` and ``torque(t, measured_state) -> tau (4,)``; a plant's
stepping loop calls ``torque`` as often as it steps, and the controller samples at its own
rate (:class:`LoopSettings`).
"""

from analytic.tracking.control.adaptive import Adaptive, true_parameters
from analytic.tracking.control.base import STATE_NAMES, Controller, ControllerLog, wrap_angle
from analytic.tracking.control.computed_torque import ComputedTorque, body_pose_error
from analytic.tracking.control.factory import make_controller
from analytic.tracking.control.feedforward import Feedforward
from analytic.tracking.control.gains import (
    ADAPTED,
    ADAPTED_UNITS,
    AdaptiveGains,
    ComputedTorqueGains,
)
from analytic.tracking.control.settings import (
    DEFAULT_CONTROL_RATE,
    DEFAULT_TORQUE_LIMIT,
    ControllerKind,
    LoopSettings,
    SensorNoise,
)

__all__ = [
    "ADAPTED",
    "ADAPTED_UNITS",
    "DEFAULT_CONTROL_RATE",
    "DEFAULT_TORQUE_LIMIT",
    "STATE_NAMES",
    "Adaptive",
    "AdaptiveGains",
    "ComputedTorque",
    "ComputedTorqueGains",
    "Controller",
    "ControllerKind",
    "ControllerLog",
    "Feedforward",
    "LoopSettings",
    "SensorNoise",
    "body_pose_error",
    "make_controller",
    "true_parameters",
    "wrap_angle",
]
