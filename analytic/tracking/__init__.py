"""Path tracking designed on a reduced form: desired paths, inverse dynamics, the
controllers of :mod:`analytic.tracking.control` and the closed loop around a plant."""

from analytic.tracking.inverse_dynamics import inverse_dynamics
from analytic.tracking.loop import (
    ClosedLoopResult,
    TrackingMetrics,
    run_closed_loop,
    tracking_metrics,
)
from analytic.tracking.paths import (
    CirclePath,
    DesiredPath,
    FigureEightPath,
    PathSample,
    SplinePath,
    WaypointPath,
    read_path_csv,
    tour_path,
)

__all__ = [
    "CirclePath",
    "ClosedLoopResult",
    "DesiredPath",
    "FigureEightPath",
    "PathSample",
    "SplinePath",
    "TrackingMetrics",
    "WaypointPath",
    "inverse_dynamics",
    "read_path_csv",
    "run_closed_loop",
    "tour_path",
    "tracking_metrics",
]
