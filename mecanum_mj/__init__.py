"""MuJoCo contact-physics replica of a four-mecanum-wheeled vehicle base, and its comparison
with the reduced Lin & Shih model (:mod:`analytic`).

The layers, each a package or module of one concept, data flowing one way:

- parameters: ``analytic.VehicleParams`` (the vehicle, shared by both models),
  :class:`ContactParams` (contact softness, solver, build options) and the scenarios
  (:mod:`mecanum_mj.scenarios`);
- the MuJoCo model built from them (:mod:`mecanum_mj.model`);
- runs of it (:mod:`mecanum_mj.sim`), recorded as tracks (:mod:`mecanum_mj.records`);
- the comparison with the reduced model and the rigid finite-roller model
  (:mod:`mecanum_mj.comparison`);
- the outputs: run folders (:mod:`mecanum_mj.outputs`), plots, MCAP logs, rendering;
- closed-loop tracking of desired paths by controllers designed on a reduced form, on the
  contact model, the finite-roller model and the reduced forms (:mod:`mecanum_mj.tracking`);
- batch sweeps over all of it (:mod:`mecanum_mj.sweep`) and the command line.

This namespace holds what a user needs to run and compare the models; the vehicle, torque
profiles and errors are :mod:`analytic`'s (``analytic.VehicleParams``,
``analytic.TorqueProfile``, ``analytic.MecanumError``), and the building blocks stay
importable from their packages (the parts of :class:`ContactParams` and the model builder
from :mod:`mecanum_mj.model`, the model names from :mod:`mecanum_mj.comparison`, ...).

Importing the package has no side effects: the headless OpenGL backend is chosen when
rendering is first used (:mod:`mecanum_mj.render.gl`).
"""

from mecanum_mj.comparison import Comparison, compare
from mecanum_mj.model import ContactParams
from mecanum_mj.outputs import load_arrays, write_outputs
from mecanum_mj.records import Track
from mecanum_mj.scenarios import Scenario, coast, csv_scenario, mode_scenario, tour
from mecanum_mj.sim import ContactRun, rollout_contact, simulate_contact
from mecanum_mj.sweep import SweepConfig, SweepResult, load_config, run_sweep
from mecanum_mj.tracking import TrackResult, TrackSpec, run_tracking

__all__ = [
    "Comparison",
    "ContactParams",
    "ContactRun",
    "Scenario",
    "SweepConfig",
    "SweepResult",
    "Track",
    "TrackResult",
    "TrackSpec",
    "coast",
    "compare",
    "csv_scenario",
    "load_arrays",
    "load_config",
    "mode_scenario",
    "rollout_contact",
    "run_sweep",
    "run_tracking",
    "simulate_contact",
    "tour",
    "write_outputs",
]
