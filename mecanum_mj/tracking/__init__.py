"""Closed-loop tracking of a desired path: controllers designed on a reduced form
(:mod:`analytic.tracking.control`) driving the contact model and the reduced forms.

- :mod:`~mecanum_mj.tracking.paths`: the desired paths by name (tour, circle, figure_eight) or
  a CSV file.
- :mod:`~mecanum_mj.tracking.plants`: the plants by name, all of the one protocol
  :class:`analytic.tracking.plant.Plant`: the contact model, finite rollers, the reduced forms.
- :mod:`~mecanum_mj.tracking.runner`: a run of the one loop
  (:func:`analytic.tracking.loop.run_loop`) over several plants, metrics.
- :mod:`~mecanum_mj.tracking.outputs`: a run's MCAP, plots, summary and video.
"""

from mecanum_mj.tracking.paths import PATH_NAMES, PathName, desired_path, path_label
from mecanum_mj.tracking.plants import (
    DEFAULT_PLANTS,
    PLANT_NAMES,
    ContactPlant,
    Plant,
    make_plant,
)
from mecanum_mj.tracking.runner import (
    DEFAULT_PARAMS,
    DESIRED,
    PlantRun,
    TrackResult,
    TrackSpec,
    contact_for,
    desired_track,
    run_plant,
    run_tracking,
)

__all__ = [
    "DEFAULT_PARAMS",
    "DEFAULT_PLANTS",
    "DESIRED",
    "PATH_NAMES",
    "PLANT_NAMES",
    "ContactPlant",
    "PathName",
    "Plant",
    "PlantRun",
    "TrackResult",
    "TrackSpec",
    "contact_for",
    "desired_path",
    "desired_track",
    "make_plant",
    "path_label",
    "run_plant",
    "run_tracking",
]
