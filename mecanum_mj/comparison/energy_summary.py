"""The ``"energy"`` object of a comparison's summary: each model's energy books over the run,
under the same keys for every model.

Each entry (:func:`energy_entry`) says where the motor work went::

    motor_work_J + passive_work_J = kinetic_energy_change_J["total"]
                                    + potential_energy_change_J + sum(dissipated_J) + residual_J

``dissipated_J`` is an object by cause (the wheels' Coulomb friction always under
``"wheel_friction"``); ``dissipated_fraction`` is the dissipation other than wheel friction
over the motor work, the share of the work a model loses in its roller-floor contacts. The
contact model books contact normal and tangential work (:mod:`mecanum_mj.sim.audit`), the
rigid finite-roller model its hand-over impacts (:mod:`analytic.finite_rollers`); the
difference of the two fractions is the soft-contact artefact.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from analytic.finite_rollers import EnergyBooks as FiniteRollerBooks
from mecanum_mj.comparison.models import FINITE_ROLLERS
from mecanum_mj.sim import CONTACT
from mecanum_mj.sim.audit import ContactBooks

WHEEL_FRICTION = "wheel_friction"
"""Key of the wheels' Coulomb friction in ``dissipated_J``."""


def energy_entry(motor_work: float, kinetic_change: Mapping[str, float],
                 dissipated: Mapping[str, float], *, potential_change: float = 0.0,
                 passive_work: float = 0.0) -> dict[str, Any]:
    """One model's books as ``summary.json`` writes them [J].

    Args:
      motor_work: Work of the wheel torques over the run.
      kinetic_change: Kinetic energy change by body group (chassis, wheels, rollers);
        ``"total"`` is added.
      dissipated: Energy dissipated by cause, :data:`WHEEL_FRICTION` among them.
      potential_change: Change of potential energy (gravity; 0 for a planar model).
      passive_work: Work of passive forces that are not dissipation (joint springs).

    Returns:
      ``motor_work_J``, ``passive_work_J``, ``kinetic_energy_change_J`` (groups and
      ``total``), ``potential_energy_change_J``, ``dissipated_J``, ``dissipated_fraction``
      (dissipation but wheel friction over motor work; NaN at no work) and ``residual_J``
      (what the books leave unexplained).
    """
    change = {k: float(v) for k, v in kinetic_change.items()}
    change["total"] = sum(change.values())
    lost = {k: float(v) for k, v in dissipated.items()}
    work = float(motor_work)
    other = sum(v for k, v in lost.items() if k != WHEEL_FRICTION)
    return {
        "motor_work_J": work,
        "passive_work_J": float(passive_work),
        "kinetic_energy_change_J": change,
        "potential_energy_change_J": float(potential_change),
        "dissipated_J": lost,
        "dissipated_fraction": other / work if work != 0.0 else float("nan"),
        "residual_J": work + float(passive_work) - change["total"] - float(potential_change)
        - sum(lost.values()),
    }


def contact_energy(books: ContactBooks) -> dict[str, Any]:
    """:func:`energy_entry` of a contact-model run's audit: kinetic energy of chassis,
    wheel hubs and rollers; dissipation in the roller-floor contacts (normal and
    tangential rows), the wheels' friction and any other constraint."""
    kinetic = books.kinetic_change
    return energy_entry(
        books.motor_work, {g: kinetic[g] for g in ("chassis", "wheels", "rollers")},
        {"contact_normal": books.contact_normal,
         "contact_tangential": books.contact_tangential,
         WHEEL_FRICTION: books.wheel_friction,
         "other_constraint": books.other_constraint},
        potential_change=books.potential_change, passive_work=books.passive_work)


def finite_roller_energy(books: FiniteRollerBooks) -> dict[str, Any]:
    """:func:`energy_entry` of a single finite-roller run (books of shape (T,)): kinetic
    energy of the chassis, the wheels (hubs, roller carriers, wheel spin) and the rollers'
    own-axis spin; dissipation in the wheels' friction and the hand-over impacts."""
    return energy_entry(
        float(books.work[-1]),
        {"chassis": float(books.kinetic_chassis[-1] - books.kinetic_chassis[0]),
         "wheels": float(books.kinetic_wheels[-1] - books.kinetic_wheels[0]),
         "rollers": float(books.kinetic_rollers[-1] - books.kinetic_rollers[0])},
        {WHEEL_FRICTION: float(books.friction[-1]),
         "handover_impact": float(books.impact[-1])})


def energy_summary(contact: ContactBooks | None = None,
                   finite_rollers: FiniteRollerBooks | None = None
                   ) -> dict[str, dict[str, Any]]:
    """The summary's ``"energy"`` object: model name -> :func:`energy_entry`, for each model
    that kept energy books.

    Args:
      contact: The contact model's audit (a run stepped with one), or None.
      finite_rollers: The finite-roller run's books (when it is compared), or None.
    """
    out: dict[str, dict[str, Any]] = {}
    if contact is not None:
        out[CONTACT] = contact_energy(contact)
    if finite_rollers is not None:
        out[FINITE_ROLLERS] = finite_roller_energy(finite_rollers)
    return out
