"""Batch parameter sweeps over the models: where can the reduced model be trusted?"""

from mecanum_mj.sweep.config import SweepConfig, load_config
from mecanum_mj.sweep.run import SweepResult, run_sweep

__all__ = ["SweepConfig", "SweepResult", "load_config", "run_sweep"]
