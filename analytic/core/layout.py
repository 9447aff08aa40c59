"""Roller layouts: which way each wheel's rollers are twisted (the seed's Table 1 gamma_i).

A mecanum wheel's rollers make the angle gamma (``VehicleParams.gamma``, pi/4) with its axle,
twisted one way or the other: the wheel's *handedness* h_i = +1 or -1. In wheel i's frame
(X_w along the outward axle, Y_w = Z x X_w its rolling direction, Z up) the roller at the
bottom has its axis along (cos gamma, h_i sin gamma, 0). In the seed's Table 1 notation
(Lin & Shih's angles) that is the roller angle

    gamma_i = h_i (pi/2 + gamma),                                            (Table 1)

which for gamma = pi/4 is Table 1's -(pi/2 + pi/4), +(pi/2 + pi/4), -(...), +(...) for the
seed's vehicle: h = (-1, +1, -1, +1).

Named layouts (:class:`RollerLayout`):

- ``diamond``: the seed's layout and the default. Floor rollers along (1,-1), (1,1), (1,-1),
  (1,1)/sqrt2 in {R} for wheels 1..4: they form a diamond seen from above (the usual X on
  top). Yaw lever a + b.
- ``x``: Lin & Shih's printed gamma signs, h = (+1, -1, +1, -1): every wheel mirrored, the
  floor rollers form an X (the wheels mounted on the wrong corners). Yaw lever |a - b|.

Any other ±1 pattern (one or two wheels swapped) is given as ``VehicleParams.roller_handedness``.
"""

from __future__ import annotations

import enum
from collections.abc import Sequence
from typing import Any

from analytic.core.errors import ParameterError

NUM_WHEELS = 4


class RollerLayout(enum.StrEnum):
    """A named roller layout (module docstring); the value is the name a CLI or sweep uses."""

    DIAMOND = "diamond"
    X = "x"

    @property
    def handedness(self) -> tuple[int, int, int, int]:
        """h_i for wheels 1..4 (+1 or -1)."""
        return _HANDEDNESS[self]


_HANDEDNESS: dict[RollerLayout, tuple[int, int, int, int]] = {
    RollerLayout.DIAMOND: (-1, 1, -1, 1),
    RollerLayout.X: (1, -1, 1, -1),
}

LAYOUT_NAMES: tuple[str, ...] = tuple(layout.value for layout in RollerLayout)
"""The named layouts' names, default first."""


def get_layout(value: Any) -> RollerLayout:
    """The :class:`RollerLayout` called ``value`` (or ``value`` itself if it is one).

    Raises:
      ParameterError: unknown name; the message lists the valid names.
    """
    if isinstance(value, RollerLayout):
        return value
    if isinstance(value, str) and value in LAYOUT_NAMES:
        return RollerLayout(value)
    raise ParameterError("roller_layout", value,
                         f"must be a RollerLayout or one of {', '.join(LAYOUT_NAMES)}")


def check_handedness(value: Any) -> tuple[int, int, int, int]:
    """``value`` as a tuple of 4 handedness signs, each +1 or -1 (wheels 1..4).

    Raises:
      ParameterError: not a sequence of 4 entries, or an entry other than +1 and -1.
    """
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
        raise ParameterError("roller_handedness", value,
                             f"must be a sequence of {NUM_WHEELS} signs, each +1 or -1")
    if len(value) != NUM_WHEELS:
        raise ParameterError("roller_handedness", tuple(value),
                             f"needs {NUM_WHEELS} signs (wheels 1..4), each +1 or -1; "
                             f"got {len(value)}")
    out = []
    for h in value:
        if isinstance(h, bool) or h not in (1, -1):
            raise ParameterError("roller_handedness", tuple(value),
                                 "every entry must be +1 or -1 (diamond: "
                                 f"{RollerLayout.DIAMOND.handedness}, x: "
                                 f"{RollerLayout.X.handedness})")
        out.append(int(h))
    return (out[0], out[1], out[2], out[3])


def layout_of(handedness: Sequence[int]) -> RollerLayout | None:
    """The named layout with this handedness, or None for a mixed one."""
    h = tuple(int(x) for x in handedness)
    for layout in RollerLayout:
        if layout.handedness == h:
            return layout
    return None
