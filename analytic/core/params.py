"""Vehicle parameters shared by every model: reduced, finite-roller and MuJoCo contact.

Symbols and default values are those of the seed report (D. Fisher 2014, after Lin & Shih
2013), in SI units. Frames and sign conventions are those of docs/errata.md:
{R} has X_R to the right (width 2a), Y_R forward (length 2b), Z_R up; wheel 1 is
front-right at (a, b), 2 front-left (-a, b), 3 rear-left (-a, -b), 4 rear-right (a, -b).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from analytic.core.errors import (
    ParameterError,
    check_integer,
    check_positive,
    check_range,
    float_array,
    keywords_checked,
)
from analytic.core.layout import (
    NUM_WHEELS,
    RollerLayout,
    check_handedness,
    get_layout,
    layout_of,
)

WHEEL_NAMES = ("front_right", "front_left", "rear_left", "rear_right")
"""Wheel names in the seed's numbering 1..4."""
AXLE_SIGN = (1.0, -1.0, -1.0, 1.0)
"""Sign of X_R along each wheel's outward axle, wheels 1..4: +X_R on the right wheels (1, 4),
-X_R on the left (2, 3). Wheel angle, speed and torque are right-handed about that axle,
i.e. clockwise looking outward."""


@dataclasses.dataclass(frozen=True)
class VehicleParams:
    """Physical description of the vehicle, one object for every model.

    Attributes:
      m_b: Chassis (platform) mass [kg].
      I_b: Chassis yaw inertia about the vertical axis through its centre of mass [kg m^2].
      m_w: Mass of one whole wheel assembly, hub plus rollers [kg].
      I_w: Spin inertia of one wheel assembly about its axle [kg m^2].
      I_wz: Inertia of one wheel assembly about the vertical axis through its centre
        [kg m^2]; the seed omits it (erratum 2 of docs/errata.md). Default I_w / 2, a disc.
      r: Wheel radius [m].
      a: Half the track: wheel-centre to wheel-centre width is 2a [m].
      b: Half the wheelbase: wheel-centre to wheel-centre length is 2b [m].
      com_x: Position of the chassis centre of mass relative to G along X_R [m].
      com_y: Position of the chassis centre of mass relative to G along Y_R [m].
      f: Coulomb friction force f_i >= 0 at each wheel, in wheel order 1..4 [N]; it acts
        as a wheel-axle friction torque r f_i against the wheel's spin.
      n_rollers: Number of passive rollers per wheel.
      gamma: Angle between each roller's axis and the wheel axle [rad] (pi/4 for mecanum),
        in (0, pi/2]; Table 1's roller angle is gamma_i = h_i (pi/2 + gamma)
        (:mod:`analytic.core.layout`). gamma = pi/2 is an omni wheel: J then loses the
        along-axle column (:func:`analytic.reduced.kinematics.jacobian_rank` reports it).
      rho_mid: Roller radius at its middle (the thickest section) [m]. Exact-profile
        rollers covering psi in [-pi/n, pi/n] only fit without interpenetrating their
        neighbours up to about 0.0107 m at n = 12 on this wheel (0.0125 at n = 10, 0.0151
        at n = 8; ``mecanum_mj.model.geometry.check_roller_fit``), hence 0.010.
      m_roller: Mass of one roller [kg]; part of m_w, not in addition to it.
      roller_layout: Named roller layout (:class:`analytic.core.layout.RollerLayout`, or its
        name): ``diamond`` (the seed's) or ``x`` (Lin & Shih's printed gamma signs).
      roller_handedness: Per-wheel handedness h_i = +1 or -1, wheels 1..4, overriding the
        layout's (a vehicle with one or two wheels swapped); None takes the layout's.
    """

    m_b: float = 9.072
    I_b: float = 2.36
    m_w: float = 0.59
    I_w: float = 0.001286
    I_wz: float = 0.000643
    r: float = 0.06602
    a: float = 0.237
    b: float = 0.25
    com_x: float = 0.0
    com_y: float = 0.0
    f: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    n_rollers: int = 12
    gamma: float = math.pi / 4
    rho_mid: float = 0.010
    m_roller: float = 0.015
    roller_layout: RollerLayout = RollerLayout.DIAMOND
    roller_handedness: tuple[int, int, int, int] | None = None

    def __post_init__(self) -> None:
        for name, unit in (
            ("m_b", "kg"),
            ("I_b", "kg m^2"),
            ("m_w", "kg"),
            ("I_w", "kg m^2"),
            ("I_wz", "kg m^2"),
            ("r", "m"),
            ("a", "m"),
            ("b", "m"),
            ("rho_mid", "m"),
            ("m_roller", "kg"),
        ):
            check_positive(name, getattr(self, name), unit)
        check_range("com_x", self.com_x, -self.a, self.a, low_open=True, high_open=True, unit="m")
        check_range("com_y", self.com_y, -self.b, self.b, low_open=True, high_open=True, unit="m")
        f = float_array("f", self.f, f"{NUM_WHEELS} wheel friction forces [N]")
        if f.shape != (NUM_WHEELS,):
            raise ParameterError("f", self.f, f"needs {NUM_WHEELS} wheel friction forces [N]")
        for i, fi in enumerate(f):
            check_range(f"f[{i}]", float(fi), 0.0, math.inf, high_open=True, unit="N")
        object.__setattr__(self, "f", tuple(float(fi) for fi in f))
        object.__setattr__(self, "n_rollers", check_integer("n_rollers", self.n_rollers, 3))
        if isinstance(self.gamma, (int, float)) and self.gamma == 0.0:
            raise ParameterError(
                "gamma", self.gamma,
                "must lie in (0, pi/2] rad: at gamma = 0 the rollers lie along the axle "
                "(Table 1's gamma_i = +-pi/2), no longer a mecanum wheel, and Eq. (1) "
                "divides by cos(gamma_i) = 0")
        check_range("gamma", self.gamma, 0.0, math.pi / 2, low_open=True, unit="rad")
        object.__setattr__(self, "roller_layout", get_layout(self.roller_layout))
        if self.roller_handedness is not None:
            object.__setattr__(self, "roller_handedness",
                               check_handedness(self.roller_handedness))
        check_range("rho_mid", self.rho_mid, 0.0, self.r, low_open=True, high_open=True, unit="m")
        rollers = self.n_rollers * self.m_roller
        if rollers >= self.m_w:
            raise ParameterError(
                "m_roller",
                self.m_roller,
                f"n_rollers * m_roller must be < m_w = {self.m_w:g} kg "
                f"(so the hub keeps a positive mass); at most {self.m_w / self.n_rollers:g} kg",
            )

    @property
    def l(self) -> float:  # noqa: E743 - the seed's symbol
        """Distance from G to each wheel centre, l = sqrt(a^2 + b^2) [m]."""
        return math.hypot(self.a, self.b)

    @property
    def alpha(self) -> float:
        """Angle of G->wheel 1 against X_R, alpha = atan(b / a) [rad]."""
        return math.atan2(self.b, self.a)

    @property
    def k(self) -> float:
        """The seed's K-matrix entry of Eq. (1), k = l sin(pi/4 + alpha) = (a + b) / sqrt(2)
        [m], for the ``diamond`` layout; every layout's per-wheel yaw levers are
        :func:`analytic.reduced.kinematics.yaw_levers`."""
        return (self.a + self.b) / math.sqrt(2.0)

    @property
    def d_seed(self) -> tuple[float, float]:
        """The seed's (d_1, d_2): the printed m13, m23 and C put the centre of mass at
        G - d_1 X_R - d_2 Y_R (erratum 5 of docs/errata.md), so d_1 = -com_x, d_2 = -com_y."""
        return (-self.com_x, -self.com_y)

    @property
    def wheel_positions(self) -> tuple[tuple[float, float], ...]:
        """Wheel-centre (x, y) in {R}, wheels 1..4 [m]."""
        a, b = self.a, self.b
        return ((a, b), (-a, b), (-a, -b), (a, -b))

    @property
    def handedness(self) -> np.ndarray:
        """Roller handedness h_i of wheels 1..4, shape (4,), each +1.0 or -1.0.

        ``roller_handedness`` if given, else the layout's: (-1, 1, -1, 1) for ``diamond``,
        (1, -1, 1, -1) for ``x``. The roller at the bottom of wheel i has its axis along
        (cos gamma, h_i sin gamma, 0) in the wheel frame (X_w outward axle, Y_w = Z x X_w).
        """
        h = self.roller_layout.handedness if self.roller_handedness is None \
            else self.roller_handedness
        return np.array(h, dtype=float)

    @property
    def layout(self) -> RollerLayout | None:
        """The named layout the effective handedness is, or None for a mixed vehicle."""
        return layout_of([int(h) for h in self.handedness])

    @property
    def layout_name(self) -> str:
        """``"diamond"``, ``"x"``, or the handedness written out, e.g. ``"(-1,1,1,1)"``."""
        named = self.layout
        if named is not None:
            return named.value
        return "(" + ",".join(str(int(h)) for h in self.handedness) + ")"

    def replace(self, **changes: object) -> VehicleParams:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)  # type: ignore[arg-type]


VehicleParams.__init__ = keywords_checked(VehicleParams.__init__)  # type: ignore[method-assign]
