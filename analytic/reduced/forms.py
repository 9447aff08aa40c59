"""Named forms of the reduced model: the printed Lin & Shih equations and their corrections.

Each switch of :class:`ModelForm` is one erratum of docs/errata.md or one roller term, so a study
can turn them on one at a time (``dataclasses.replace(FORMS["lin_shih"], gyroscopic=True)``).
Every form has errata 1 (I_w / r^2 in m33) and 4 (S = diag(sgn(phidot))) applied.
"""

from __future__ import annotations

import dataclasses
import types
from collections.abc import Mapping
from typing import Literal

from analytic.core.errors import ParameterError

YawInertia = Literal["lin_shih", "exact"]
ComConvention = Literal["printed", "physical"]
RollerSpin = Literal["contact", "all", "memory"]

YAW_INERTIAS: tuple[str, ...] = ("lin_shih", "exact")
COM_CONVENTIONS: tuple[str, ...] = ("printed", "physical")
ROLLER_SPINS: tuple[str, ...] = ("contact", "all", "memory")


@dataclasses.dataclass(frozen=True)
class ModelForm:
    """Which version of Eq. (2) to integrate.

    Attributes:
      yaw_inertia: ``"lin_shih"``: m33 = I_b + m_b |d|^2 + 4 (m_w + I_w/r^2)(a + b)^2, the
        printed value with erratum 1 fixed; ``"exact"`` (erratum 2): m33 = I_b + m_b |d|^2
        + 4 m_w (a^2 + b^2) + 4 I_wz + 4 I_w (a + b)^2 / r^2.
      gyroscopic: Erratum 3. False treats the wheel (and roller) spin energy as if the
        rolling constraints were holonomic, substituted into T before Lagrange's equations,
        as Lin & Shih do; True projects the constraint forces properly, which adds
        I_w J^T Jdot qdot = (4 I_w / r^2) thetadot (ydot, -xdot, 0): in robot-frame
        velocities the spin inertia then adds to the accelerating mass but not to the
        centripetal term.
      com_convention: Erratum 5. ``"printed"`` reads the seed's d_1, d_2 as
        ``(com_x, com_y)``, which its m13, m23 and C place at G - d_1 X_R - d_2 Y_R, i.e. on
        the wrong side; ``"physical"`` uses d_1, d_2 = ``VehicleParams.d_seed``, putting the
        centre of mass where ``com_x, com_y`` say. They agree when the offset is 0.
      roller_inertia: Add the contact rollers' spin energy as a constant body-frame
        generalized mass (:mod:`analytic.reduced.roller_terms`).
      roller_spin: Which rollers the ``roller_inertia`` term counts. ``"contact"``: only the
        roller in floor contact on each wheel, sweep-averaged
        (:func:`analytic.reduced.roller_terms.averaged_roller_spin_mass`). ``"all"``: every
        roller of every wheel at the contact roller's spin rate
        (:func:`analytic.reduced.roller_terms.all_roller_spin_mass`), the steady state of free
        rollers: a roller keeps its spin when it leaves the floor and meets the floor again
        a revolution later at nearly the same rate, so on a turning wheel all n carry spin
        energy. The contact model bears this out (a strafe with free rollers stores n times
        the contact roller's spin energy). It over-counts on a wheel that does not turn (the
        undriven wheels of a diagonal mode), where only the contact roller spins.
        ``"memory"``: the contact roller in the generalized mass, and every roller off the
        floor in a spin store per wheel, extra states integrated with the vehicle
        (:mod:`analytic.reduced.roller_memory`; docs/roller_memory.md): rollers leave the
        floor with their contact spin and re-enter through a momentum-conserving impulse.
      sweep_ends: With ``roller_spin="memory"``: rollers leave with the spin of the sweep's
        end (the contact rows at psi = +-pi/n) and re-enter to the spin of its start;
        False uses the sweep-mean row both ways.
      lever_loss: With ``roller_spin="memory"``: the loss of the lever jump at every
        hand-over (the contact point jumps x_c -> -x_c along the axle), a drag
        proportional to |phidot_i| w^2.
      store_compartments: Compartments per wheel of the memory store; 0 means one per
        roller off the floor (n - 1).
      roller_kinematics: Use the sweep-averaged finite-roller Jacobian (along-axle velocity
        divided by kappa = sin(pi/n)/(pi/n)) for wheel speeds, generalized forces and spin
        energy alike.
    """

    yaw_inertia: YawInertia = "exact"
    gyroscopic: bool = True
    com_convention: ComConvention = "physical"
    roller_inertia: bool = False
    roller_kinematics: bool = False
    roller_spin: RollerSpin = "all"
    sweep_ends: bool = False
    lever_loss: bool = False
    store_compartments: int = 0

    def __post_init__(self) -> None:
        if self.yaw_inertia not in YAW_INERTIAS:
            raise ParameterError("yaw_inertia", self.yaw_inertia,
                                 f"must be one of {', '.join(map(repr, YAW_INERTIAS))}")
        if self.com_convention not in COM_CONVENTIONS:
            raise ParameterError("com_convention", self.com_convention,
                                 f"must be one of {', '.join(map(repr, COM_CONVENTIONS))}")
        if self.roller_spin not in ROLLER_SPINS:
            raise ParameterError("roller_spin", self.roller_spin,
                                 f"must be one of {', '.join(map(repr, ROLLER_SPINS))}")
        for name in ("gyroscopic", "roller_inertia", "roller_kinematics", "sweep_ends",
                     "lever_loss"):
            if not isinstance(getattr(self, name), bool):
                raise ParameterError(name, getattr(self, name), "must be True or False")
        count = self.store_compartments
        if isinstance(count, bool) or not isinstance(count, int) or count < 0:
            raise ParameterError("store_compartments", count,
                                 "must be an integer >= 0 (0: one per roller off the floor)")
        if not self.memory:
            for name in ("sweep_ends", "lever_loss"):
                if getattr(self, name):
                    raise ParameterError(name, True, "needs roller_inertia=True with "
                                         "roller_spin='memory'")
            if count:
                raise ParameterError("store_compartments", count, "needs roller_inertia=True "
                                     "with roller_spin='memory'")
        if self.memory and not self.gyroscopic:
            raise ParameterError("gyroscopic", False, "must be True with roller_spin='memory' "
                                 "(the store is a non-holonomic model)")

    @property
    def memory(self) -> bool:
        """Whether this form carries the roller spin store (extra states)."""
        return self.roller_inertia and self.roller_spin == "memory"

    @property
    def name(self) -> str:
        """The preset name if this form is one of :data:`FORMS`, else a compact description."""
        for key, form in FORMS.items():
            if form == self:
                return key
        parts = [f"yaw={self.yaw_inertia}", "gyro" if self.gyroscopic else "no-gyro",
                 f"com={self.com_convention}"]
        if self.roller_inertia:
            parts.append(f"roller-inertia-{self.roller_spin}")
        if self.roller_kinematics:
            parts.append("roller-kinematics")
        if self.sweep_ends:
            parts.append("sweep-ends")
        if self.lever_loss:
            parts.append("lever-loss")
        if self.store_compartments:
            parts.append(f"store-{self.store_compartments}")
        return "+".join(parts)


