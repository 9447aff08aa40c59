"""The run in other tools' formats, options of the comparison commands and ``track``:
``--ros2-bag DIR`` (a ROS 2 bag, :mod:`mecanum_mj.log.ros2`) and ``--rrd FILE`` (a Rerun
recording, :mod:`mecanum_mj.log.rrd`), checked before any run starts and written after each
run."""

from __future__ import annotations

import argparse
import importlib.util
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from analytic.core.errors import ParameterError
from analytic.core.params import VehicleParams
from mecanum_mj.comparison import Comparison
from mecanum_mj.files import made_folder, missing_folders
from mecanum_mj.log.ros2 import check_bag_folder, write_ros2_bag
from mecanum_mj.model import names
from mecanum_mj.model.params import ContactParams
from mecanum_mj.model.spec import compiled_model
from mecanum_mj.outputs import mcap_errors, vehicle_meshes
from mecanum_mj.records import Track


def add_export_options(group: Any) -> None:
    """Add ``--ros2-bag`` and ``--rrd`` to an argument group of the output options."""
    group.add_argument("--ros2-bag", default=None, metavar="DIR",
                       help="also write the run as a ROS 2 bag (MCAP storage) in DIR, a new "
                       "or empty folder (several scenarios: one bag each in DIR/<scenario>)")
    group.add_argument("--rrd", default=None, metavar="FILE",
                       help="also write the run as a Rerun recording FILE (.rrd; several "
                       "scenarios: one recording, each scenario's entities under its name); "
                       "needs rerun-sdk "
                       "(pip install 'mecanum-mj[rerun]')")


def _check_parent(path: Path, name: str) -> None:
    """Refuse a path whose nearest existing parent is not a writable folder."""
    missing = missing_folders(path)
    existing = (missing[-1] if missing else path).parent
    if not existing.is_dir():
        raise ParameterError(name, str(path), f"cannot be made: {existing} is not a folder")
    probe = existing / f".write-test-{path.name[:40]}"
    try:
        probe.mkdir()
        probe.rmdir()
    except OSError as exc:
        raise ParameterError(name, str(path), f"cannot be written ({exc.strerror or exc})"
                             ) from None


def check_exports(args: argparse.Namespace) -> None:
    """Refuse, before any run starts, a ``--ros2-bag`` folder that exists and is not
    empty or cannot be made, an ``--rrd`` file that is not ``.rrd``, is a folder or cannot
    be written, and ``--rrd`` without rerun-sdk (each naming the option)."""
    bag = getattr(args, "ros2_bag", None)
    if bag is not None:
        _check_parent(check_bag_folder(bag, "--ros2-bag"), "--ros2-bag")
    rrd = getattr(args, "rrd", None)
    if rrd is not None:
        path = Path(rrd)
        if path.suffix != ".rrd":
            raise ParameterError("--rrd", rrd, "must end in '.rrd'")
        if path.is_dir():
            raise ParameterError("--rrd", rrd, "must be a file, not a folder")
        _check_parent(path, "--rrd")
        if importlib.util.find_spec("rerun") is None:
            raise ParameterError("--rrd", rrd, "needs rerun-sdk: pip install "
                                 "'mecanum-mj[rerun]'")


def write_exports(args: argparse.Namespace, *, name: str, tracks: Sequence[Track],
                  params: VehicleParams, contact: ContactParams,
                  errors: Mapping[str, tuple[Any, str]], several: bool,
                  runs: list[Any]) -> None:
    """Write one run's ROS 2 bag (``DIR``, or ``DIR/<name>`` when ``several``) and add its
    Rerun run to ``runs`` (all written by :func:`finish_exports`).

    Args:
      args: The parsed options (``--ros2-bag``, ``--rrd``, ``--log-rate``).
      name: The run's name (the scenario, or a tracking run's design form).
      tracks: One track per model, the reference first.
      params: The vehicle.
      contact: The contact model's settings (its meshes and camera).
      errors: Further error signals of the recording, as for the MCAP file.
      several: One of several runs of the command.
      runs: The Rerun runs so far.
    """
    if getattr(args, "ros2_bag", None) is not None:
        folder = Path(args.ros2_bag)
        write_ros2_bag(folder / name if several else folder, tracks, params=params,
                       rate_hz=args.log_rate)
    if getattr(args, "rrd", None) is not None:
        from mecanum_mj.log.rrd import RrdRun

        runs.append(RrdRun(name, list(tracks), params, meshes=vehicle_meshes(params, contact),
                           errors=errors, camera=track_camera(params, contact)))


def write_comparison_exports(args: argparse.Namespace, result: Comparison, *,
                             several: bool, runs: list[Any]) -> None:
    """:func:`write_exports` of a comparison: every model, the contact model first, with
    the errors against ``finite_rollers``."""
    write_exports(args, name=result.scenario.name, tracks=list(result.tracks.values()),
                  params=result.params, contact=result.contact,
                  errors=mcap_errors(result.errors, list(result.tracks)), several=several,
                  runs=runs)


def finish_exports(args: argparse.Namespace, runs: list[Any]) -> None:
    """Write the Rerun runs of every scenario to ``--rrd``, one recording (its missing
    folders made)."""
    if getattr(args, "rrd", None) is not None and runs:
        from mecanum_mj.log.rrd import write_rrd

        # Missing folders are made, as --ros2-bag's, and removed again if the write fails.
        with made_folder(Path(args.rrd).parent, "--rrd"):
            write_rrd(args.rrd, runs, rate_hz=args.log_rate)


def track_camera(params: VehicleParams, contact: ContactParams) -> Any:
    """The MJCF's ``track`` camera (mode ``trackcom``) as a
    :class:`~mecanum_mj.log.rrd.FollowCamera`: its offset from the chassis and its optical
    frame (MuJoCo's camera frame turned half a turn about x) at the home pose."""
    from mecanum_mj.log.rrd import FollowCamera

    model = compiled_model(params, contact)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key(names.HOME_KEY).id)
    mujoco.mj_forward(model, data)
    cam = model.camera(names.TRACK_CAMERA).id
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, data.cam_xmat[cam])
    optical = np.zeros(4)
    mujoco.mju_mulQuat(optical, quat, np.array([0.0, 1.0, 0.0, 0.0]))
    offset = data.cam_xpos[cam] - data.xpos[model.body(names.CHASSIS).id]
    return FollowCamera(offset=offset.tolist(), orientation=optical.tolist(),
                        fovy=math.radians(float(model.cam_fovy[cam])))


__all__ = ["add_export_options", "check_exports", "finish_exports", "track_camera",
           "write_comparison_exports", "write_exports"]
