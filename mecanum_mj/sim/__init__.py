"""Runs of the MuJoCo contact model: one stepped run with diagnostics
(:func:`simulate_contact`), or many with ``mujoco.rollout`` (:func:`rollout_contact`,
:func:`run_contact_batch`); both become :class:`ContactRun` the same way."""

from mecanum_mj.sim.checks import MAX_SPEED, MAX_TILT, mujoco_warnings
from mecanum_mj.sim.index import ModelIndex, model_index
from mecanum_mj.sim.record import CONTACT, ContactRun, contact_runs
from mecanum_mj.sim.rollout import (
    ContactResult,
    RunStatus,
    rollout_contact,
    run_contact_batch,
    structure_key,
)
from mecanum_mj.sim.run import Observer, RunSoFar, TorqueInput, record_times, simulate_contact
from mecanum_mj.sim.start import initial_data, initial_state

__all__ = [
    "CONTACT",
    "MAX_SPEED",
    "MAX_TILT",
    "ContactResult",
    "ContactRun",
    "ModelIndex",
    "Observer",
    "RunSoFar",
    "RunStatus",
    "TorqueInput",
    "contact_runs",
    "initial_data",
    "initial_state",
    "model_index",
    "mujoco_warnings",
    "record_times",
    "rollout_contact",
    "run_contact_batch",
    "simulate_contact",
    "structure_key",
]
