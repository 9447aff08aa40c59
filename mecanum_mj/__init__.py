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
  contact model and the reduced forms (:mod:`mecanum_mj.tracking`);
- batch sweeps over all of it (:mod:`mecanum_mj.sweep`) and the command line.

Importing the package has no side effects: the headless OpenGL backend is chosen when
rendering is first used (:mod:`mecanum_mj.render.gl`).
"""

from analytic import FORMS, ModelForm, TorqueProfile, VehicleParams
from analytic.core.errors import MecanumError, ParameterError, SimulationError
from mecanum_mj.comparison import (
    DEFAULT_FORMS,
    FINITE_ROLLERS,
    MODEL_NAMES,
    Comparison,
    FormMetrics,
    compare,
)
from mecanum_mj.model import build_model, build_spec
from mecanum_mj.model.params import (
    BuildParams,
    Collision,
    Cone,
    ContactParams,
    ContactPreset,
    ContactSoftness,
    Integrator,
    Jacobian,
    RollerPhase,
    SolrefForm,
    Solver,
    SolverParams,
)
from mecanum_mj.outputs import load_arrays, write_outputs
from mecanum_mj.records import Track, pose_errors, resample
from mecanum_mj.scenarios import (
    Scenario,
    coast,
    csv_scenario,
    mode_scenario,
    read_torque_csv,
    tour,
    write_torque_csv,
)
from mecanum_mj.sim import CONTACT, ContactRun, rollout_contact, simulate_contact
from mecanum_mj.sweep import SweepConfig, SweepResult, load_config, run_sweep
from mecanum_mj.tracking import TrackResult, TrackSpec, run_tracking

__all__ = [
    "CONTACT",
    "DEFAULT_FORMS",
    "FINITE_ROLLERS",
    "FORMS",
    "MODEL_NAMES",
    "BuildParams",
    "Collision",
    "Comparison",
    "Cone",
    "ContactParams",
    "ContactPreset",
    "ContactRun",
    "ContactSoftness",
    "FormMetrics",
    "Integrator",
    "Jacobian",
    "MecanumError",
    "ModelForm",
    "ParameterError",
    "RollerPhase",
    "Scenario",
    "SimulationError",
    "SolrefForm",
    "Solver",
    "SolverParams",
    "SweepConfig",
    "SweepResult",
    "TorqueProfile",
    "Track",
    "TrackResult",
    "TrackSpec",
    "VehicleParams",
    "build_model",
    "build_spec",
    "coast",
    "compare",
    "csv_scenario",
    "load_arrays",
    "load_config",
    "mode_scenario",
    "pose_errors",
    "read_torque_csv",
    "resample",
    "rollout_contact",
    "run_sweep",
    "run_tracking",
    "simulate_contact",
    "tour",
    "write_outputs",
    "write_torque_csv",
]
