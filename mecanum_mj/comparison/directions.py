"""Does a model move the way Table 2 names? The direction check of a mode run."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from analytic.core.params import VehicleParams
from analytic.modes import mode_effect
from mecanum_mj.records import Track
from mecanum_mj.scenarios import Scenario


@dataclasses.dataclass(frozen=True)
class DirectionCheck:
    """Does a model move the way Table 2 names?

    Attributes:
      model: Track name.
      expected: Expected direction in the initial robot frame (x right, y forward), or
        (0, 0) for a rotation.
      expected_yaw: Expected yaw sign (+1 CCW, -1 CW, 0 none).
      angle_error_deg: Angle between the displacement in the initial robot frame and the
        expected direction [deg] (None for rotations).
      yaw_sign: Sign of the turned angle (0 if under 1 mrad).
      passed: Direction within :data:`DIRECTION_TOLERANCE_DEG` (translations) or yaw sign
        right (rotations).
    """

    model: str
    expected: tuple[float, float]
    expected_yaw: int
    angle_error_deg: float | None
    yaw_sign: int
    passed: bool


DIRECTION_TOLERANCE_DEG = 10.0
"""A mode moves "the right way" when its displacement is within 10 degrees of the table's
direction: the modes are 45 degrees apart, so this cannot confuse two of them, and it
leaves room for the few degrees of heading drift random roller phases cause."""


def direction_check(track: Track, scenario: Scenario,
                    params: VehicleParams | None = None) -> DirectionCheck | None:
    """Check ``track`` against the direction a mode scenario's pattern gives by Eq. 1 on
    ``params``' roller layout (Table 2's own for the default ``diamond``); None if the
    scenario is not a mode."""
    if scenario.mode is None:
        return None
    mode = scenario.mode
    if params is not None:
        effect = mode_effect(params, mode)
        mode = dataclasses.replace(mode, direction=effect.direction, yaw=effect.yaw)
    theta0 = float(track.q[0, 2])
    d = track.q[-1, :2] - track.q[0, :2]
    c, s = math.cos(theta0), math.sin(theta0)
    d_r = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])
    turned = float(track.q[-1, 2] - track.q[0, 2])
    yaw_sign = 0 if abs(turned) < 1e-3 else int(math.copysign(1, turned))
    if mode.yaw != 0:
        return DirectionCheck(track.name, mode.direction, mode.yaw, None, yaw_sign,
                              yaw_sign == mode.yaw)
    norm = float(np.linalg.norm(d_r))
    if norm < 1e-6:
        return DirectionCheck(track.name, mode.direction, 0, None, yaw_sign, False)
    cosang = float(np.clip(np.dot(d_r / norm, mode.direction), -1.0, 1.0))
    angle = math.degrees(math.acos(cosang))
    return DirectionCheck(track.name, mode.direction, 0, angle, yaw_sign,
                          angle <= DIRECTION_TOLERANCE_DEG)
