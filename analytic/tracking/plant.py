"""What a closed loop drives: the :class:`Plant` protocol.

A plant is one vehicle advanced under held wheel torques (a zero-order hold). The reduced
forms (:class:`analytic.reduced.plant.ReducedPlant`), the rigid finite-roller model
(:class:`analytic.finite_rollers.plant.FiniteRollerPlant`) and the MuJoCo contact model
(:class:`mecanum_mj.tracking.plants.ContactPlant`) implement it, and
:func:`analytic.tracking.loop.run_loop` runs any of them.

Sampling: every :meth:`Plant.advance` first records a sample (the time, the state, and the
torques held from it on); :meth:`Plant.samples` returns those samples followed by the
current state (the torques held last repeated there: no step follows it).
"""

from __future__ import annotations

from typing import Protocol, TypeVar

import numpy as np
import numpy.typing as npt

__all__ = ["Plant", "PlantSamples"]


class PlantSamples(Protocol):
    """What a plant recorded, K samples (a squeezed :class:`analytic.Trajectory` or a
    ``mecanum_mj`` ``Track``)."""

    @property
    def t(self) -> np.ndarray:
        """Sample times, shape (K,) [s]."""

    @property
    def q(self) -> np.ndarray:
        """Pose (x, y, theta) of G in {I}, shape (K, 3), theta continuous."""

    @property
    def qdot(self) -> np.ndarray:
        """Inertial velocity (xdot, ydot, thetadot), shape (K, 3)."""

    @property
    def tau(self) -> np.ndarray:
        """Torques held from each sample on, shape (K, 4) [N m]."""


PlantSamplesT_co = TypeVar("PlantSamplesT_co", bound=PlantSamples, covariant=True)


class Plant(Protocol[PlantSamplesT_co]):
    """A vehicle advanced under held wheel torques, recording a sample at each advance.

    Attributes:
      name: The plant's model name (a reduced form, ``finite_rollers``, ``contact``).
      dt: Physics step [s].
    """

    @property
    def name(self) -> str:
        """The plant's model name."""

    @property
    def dt(self) -> float:
        """Physics step [s]."""

    @property
    def t(self) -> float:
        """Simulated time since :meth:`reset` [s]."""

    @property
    def state(self) -> np.ndarray:
        """(x, y, theta, xdot, ydot, thetadot) of G in {I}, shape (6,), theta continuous:
        what a controller measures."""

    def reset(self, q0: npt.ArrayLike, qdot0: npt.ArrayLike) -> None:
        """Put the vehicle at pose q0 (3,) with inertial velocity qdot0 (3,) at t = 0 and
        forget the samples."""

    def advance(self, tau: npt.ArrayLike, steps: int) -> None:
        """Record a sample, then hold torques ``tau`` (4,) [N m] for ``steps`` physics steps.

        Raises:
          ParameterError: bad torques, or more than :data:`analytic.core.bounds.MAX_STEPS`
            steps since :meth:`reset`, refused before the first of them.
          SimulationError: the plant failed (non-finite, diverged, a MuJoCo warning).
        """

    def samples(self) -> PlantSamplesT_co:
        """The samples of every :meth:`advance` since :meth:`reset`, then the current
        state."""
