"""From recorded MuJoCo states to a contact-model run: the one conversion that single runs,
rollouts and sweeps share."""

from __future__ import annotations

import dataclasses

import numpy as np

from analytic.core.errors import ParameterError
from analytic.core.params import NUM_WHEELS
from mecanum_mj.records import Track, quat_yaw
from mecanum_mj.sim.audit import ContactBooks
from mecanum_mj.sim.index import ModelIndex

CONTACT = "contact"
"""Track name of the contact model's runs."""


@dataclasses.dataclass(frozen=True, eq=False, kw_only=True)
class ContactRun(Track):
    """A recorded contact-model run: a :class:`~mecanum_mj.records.Track` named
    :data:`CONTACT`, T samples every ``record_dt`` from t = 0, with the full chassis pose
    (``pos`` of the chassis frame origin G at axle height, ``quat``) and what only the
    contact model has.

    Attributes:
      roller_angle: Roller hinge angles (T, 4, n) [rad].
      timestep: Integration step [s].
      contacts: Number of floor contacts of each wheel (T, 4), when the run was stepped
        here (:func:`mecanum_mj.sim.simulate_contact`); None from a rollout.
      max_roller_contacts: Most contacts on any one roller at each sample (T,), or None.
      energy: The run's energy books (:class:`~mecanum_mj.sim.audit.ContactBooks`), when
        it was stepped here; None from a rollout.
      energy_series: The books at every sample, cumulative from t = 0 (T, F) [J], columns
        :data:`~mecanum_mj.sim.audit.SERIES_FIELDS`; None from a rollout.
    """

    roller_angle: np.ndarray
    timestep: float
    contacts: np.ndarray | None = None
    max_roller_contacts: np.ndarray | None = None
    energy: ContactBooks | None = None
    energy_series: np.ndarray | None = None

    def airborne_fraction(self) -> float:
        """Fraction of (sample, wheel) pairs with the wheel off the floor (needs
        ``contacts``)."""
        if self.contacts is None:
            raise ParameterError("contacts", None, "a rollout run records no contacts")
        return float(np.mean(self.contacts == 0))

    def track(self) -> Track:
        """The run as a plain :class:`Track` (without the contact-only fields)."""
        return Track(name=self.name, t=self.t, q=self.q, qdot=self.qdot, phi=self.phi,
                     phidot=self.phidot, tau=self.tau, pos=self.pos, quat=self.quat)


def planar_pose(qpos: np.ndarray) -> np.ndarray:
    """(x, y, theta) from free-joint qpos (..., >= 7): the chassis frame's origin, which is
    G, and its yaw; theta in (-pi, pi] [m, rad]."""
    return np.stack([qpos[..., 0], qpos[..., 1], quat_yaw(qpos[..., 3:7])], axis=-1)


def world_yaw_rate(quat: np.ndarray, local: np.ndarray) -> np.ndarray:
    """z component of the world angular velocity from a free joint's local one:
    the third row of the rotation of ``quat`` (..., 4) times ``local`` (..., 3)."""
    w, x, y, z = (quat[..., i] for i in range(4))
    row = np.stack([2.0 * (x * z - w * y), 2.0 * (y * z + w * x),
                    1.0 - 2.0 * (x * x + y * y)], axis=-1)
    return np.sum(row * local, axis=-1)


def contact_runs(idx: ModelIndex, states: np.ndarray, tau: np.ndarray, *, timestep: float,
                 every: int = 1, contacts: np.ndarray | None = None,
                 max_roller_contacts: np.ndarray | None = None) -> list[ContactRun]:
    """Contact runs from recorded states, one per batch row.

    Args:
      idx: Addresses of the model that recorded the states (:func:`model_index`).
      states: :data:`~mecanum_mj.sim.index.STATE` vectors (B, T, nstate), sample j at
        t = j * every * timestep.
      tau: Wheel torques applied from each sample on (B, T, 4) [N m].
      timestep: Integration step [s].
      every: Steps between samples.
      contacts: Optional floor contacts per wheel (B, T, 4).
      max_roller_contacts: Optional most contacts on one roller (B, T).

    Returns:
      B :class:`ContactRun`: pose of G (theta unwrapped), {I} velocities (linear from the
      free joint, yaw rate from its body-frame angular velocity), wheel and roller angles.
    """
    if states.ndim != 3 or tau.shape != (*states.shape[:2], NUM_WHEELS):
        raise ParameterError("tau", tau.shape, f"must be {(*states.shape[:2], NUM_WHEELS)} "
                             f"for states of shape {states.shape}")
    t = np.arange(states.shape[1]) * every * timestep
    out = []
    for b in range(states.shape[0]):
        qpos, qvel = idx.qpos(states[b]), idx.qvel(states[b])
        q = planar_pose(qpos)
        q[:, 2] = np.unwrap(q[:, 2])
        qdot = np.column_stack([qvel[:, 0], qvel[:, 1],
                                world_yaw_rate(qpos[:, 3:7], qvel[:, 3:6])])
        out.append(ContactRun(
            name=CONTACT, t=t, q=q, qdot=qdot, phi=qpos[:, idx.wheel_qpos],
            phidot=qvel[:, idx.wheel_dof], tau=tau[b], pos=qpos[:, :3], quat=qpos[:, 3:7],
            roller_angle=qpos[:, idx.roller_qpos], timestep=timestep,
            contacts=None if contacts is None else contacts[b],
            max_roller_contacts=None if max_roller_contacts is None else max_roller_contacts[b],
        ))
    return out
