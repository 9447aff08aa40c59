"""``mecanum-mj fit`` around :mod:`analytic.fit`: the logs it reads, the vehicle files it
writes and every command reads, held-out errors, and its report."""

from mecanum_mj.fit.readers import (
    BagTopics,
    read_bag_log,
    read_csv_log,
    read_logs,
    read_run_folder,
)
from mecanum_mj.fit.run import FitOutcome, fit_logs
from mecanum_mj.fit.validation import holdout_errors
from mecanum_mj.fit.vehicle_file import read_vehicle, vehicle_toml, write_vehicle

__all__ = ["BagTopics", "FitOutcome", "fit_logs", "holdout_errors", "read_bag_log",
           "read_csv_log", "read_logs", "read_run_folder", "read_vehicle", "vehicle_toml",
           "write_vehicle"]