FORMS: Mapping[str, ModelForm] = types.MappingProxyType({
    "lin_shih": ModelForm(yaw_inertia="lin_shih", gyroscopic=False, com_convention="printed"),
    "corrected": ModelForm(),
    "corrected_rollers": ModelForm(roller_inertia=True, roller_spin="all"),
    "roller_memory": ModelForm(roller_inertia=True, roller_spin="memory", sweep_ends=True,
                               lever_loss=True, roller_kinematics=True, store_compartments=5),
})
"""Named presets: ``lin_shih`` (as printed, errata 1 and 4 applied), ``corrected``
(errata 2, 3 and 5 too), ``corrected_rollers`` (corrected plus the spin inertia of all
rollers, the best match to the contact model), ``roller_memory`` (corrected plus a spin store
of the rollers off the floor, their re-entry impulses, the lever-jump loss and the averaged
finite-roller kinematics: the closest to ``finite_rollers``, docs/roller_memory.md). The
finite-roller kinematic correction (``roller_kinematics``) stays a switch of the other
forms: against the contact model it makes strafe and yaw worse (by about 1 and 0.5 points at
0.5 N m), because the contact model's roller handover loses more than the averaged Jacobian
gains (see the error budget of docs/trust.md)."""


def get_form(form: str | ModelForm) -> ModelForm:
    """The :class:`ModelForm` named ``form`` (or ``form`` itself if it is one).

    Raises:
      ParameterError: unknown name; the message lists the valid names.
    """
    if isinstance(form, ModelForm):
        return form
    if isinstance(form, str) and form in FORMS:
        return FORMS[form]
    raise ParameterError("form", form, f"must be a ModelForm or one of {', '.join(FORMS)}")
