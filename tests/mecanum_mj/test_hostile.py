"""Hostile input to every command and to the Python API, one table each: a clear one-line
error with the exit status of the policy (:mod:`mecanum_mj.lifecycle`), or a
:class:`~analytic.core.errors.ParameterError`, never a traceback, a hang or a stray file.

Every case fails before any simulation (or after one short step), so the tables are cheap.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from analytic.core.errors import ParameterError
from analytic.core.params import VehicleParams
from mecanum_mj.cli import main
from mecanum_mj.lifecycle import ExitStatus
from mecanum_mj.log.ros2 import write_ros2_bag
from mecanum_mj.records import Track

BAD = ExitStatus.BAD_INPUT
SHORT = ["--duration", "0.1", "--timestep", "0.002"]

CSV_HEADER = "t,tau1,tau2,tau3,tau4\n"

FILES: dict[str, bytes | str | None] = {
    "latin1.csv": (CSV_HEADER + "0,0,0,0,0\n1,0.1,0.1,0.1,0.1 # caf\xe9\n").encode("latin-1"),
    "binary.csv": bytes(range(256)) * 4,
    "nul.csv": CSV_HEADER + "0,0,0,0,0\x00\n",
    "empty.csv": "",
    "header.csv": CSV_HEADER,
    "nan.csv": CSV_HEADER + "0,nan,0,0,0\n",
    "inf.csv": CSV_HEADER + "0,0,inf,0,0\n",
    "huge.csv": CSV_HEADER + "0,1e9,0,0,0\n",
    "back.csv": CSV_HEADER + "0,0,0,0,0\n1,0,0,0,0\n0.5,0,0,0,0\n",
    "cols.csv": "t,tau1,tau2\n0,0,0\n",
    "words.csv": CSV_HEADER + "zero,0,0,0,0\n",
    "short.csv": CSV_HEADER + "0,0,0\n",
    "negdur.csv": CSV_HEADER + "-1,0,0,0,0\n",
    "late.csv": CSV_HEADER + "0,0,0,0,0\n3000,0,0,0,0\n",
    "bom.csv": "\ufeff" + CSV_HEADER + "0,0.1,0.1,0.1,0.1\n0.1,0.1,0.1,0.1,0.1\n",
    "binary.toml": b"\x00\x01\x02\xff\xfe" * 50,
    "latin1.toml": '[sweep]\nname = "caf\xe9"\n'.encode("latin-1"),
    "bad.toml": "[sweep\nname=",
    "empty.toml": "",
    "nogrid.toml": '[sweep]\nname = "x"\n',
    "num.toml": "[grid]\nvehicle.m_roller = { start = 0.005, stop = 0.02, num = 10000000 }\n",
    "num0.toml": "[grid]\nvehicle.m_roller = { start = 0.005, stop = 0.02, num = 0 }\n",
    "numf.toml": "[grid]\nvehicle.m_roller = { start = 0.005, stop = 0.02, num = 1.5 }\n",
    "numb.toml": "[grid]\nvehicle.m_roller = { start = 0.005, stop = 0.02, num = true }\n",
    "both.toml": "[grid]\nvehicle.m_roller = { start = 0.005, stop = 0.02, num = 2, step = 1 }\n",
    "step.toml": "[grid]\nvehicle.m_roller = { start = 0.005, stop = 0.02, step = 1e-12 }\n",
    "stepneg.toml": "[grid]\nvehicle.m_roller = { start = 0.005, stop = 0.02, step = -1 }\n",
    "logneg.toml": "[grid]\nvehicle.m_roller = { start = -1, stop = 0.02, num = 3, log = true }\n",
    "rangekey.toml": "[grid]\nvehicle.m_roller = { start = 0.005, stop = 0.02, n = 3 }\n",
    "timestep.toml": "[grid]\ncontact.timestep = [1e-7]\n",
    "steps.toml": "[base]\nscenario.duration = 200\n[grid]\ncontact.timestep = [1e-5]\n",
    "sample.toml": '[sample]\nn = 1000000000\nranges = { "vehicle.m_roller" = [0.005, 0.02] }\n',
    "samplekind.toml": '[sample]\nn = 4\nranges = { "scenario.mode" = [0, 1] }\n',
    "topkey.toml": "[nonsense]\nx = 1\n[grid]\nvehicle.n_rollers = [8]\n",
    "param.toml": "[grid]\nvehicle.wheels = [3]\n",
    "type.toml": '[grid]\nvehicle.n_rollers = ["many"]\n',
    "forms.toml": '[sweep]\nforms = ["bogus"]\n[grid]\nvehicle.n_rollers = [8]\n',
    "metrics.toml": '[sweep]\nmetrics = ["nothing.*"]\n[grid]\nvehicle.n_rollers = [8]\n',
    "batch.toml": '[sweep]\nbatch = 0\n[grid]\nvehicle.n_rollers = [8]\n',
    "plot.toml": ('[grid]\nvehicle.n_rollers = [8, 10]\n[[plot]]\nmetric = "corrected.headline"\n'
                  'x = "vehicle.n_rollers"\nfile = "../escape.png"\n'),
    "csvpath.toml": '[base]\nscenario.kind = "csv"\nscenario.path = "fifo.csv"\n'
                    "[grid]\nvehicle.n_rollers = [8]\n",
    "nopath.toml": '[base]\nscenario.kind = "csv"\nscenario.path = "missing.csv"\n'
                   "[grid]\nvehicle.n_rollers = [8]\n",
    "negdur.toml": "[base]\nscenario.duration = -1\n[grid]\nvehicle.n_rollers = [8]\n",
    "durbound.toml": "[base]\nscenario.duration = 1e9\n[grid]\nvehicle.n_rollers = [8]\n",
    "ok.toml": "[base]\nscenario.duration = 0.1\ncontact.timestep = 0.002\n"
               "[grid]\nvehicle.n_rollers = [8]\n",
    "longpath.csv": "t,x,y,theta\n0,0,0,0\n1e6,1,0,0\n",
    "tinystep.csv": "t,x,y,theta\n0,0,0,0\n1e-300,1,0,0\n",
    "pathnan.csv": "t,x,y,theta\n0,0,0,0\n1,nan,0,0\n",
    "pathhead.csv": "t,x,y\n0,0,0\n1,0,0\n",
    "trackdur.toml": '[base]\nscenario.kind = "track"\nscenario.path = "circle"\n'
                     "scenario.duration = 1e9\n[grid]\ncontrol.torque_limit = [1.0]\n",
    "trackrate.toml": '[base]\nscenario.kind = "track"\nscenario.path = "circle"\n'
                      "[grid]\ncontrol.control_rate = [1e9]\n",
    "vehmissing.toml": '[sweep]\nvehicle = "nowhere.toml"\n[grid]\nvehicle.n_rollers = [8]\n',
    "vehbad.toml": '[sweep]\nvehicle = "bad.toml"\n[grid]\nvehicle.n_rollers = [8]\n',
    "vehnum.toml": "[sweep]\nvehicle = 3\n[grid]\nvehicle.n_rollers = [8]\n",
    "vehfolder.toml": '[sweep]\nvehicle = "emptyrun"\n[grid]\nvehicle.n_rollers = [8]\n',
    "vehf.toml": '[sweep]\nvehicle = "frictions.toml"\n[grid]\nvehicle.n_rollers = [8]\n',
    "frictions.toml": "[vehicle]\nf = [0.1, 0.2, 0.1, 0.1]\n",
    "vehmass.toml": '[sweep]\nvehicle = "negmass.toml"\n[grid]\nvehicle.n_rollers = [8]\n',
    "negmass.toml": "[vehicle]\nm_b = -1.0\n",
    "text.npz": "not a zip",
    "a_file": "a file, not a folder",
}


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> Path:
    """The hostile files of :data:`FILES`, a FIFO, a folder and a run folder without a run."""
    root = tmp_path_factory.mktemp("hostile")
    for name, content in FILES.items():
        if isinstance(content, bytes):
            (root / name).write_bytes(content)
        elif content is not None:
            (root / name).write_text(content, encoding="utf-8")
    os.mkfifo(root / "fifo.csv")
    os.mkfifo(root / "fifo.toml")
    (root / "folder.csv").mkdir()
    (root / "emptyrun").mkdir()
    (root / "loop.csv").symlink_to(root / "loop.csv")
    np.savez(root / "nometa.npz", x=np.zeros(3))
    np.savez(root / "badmeta.npz", meta=np.frombuffer(b"[not json", np.uint8))
    np.savez(root / "listmeta.npz", meta=np.frombuffer(b"[1, 2]", np.uint8))
    _write_bags(root)
    return root


def _write_bags(root: Path) -> None:
    """ROS 2 bags of a planar track named ``contact`` (the default topics): ``bag`` of
    0.3 s, ``shortbag`` of 5 messages (too few samples), and ``junk.mcap``, not MCAP."""
    for name, duration in (("bag", 0.3), ("shortbag", 0.04)):
        t = np.linspace(0.0, duration, round(duration * 100) + 1)
        q = np.column_stack([0.1 * t**2, np.zeros_like(t), np.zeros_like(t)])
        track = Track(name="contact", t=t, q=q, qdot=np.gradient(q, t, axis=0),
                      phi=np.zeros((t.size, 4)), phidot=np.zeros((t.size, 4)),
                      tau=np.full((t.size, 4), 0.1))
        write_ros2_bag(root / name, [track], params=VehicleParams(), rate_hz=100.0)
    (root / "junk.mcap").write_bytes(b"\x89MCAP0\r\n" + b"\x00" * 64)


# (argv with {dir} for the files folder, exit status, fragment of the one error line)
CLI_CASES: list[tuple[list[str], int, str]] = [
    # Usage errors of every command.
    ([], BAD, "required"),
    (["tour", "--duration", "5"], BAD, "unrecognized arguments: --duration"),
    (["tour", "--torque", "0"], BAD, "--torque"),
    (["tour", "--torque", "inf"], BAD, "--torque"),
    (["tour", "--torque", "abc"], BAD, "--torque"),
    (["tour", "--friction", "nan"], BAD, "friction"),
    (["tour", "--friction", "-1"], BAD, "friction"),
    (["tour", "--friction", "x"], BAD, "--friction"),
    (["tour", "--log-rate", "1e9"], BAD, "--log-rate"),
    (["tour", "--timestep", "1e-9"], BAD, "timestep"),
    (["tour", "--timestep", "0.5"], BAD, "timestep"),
    (["tour", "--timestep", "-0.001"], BAD, "--timestep"),
    (["tour", "--rollers", "2"], BAD, "n_rollers"),
    (["tour", "--rollers", "1e3"], BAD, "--rollers"),
    (["tour", "--rollers", "100000"], BAD, "m_roller"),
    (["tour", "--roller-layout", "star"], BAD, "invalid choice"),
    (["tour", "--seed", "abc"], BAD, "--seed"),
    (["tour", "--forms", "bogus"], BAD, "invalid choice"),
    (["tour", "--out", "{dir}/a_file"], BAD, "--out"),
    (["tour", "--out", "{dir}/a_file/sub"], BAD, "--out"),
    (["tour", "--out", "/proc/mecanum-mj-out"], BAD, "--out"),
    (["tour", "--out", "/dev/null"], BAD, "--out"),
    (["modes", "--duration", "1e-6"], BAD, "at least one recording interval"),
    (["modes", "--duration", "1e9"], BAD, "duration"),
    (["modes", "--mode", "north", "--duration", "200", "--timestep", "1e-5"], BAD, "bound"),
    (["modes", "--duration", "nan"], BAD, "--duration"),
    (["modes", "--duration", "-inf"], BAD, "--duration"),
    (["modes", "--duration", ""], BAD, "--duration"),
    (["modes", "--reduced-only", "--duration", "1e-6"], BAD, "--duration"),
    (["modes", "--reduced-only", "--duration", "1e7"], BAD, "t_end"),
    (["modes", "--mode", "north", "--log-rate", "1e9", "--out", "{dir}/never"], BAD,
     "--log-rate"),
    (["modes", "--mode", "north", "--timestep", "1e-9"], BAD, "timestep"),
    (["modes", "--mode"], BAD, "--mode"),
    (["modes", "--torque", "1e9"], BAD, "torque"),
    (["modes", "--reduced-only", "--seed", "3"], BAD, "--reduced-only"),
    (["modes", "--reduced-only", "--torque", "1e6"], BAD, "torque"),
    (["modes", "--reduced-only", "--rollers", "2"], BAD, "n_rollers"),
    (["coast", "--speed", "nan"], BAD, "speed"),
    (["coast", "--spin", "inf"], BAD, "spin"),
    (["coast", "--speed", "abc"], BAD, "--speed"),
    (["coast", "--duration", "1e-6"], BAD, "at least one recording interval"),
    (["coast", "--speed", "1e6", *SHORT], BAD, "speed"),
    (["coast", *SHORT, "--log-rate", "1e12"], BAD, "--log-rate"),
    (["coast", *SHORT, "--video", "--log-rate", "0"], BAD, "--log-rate"),
    (["coast", *SHORT, "--out", "/sys/mecanum-mj-out"], BAD, "--out"),
    (["coast", *SHORT, "--out", "{dir}/" + "o" * 300], BAD, "--out"),
    (["coast", *SHORT, "--live", "--live-host", "999.1.1.1", "--out", "{dir}/never"], BAD,
     "--live-host"),
    (["coast", *SHORT, "--live", "--live-port", "70000", "--out", "{dir}/never"], BAD,
     "port"),
    # CSV profiles.
    (["csv"], BAD, "file"),
    (["csv", "{dir}/missing.csv"], BAD, "missing.csv"),
    (["csv", "{dir}/latin1.csv"], BAD, "is not UTF-8 text"),
    (["csv", "{dir}/binary.csv"], BAD, "binary.csv"),
    (["csv", "{dir}/nul.csv"], BAD, "NUL"),
    (["csv", "{dir}/empty.csv"], BAD, "is empty"),
    (["csv", "{dir}/header.csv"], BAD, "no samples"),
    (["csv", "{dir}/nan.csv"], BAD, "nan.csv:2 column 2 (tau1)"),
    (["csv", "{dir}/inf.csv"], BAD, "inf.csv:2 column 3 (tau2)"),
    (["csv", "{dir}/huge.csv"], BAD, "huge.csv:2 column 2 (tau1)"),
    (["csv", "{dir}/back.csv"], BAD, "back.csv:4 column 1 (t)"),
    (["csv", "{dir}/cols.csv"], BAD, "missing column"),
    (["csv", "{dir}/words.csv"], BAD, "words.csv:2 column 1 (t)"),
    (["csv", "{dir}/short.csv"], BAD, "short.csv:2 column 4 (tau3)"),
    (["csv", "{dir}/negdur.csv"], BAD, "duration"),
    (["csv", "{dir}/fifo.csv"], BAD, "is a FIFO"),
    (["csv", "{dir}/folder.csv"], BAD, "folder.csv"),
    (["csv", "/dev/zero"], BAD, "not a regular file"),
    (["csv", "{dir}/loop.csv"], BAD, "cannot be read"),
    (["csv", "{dir}/bom.csv", "--duration", "1e-6"], BAD, "at least one recording interval"),
    (["csv", "{dir}/bom.csv", "--duration", "1e9"], BAD, "duration"),
    (["csv", "{dir}/late.csv"], BAD, "late.csv' is invalid: asks for 1.2e+07 steps"),
    (["csv", "{dir}/late.csv", "--timestep", "1e-4"], BAD, "--timestep"),
    # Render.
    (["render"], BAD, "run"),
    (["render", "{dir}/nowhere"], BAD, "cannot be read"),
    (["render", "{dir}/emptyrun"], BAD, "run.npz"),
    (["render", "{dir}/text.npz"], BAD, "text.npz"),
    (["render", "{dir}/nometa.npz"], BAD, "nometa.npz"),
    (["render", "{dir}/badmeta.npz"], BAD, "badmeta.npz"),
    (["render", "{dir}/listmeta.npz"], BAD, "listmeta.npz"),
    (["render", "{dir}/fifo.csv"], BAD, "is a FIFO"),
    (["render", "/dev/null"], BAD, "not a regular file"),
    (["render", "{dir}/folder.csv"], BAD, "run.npz"),
    (["render", "{dir}/x", "--width", "0"], BAD, "--width"),
    (["render", "{dir}/x", "--width", "abc"], BAD, "--width"),
    (["render", "{dir}/x", "--fps", "-1"], BAD, "--fps"),
    (["render", "{dir}/x", "--height", "1.5"], BAD, "--height"),
    (["render", "{dir}/x", "--video", "/proc/mecanum-mj.mp4"], BAD, "--video"),
    (["render", "{dir}/x", "--gif", "/proc/mecanum-mj.gif"], BAD, "--gif"),
    (["render", "{dir}/x", "--video", "{dir}/a_file/v.mp4"], BAD, "--video"),
    (["render", "{dir}/x", "--video", "{dir}/" + "v" * 300 + ".mp4"], BAD, "--video"),
    (["render", "{dir}/x", "--gif", "{dir}/movie.mp4"], BAD, "--gif"),
    # Sweeps.
    (["sweep"], BAD, "required"),
    (["sweep", "{dir}/ok.toml"], BAD, "--out"),
    (["sweep", "{dir}/missing.toml", "--out", "{dir}/s"], BAD, "no such sweep file"),
    (["sweep", "{dir}/binary.toml", "--out", "{dir}/s"], BAD, "is not UTF-8 text"),
    (["sweep", "{dir}/latin1.toml", "--out", "{dir}/s"], BAD, "latin1.toml"),
    (["sweep", "{dir}/bad.toml", "--out", "{dir}/s"], BAD, "is not valid TOML"),
    (["sweep", "{dir}/empty.toml", "--out", "{dir}/s"], BAD, "grid"),
    (["sweep", "{dir}/nogrid.toml", "--out", "{dir}/s"], BAD, "grid"),
    (["sweep", "{dir}/fifo.toml", "--out", "{dir}/s"], BAD, "is a FIFO"),
    (["sweep", "{dir}/vehmissing.toml", "--out", "{dir}/s"], BAD, "sweep.vehicle"),
    (["sweep", "{dir}/vehbad.toml", "--out", "{dir}/s"], BAD, "is not TOML"),
    (["sweep", "{dir}/vehnum.toml", "--out", "{dir}/s"], BAD, "must be the path of a vehicle"),
    (["sweep", "{dir}/vehfolder.toml", "--out", "{dir}/s"], BAD, "a folder"),
    (["sweep", "{dir}/vehf.toml", "--out", "{dir}/s"], BAD, "one Coulomb friction"),
    (["sweep", "{dir}/vehmass.toml", "--out", "{dir}/s"], BAD, "m_b"),
    (["sweep", "{dir}/folder.csv", "--out", "{dir}/s"], BAD, "folder.csv"),
    (["sweep", "{dir}/num.toml", "--out", "{dir}/s"], BAD, "bound"),
    (["sweep", "{dir}/num0.toml", "--out", "{dir}/s"], BAD, ".num"),
    (["sweep", "{dir}/numf.toml", "--out", "{dir}/s"], BAD, ".num"),
    (["sweep", "{dir}/numb.toml", "--out", "{dir}/s"], BAD, ".num"),
    (["sweep", "{dir}/both.toml", "--out", "{dir}/s"], BAD, "exactly one of num or step"),
    (["sweep", "{dir}/step.toml", "--out", "{dir}/s"], BAD, "bound"),
    (["sweep", "{dir}/stepneg.toml", "--out", "{dir}/s"], BAD, "step > 0"),
    (["sweep", "{dir}/logneg.toml", "--out", "{dir}/s"], BAD, "log range"),
    (["sweep", "{dir}/rangekey.toml", "--out", "{dir}/s"], BAD, "unknown key"),
    (["sweep", "{dir}/timestep.toml", "--out", "{dir}/s"], BAD, "timestep"),
    (["sweep", "{dir}/steps.toml", "--out", "{dir}/s"], BAD, "bound"),
    (["sweep", "{dir}/sample.toml", "--out", "{dir}/s"], BAD, "sample.n"),
    (["sweep", "{dir}/samplekind.toml", "--out", "{dir}/s"], BAD, "numeric"),
    (["sweep", "{dir}/topkey.toml", "--out", "{dir}/s"], BAD, "nonsense"),
    (["sweep", "{dir}/param.toml", "--out", "{dir}/s"], BAD, "vehicle.wheels"),
    (["sweep", "{dir}/type.toml", "--out", "{dir}/s"], BAD, "vehicle.n_rollers"),
    (["sweep", "{dir}/forms.toml", "--out", "{dir}/s"], BAD, "sweep.forms"),
    (["sweep", "{dir}/metrics.toml", "--out", "{dir}/s"], BAD, "sweep.metrics"),
    (["sweep", "{dir}/batch.toml", "--out", "{dir}/s"], BAD, "sweep.batch"),
    (["sweep", "{dir}/plot.toml", "--out", "{dir}/s"], BAD, "plot.file"),
    (["sweep", "{dir}/csvpath.toml", "--out", "{dir}/s"], BAD, "is a FIFO"),
    (["sweep", "{dir}/nopath.toml", "--out", "{dir}/s"], BAD, "missing.csv"),
    (["sweep", "{dir}/negdur.toml", "--out", "{dir}/s"], BAD, "duration"),
    (["sweep", "{dir}/durbound.toml", "--out", "{dir}/s"], BAD, "duration"),
    (["sweep", "{dir}/trackdur.toml", "--out", "{dir}/s"], BAD,
     "scenario.duration=1000000000.0 is invalid: asks for 4e+12 steps"),
    (["sweep", "{dir}/trackrate.toml", "--out", "{dir}/s"], BAD, "control.control_rate"),
    (["sweep", "{dir}/ok.toml", "--out", "{dir}/a_file"], BAD, "--out"),
    (["sweep", "{dir}/ok.toml", "--out", "/proc/mecanum-mj-sweep"], BAD, "--out"),
    (["sweep", "{dir}/ok.toml", "--out", "/sys/mecanum-mj-sweep"], BAD, "--out"),
    (["sweep", "{dir}/ok.toml", "--out", "/dev/null"], BAD, "--out"),
    (["sweep", "{dir}/ok.toml", "--out", "{dir}/s", "--workers", "0"], BAD, "workers"),
    (["sweep", "{dir}/ok.toml", "--out", "{dir}/s", "--workers", "x"], BAD, "--workers"),
    (["sweep", "{dir}/ok.toml", "--out", "{dir}/s", "--scheduler", "notanaddress"], BAD,
     "--scheduler"),
    (["sweep", "{dir}/ok.toml", "--out", "{dir}/s", "--scheduler", "tcp://"], BAD,
     "--scheduler"),
    (["sweep", "{dir}/ok.toml", "--out", "{dir}/s", "--scheduler", "foo://x:1"], BAD,
     "--scheduler"),
    (["sweep", "{dir}/ok.toml", "--out", "{dir}/s", "--scheduler", "tcp://h:1", "--dask"],
     BAD, "not allowed with"),
    # Tracking: the bounds of analytic.core.bounds on the run's length, its control rate (both
    # ends), its path, and the path CSV's rules.
    (["track"], BAD, "path"),
    (["track", "nowhere"], BAD, "path='nowhere'"),
    (["track", "circle", "--duration", "1e9"], BAD, "--duration=1000000000.0 is invalid: "
     "asks for 4e+12 steps"),
    (["track", "circle", "--duration", "0"], BAD, "--duration"),
    (["track", "circle", "--duration", "nan"], BAD, "--duration"),
    (["track", "circle", "--plants", "lin_shih", "--duration", "0.5", "--control-rate",
      "1e-3"], BAD, "--control-rate=0.001 is invalid: must lie in [2, 1000] Hz"),
    (["track", "circle", "--control-rate", "1e9"], BAD, "--control-rate=1000000000.0"),
    (["track", "circle", "--plants", "finite_rollers", "--control-rate", "1e9"], BAD,
     "at most 2e+06 samples"),
    (["track", "circle", "--control-rate", "5000"], BAD, "physics rate"),
    (["track", "circle", "--control-rate", "0"], BAD, "--control-rate"),
    (["track", "circle", "--control-rate", "-inf"], BAD, "--control-rate"),
    (["track", "circle", "--torque-limit", "0"], BAD, "--torque-limit"),
    (["track", "{dir}/longpath.csv"], BAD, "longpath.csv' is invalid: asks for 4e+09 steps"),
    (["track", "{dir}/longpath.csv", "--duration", "1"], BAD, "asks for 2e+08 samples"),
    (["track", "{dir}/tinystep.csv"], BAD, "tinystep.csv:3 column 1 (t)='1e-300' is invalid: "
     "times must increase by at least 1e-06 s"),
    (["track", "{dir}/pathnan.csv"], BAD, "pathnan.csv:3 column 2 (x)"),
    (["track", "{dir}/pathhead.csv"], BAD, "is missing column(s) theta"),
    (["track", "{dir}/latin1.csv"], BAD, "is not UTF-8 text"),
    (["track", "{dir}/fifo.csv"], BAD, "is a FIFO"),
    (["track", "{dir}/bom.csv"], BAD, "missing column(s) x, y, theta"),
    (["track", "circle", "--plants", "bogus"], BAD, "invalid choice"),
    (["track", "circle", "--plants", "lin_shih", "lin_shih"], BAD, "each once"),
    (["track", "circle", "--gain", "nonsense=1"], BAD, "--gain"),
    (["track", "circle", "--gain", "omega_position=x"], BAD, "--gain omega_position"),
    (["track", "circle", "--controller", "feedforward", "--gain", "sigma=1"], BAD, "--gain"),
    (["track", "circle", "--noise", "1", "2", "3", "4", "5"], BAD, "--noise"),
    (["track", "circle", "--noise", "-1"], BAD, "position_std"),
    (["track", "circle", "--seed", "-1"], BAD, "seed"),
    (["track", "circle", "--rollers", "2"], BAD, "n_rollers"),
    (["track", "circle", "--video", "--plants", "lin_shih"], BAD, "--video"),
    (["track", "circle", "--log-rate", "1e12", "--out", "{dir}/never"], BAD, "--log-rate"),
    (["track", "circle", "--out", "{dir}/a_file"], BAD, "--out"),
    (["track", "circle", "--out", "{dir}/" + "o" * 300], BAD, "--out"),
    (["fit", "{dir}/header.csv"], BAD, "--out"),
    (["fit", "--out", "{dir}/f"], BAD, "DATA"),
    (["fit", "{dir}/latin1.csv", "--out", "{dir}/f"], BAD, "is not UTF-8 text"),
    (["fit", "{dir}/fifo.csv", "--out", "{dir}/f"], BAD, "is a FIFO"),
    (["fit", "{dir}/empty.csv", "--out", "{dir}/f"], BAD, "is empty"),
    (["fit", "{dir}/header.csv", "--out", "{dir}/f"], BAD, "a CSV log needs t,tau1"),
    (["fit", "{dir}/emptyrun", "--out", "{dir}/f"], BAD, "without run.npz"),
    (["fit", "{dir}/header.csv", "--params", "bogus", "--out", "{dir}/f"], BAD,
     "invalid choice"),
    (["fit", "{dir}/header.csv", "--noise-torque", "2", "--out", "{dir}/f"], BAD,
     "--noise-torque"),
    (["fit", "{dir}/header.csv", "--params", "m_b", "m_b", "--out", "{dir}/f"], BAD,
     "names a parameter twice"),
    (["fit", "{dir}/bag", "--joint-topic", "/robot/joint_states", "--out", "{dir}/f"], BAD,
     "--joint-topic"),
    (["fit", "{dir}/bag", "--track", "finite_rollers", "--out", "{dir}/f"], BAD,
     "its sensor_msgs/msg/JointState topics: /contact/joint_states"),
    (["fit", "{dir}/bag", "--pose-topic", "/contact/joint_states", "--out", "{dir}/f"], BAD,
     "--pose-topic"),
    (["fit", "{dir}/bag", "--pose-topic", "/tf", "--out", "{dir}/f"], BAD,
     "nav_msgs/msg/Odometry or geometry_msgs/msg/PoseStamped"),
    (["fit", "{dir}/bag", "--joints", "a", "rear_right_spin", "b", "c", "--out", "{dir}/f"],
     BAD, "--joints"),
    (["fit", "{dir}/bag", "--joints", "a", "a", "a", "a", "--out", "{dir}/f"], BAD,
     "4 different wheel joints"),
    (["fit", "{dir}/bag", "--joints", "x", "--out", "{dir}/f"], BAD, "--joints"),
    (["fit", "{dir}/shortbag", "--out", "{dir}/f"], BAD, "at least 10 samples"),
    (["fit", "{dir}/bag", "--model", "contact", "--params", "com_x", "--out", "{dir}/f"], BAD,
     "--model contact calibrates"),
    (["fit", "{dir}/bag", "--model", "contact", "--holdout", "{dir}/bag", "--out", "{dir}/f"],
     BAD, "takes no --holdout"),
    (["fit", "--model", "contact", "--out", "{dir}/f"], BAD, "give DATA"),
    (["fit", "{dir}/junk.mcap", "--out", "{dir}/f"], BAD, "not a readable ROS 2 bag"),
]


def _argv(argv: list[str], root: Path) -> list[str]:
    return [a.replace("{dir}", str(root)) for a in argv]


def _listing(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*")}


def _status(argv: list[str]) -> int:
    """The exit status of ``mecanum-mj argv`` (argparse exits, commands return)."""
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code or 0)


@pytest.mark.parametrize(("argv", "status", "fragment"), CLI_CASES,
                         ids=[" ".join(c[0])[:60] or "no-args" for c in CLI_CASES])
def test_hostile_command_line(files, capsys, argv, status, fragment):
    before = _listing(files)
    code = _status(_argv(argv, files))
    out, err = capsys.readouterr()
    assert "Traceback" not in err, err
    if status == BAD:
        assert out == "", out  # refused before anything is printed
    assert code == status, err
    lines = [line for line in err.splitlines() if line.startswith("mecanum-mj")]
    assert len(lines) == 1 and fragment in lines[0], err
    assert _listing(files) == before  # nothing written, nothing left behind


BOUND_CASES = [c for c in CLI_CASES if c[0][:1] == ["track"]
               and any(w in c[2] for w in ("asks for", "must lie in", "samples",
                                           "--control-rate=", "physics rate"))]
"""The tracking cases refused by a bound of :mod:`analytic.core.bounds`."""


@pytest.mark.parametrize(("argv", "status", "fragment"), BOUND_CASES,
                         ids=[" ".join(c[0])[:60] for c in BOUND_CASES])
def test_track_bounds_refuse_before_any_controller_or_plant_exists(files, capsys, monkeypatch,
                                                                   argv, status, fragment):
    import analytic.tracking.control.base as base
    import mecanum_mj.tracking.runner as runner

    def worked(*args, **kwargs):
        raise AssertionError("work started before the refusal")

    # Where the work (and the memory) begins: the controller's table, then the plants.
    monkeypatch.setattr(base.Controller, "reset", worked)
    monkeypatch.setattr(runner, "make_plant", worked)
    assert len(BOUND_CASES) >= 6  # the duration, both rate ends, the path, the samples
    code = _status(_argv(argv, files))
    err = capsys.readouterr().err
    assert code == status and fragment in err and "work started" not in err, err


def test_every_command_has_its_hostile_cases():
    from mecanum_mj.cli import _COMMANDS

    counts = {name: sum(1 for argv, _, _ in CLI_CASES if argv[:1] == [name])
              for name in _COMMANDS}
    # A handful each at least: a usage error, a bound, a bad file or folder.
    assert min(counts.values()) >= 5, counts


def test_a_controller_refuses_a_sample_beyond_what_its_log_holds(monkeypatch):
    import analytic.tracking.control.base as base
    from analytic.tracking.control import make_controller
    from analytic.tracking.paths import CirclePath

    monkeypatch.setattr(base, "MAX_SAMPLES", 3)  # the bound made small enough to reach
    controller = make_controller("adaptive", CirclePath())
    period, start = controller.loop.period, np.concatenate([CirclePath().start, np.zeros(3)])
    for k in range(3):
        controller.torque(k * period, start)
    with pytest.raises(ParameterError, match="logs at most 3 samples"):
        controller.torque(3 * period, start)
    assert controller.log().estimates.shape == (3, len(controller.estimate_names))


def test_a_csv_saved_with_a_byte_order_mark_is_read(files):
    from mecanum_mj.scenarios import read_torque_csv

    profile = read_torque_csv(files / "bom.csv")
    assert profile.t.tolist() == [0.0, 0.1]


def _int64_rollers():
    from analytic.core.params import VehicleParams

    assert VehicleParams(n_rollers=np.int64(12)).n_rollers == 12  # type: ignore[arg-type]
    raise ParameterError("accepted", 12, "a numpy integer is an integer")


def _vehicle(**kw):
    from analytic.core.params import VehicleParams

    return lambda: VehicleParams(**kw)


def _contact(**kw):
    from mecanum_mj.model.params import ContactParams

    return lambda: ContactParams.from_fields(**kw)


def _simulate(**kw):
    from analytic.reduced.integrate import simulate

    kw.setdefault("t_end", 0.01)
    return lambda: simulate(**kw)


def _profile(t, tau):
    from analytic.core.profiles import TorqueProfile

    return lambda: TorqueProfile(t=t, tau=tau)


def _contact_run(**kw):
    from analytic.core.params import VehicleParams
    from mecanum_mj.sim import simulate_contact

    kw.setdefault("torque", lambda t: np.zeros(4))
    kw.setdefault("t_end", 0.01)
    return lambda: simulate_contact(VehicleParams(), None, **kw)


def _direct(cls_name, **kw):
    import mecanum_mj.model.params as params

    return lambda: getattr(params, cls_name)(**kw)


def _sweep(**kw):
    def call(root: Path):
        from mecanum_mj.sweep.run import run_sweep

        return run_sweep(root / "ok.toml", kw.pop("out", root / "api-out"), **kw)

    call.needs_root = True  # type: ignore[attr-defined]
    return call


def _write_run(**kw):
    def call():
        from analytic.core.params import VehicleParams
        from mecanum_mj.log import write_run
        from mecanum_mj.records import Track

        t = np.linspace(0, 1, 11)
        z3, z4 = np.zeros((11, 3)), np.zeros((11, 4))
        track = Track(name="contact", t=t, q=z3, qdot=z3, phi=z4, phidot=z4, tau=z4)
        return write_run(kw.pop("path", "/tmp/never.mcap"), [track], params=VehicleParams(),
                         **kw)

    return call


def _track(**kw):
    def call():
        from mecanum_mj.tracking import TrackSpec

        loop = kw.pop("loop", None)
        if loop is not None:
            from analytic.tracking.control import LoopSettings

            kw["loop"] = LoopSettings(**loop)
        return TrackSpec(**kw)

    return call


def _run_tracking(**kw):
    def call():
        from mecanum_mj.tracking import TrackSpec, run_tracking

        return run_tracking(TrackSpec(**kw))

    return call


def _controller(kind: str, **loop):
    def call():
        from analytic.tracking.control import LoopSettings, make_controller
        from analytic.tracking.paths import CirclePath

        return make_controller(kind, CirclePath(), loop=LoopSettings(**loop))

    return call


def _closed_loop(**kw):
    def call():
        from analytic.tracking.control import make_controller
        from analytic.tracking.loop import run_closed_loop
        from analytic.tracking.paths import CirclePath

        return run_closed_loop(make_controller("computed_torque", CirclePath()), **kw)

    return call


def _plant_steps(name: str, steps: int):
    """A plant of mecanum_mj.tracking asked for ``steps`` steps in one advance, which is
    refused before the first one."""
    def call():
        from analytic.core.params import VehicleParams
        from mecanum_mj.model.params import ContactParams
        from mecanum_mj.tracking import make_plant

        plant = make_plant(name, VehicleParams(), contact=ContactParams.preset("fast"))
        plant.reset(np.zeros(3), np.zeros(3))
        plant.advance(np.zeros(4), 1)
        return plant.advance(np.zeros(4), steps)

    return call


def _reduced_plant_steps(steps: int):
    def call():
        from analytic.core.params import VehicleParams
        from analytic.reduced.plant import ReducedPlant

        return ReducedPlant(VehicleParams()).advance(np.zeros(4), steps)

    return call


def _track_point(**kw):
    def call():
        from mecanum_mj.sweep.space import resolve_point

        return resolve_point({"scenario.kind": "track", "scenario.path": "circle", **kw},
                             plants=("contact", "lin_shih"))

    return call


def _finite_rollers(**kw):
    def call():
        from analytic.finite_rollers import simulate_finite_rollers

        return simulate_finite_rollers(**kw)

    return call


NAN = float("nan")
Z4 = np.zeros((2, 4))

# (callable, fragment of the ParameterError message)
API_CASES: list[tuple[Any, str]] = [
    (_vehicle(f=5), "f=5"),
    (_vehicle(f=("a", 0, 0, 0)), "f=('a', 0, 0, 0)"),
    (_vehicle(f=(1, 2, 3)), "4 wheel friction"),
    (_vehicle(f=[[1, 2], [3, 4]]), "4 wheel friction"),
    (_vehicle(f=(NAN, 0, 0, 0)), "f[0]"),
    (_vehicle(f=(-1, 0, 0, 0)), "f[0]"),
    (_vehicle(f="abcd"), "not text"),
    (_vehicle(f=None), "f=None"),
    (_vehicle(m_b=-1), "m_b"),
    (_vehicle(m_b="x"), "m_b"),
    (_vehicle(m_b=None), "m_b"),
    (_vehicle(r=0), "r=0"),
    (_vehicle(r=float("inf")), "r=inf"),
    (_vehicle(n_rollers=2.5), "n_rollers"),
    (_vehicle(n_rollers=True), "n_rollers"),
    (_vehicle(n_rollers="12"), "n_rollers"),
    (_vehicle(n_rollers=np.float64(12)), "n_rollers"),
    (_int64_rollers, "a numpy integer is an integer"),
    (_vehicle(gamma=0), "gamma"),
    (_vehicle(gamma=2), "gamma"),
    (_vehicle(roller_layout="star"), "star"),
    (_vehicle(roller_handedness=(1, 1)), "handedness"),
    (_vehicle(com_x=1), "com_x"),
    (_vehicle(bogus=1), "bogus=1 is invalid: is no argument of VehicleParams"),
    (_direct("ContactParams", solimp=None), "ContactParams.from_fields"),
    (_direct("ContactSoftness", bogus=1), "bogus=1"),
    (_direct("SolverParams", step=1), "step=1"),
    (_direct("BuildParams", size=1), "size=1"),
    (_direct("ContactParams", softness=1), "softness"),
    (_contact(solimp=None), "solimp=None"),
    (_contact(solimp=(1, 2)), "solimp"),
    (_contact(solimp="abcde"), "solimp"),
    (_contact(chassis_size="abc"), "chassis_size"),
    (_contact(chassis_size=(1, 2)), "chassis_size"),
    (_contact(chassis_size=(1, -2, 1)), "chassis_size[1]"),
    (_contact(timestep=0), "timestep"),
    (_contact(timestep=1), "timestep"),
    (_contact(timestep="x"), "timestep"),
    (_contact(damping=-1), "damping"),
    (_contact(collision="cube"), "cube"),
    (_contact(roller_phase="bogus"), "bogus"),
    (_contact(iterations=0), "iterations"),
    (_contact(iterations=1.5), "iterations"),
    (_contact(bogus=1), "bogus=1"),
    (_simulate(torque="abc"), "torque='abc'"),
    (_simulate(t_end=1e7), "bound"),
    (_simulate(t_end=-1), "t_end"),
    (_simulate(t_end=NAN), "t_end"),
    (_simulate(t_end="1"), "t_end"),
    (_simulate(dt=0), "dt"),
    (_simulate(dt="x"), "dt"),
    (_simulate(dt=1e-12), "bound"),
    (_simulate(q0="abc"), "q0"),
    (_simulate(q0=(1, 2)), "q0"),
    (_simulate(form="bogus"), "bogus"),
    (_simulate(params="x"), "params"),
    (_simulate(decimation=0), "decimation"),
    (_simulate(decimation=3), "decimation"),
    (_simulate(bogus=1), "bogus=1 is invalid: is no argument of simulate"),
    (_simulate(torque=lambda t: "x"), "torque(t=0)"),
    (_simulate(torque=lambda t: [1, 2]), "torque(t=0)"),
    (_simulate(torque=np.full(4, NAN)), "tau"),
    (_simulate(torque=[[1, 2, 3]]), "torque"),
    (_simulate(batch=0), "batch"),
    (_profile("ab", Z4), "t='ab'"),
    (_profile([0, 0], Z4), "increase strictly"),
    (_profile([1, 0], Z4), "increase strictly"),
    (_profile([0, 1], np.zeros((3, 4))), "tau"),
    (_profile([0, 1], np.full((2, 4), NAN)), "tau"),
    (_profile([[0]], Z4), "1-D"),
    (_profile([0, 1], "abcd"), "tau"),
    (_contact_run(t_end=1e7), "bound"),
    (_contact_run(t_end=1e-6), "recording interval"),
    (_contact_run(t_end=NAN), "t_end"),
    (_contact_run(record_dt=0), "record_dt"),
    (_contact_run(torque="abc"), "torque"),
    (_contact_run(torque=lambda t: [1, 2]), "torque"),
    (_write_run(rate_hz=1e12), "bound"),
    (_write_run(rate_hz=-1), "rate_hz"),
    (_write_run(path="/tmp/never.txt"), ".mcap"),
    (_sweep(workers=0), "workers"),
    (_sweep(workers="2"), "workers"),
    (_sweep(scheduler="notanaddress"), "--scheduler"),
    (_sweep(out="/proc/never"), "out_dir"),
    # Tracking, the plants and the controllers: every bound before any work.
    (_run_tracking(path="circle", t_end=1e9), "t_end=1000000000.0 is invalid: asks for "
     "4e+12 steps"),
    (_track(loop={"control_rate": 1e9}), "control_rate=1000000000.0 is invalid: must lie in"),
    (_track(path="circle", plants=("lin_shih",), t_end=0.5, loop={"control_rate": 1e-3}),
     "control_rate=0.001 is invalid: must lie in [2, 1000] Hz"),
    (_track(path="circle", plants=("finite_rollers",), loop={"control_rate": 1e9}),
     "at most 2e+06 samples"),
    (_track(path="circle", plants=("finite_rollers",), t_end=1e5), "asks for 2.5e+07 steps"),
    (_track(path="circle", t_end=0), "t_end"),
    (_track(path="nowhere.csv"), "path='nowhere.csv'"),
    (_controller("adaptive", control_rate=1e9), "control_rate=1000000000.0 is invalid: asks "
     "for 9.5e+09 samples"),
    (_controller("feedforward", control_rate=1e9), "control_rate"),
    (_closed_loop(t_end=1e9), "t_end=1000000000.0 is invalid: asks for 1e+12 steps"),
    (_reduced_plant_steps(10**8), "steps=100000000 is invalid: asks for 1e+08 steps"),
    (_plant_steps("lin_shih", 10**8), "steps=100000000 is invalid: asks for 1e+08 steps "
     "since the start (1 taken"),
    (_plant_steps("finite_rollers", 10**8), "asks for 1e+08 steps since the start"),
    (_plant_steps("contact", 10**8), "asks for 1e+08 steps since the start"),
    (_finite_rollers(t_end=1e6), "bound"),
    (_track_point(**{"scenario.duration": 1e9}), "scenario.duration=1000000000.0 is invalid: "
     "asks for 4e+12 steps"),
    (_track_point(**{"control.control_rate": 1e9}), "control.control_rate"),
]


@pytest.mark.parametrize(("call", "fragment"), API_CASES,
                         ids=[f"api-{i}-{c[1][:30]}" for i, c in enumerate(API_CASES)])
def test_hostile_python_api(files, call, fragment):
    with pytest.raises(ParameterError) as caught:
        if getattr(call, "needs_root", False):
            call(files)
        else:
            call()
    assert fragment in str(caught.value)
    assert not (files / "api-out").exists()
