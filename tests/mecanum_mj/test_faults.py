"""Faults injected into real runs of the command line: signals at several moments of a run's
life, SIGKILL then a rerun, a full disk, two sweeps on one folder, dying sweeps and their
workers, corrupted run and sweep folders.

After each: the exit status of the policy (:mod:`mecanum_mj.lifecycle`), no traceback, no
stray or partial file, every MCAP valid by ``pymcap-cli doctor`` and a CRC-checked read, no
finished sweep row lost or repeated.

Signals at a chosen moment come from a driver (:data:`fault_driver.SIGNAL_DRIVER`) that
wraps one function so that the process signals itself when the function is called: the
moment is exact, so no test depends on timing. Runs are short (0.2 s simulated at a 2 ms timestep).
"""

from __future__ import annotations

import errno
import json
import os
import re
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from fault_driver import SIGNAL_DRIVER

from mecanum_mj.files import LOCK_FILE, TEMPORARY_NAME
from mecanum_mj.lifecycle import ExitStatus

REPO = Path(__file__).resolve().parents[2]
SHORT = ("--duration", "0.2", "--timestep", "0.002")
"""A short run: 100 contact steps."""



def _env() -> dict[str, str]:
    return dict(os.environ, PYTHONUNBUFFERED="1", MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))


def _cli(*argv: str, timeout: float = 180) -> subprocess.CompletedProcess[str]:
    """Run ``mecanum-mj argv`` in a fresh process (default signal dispositions)."""
    exe = Path(sys.executable).with_name("mecanum-mj")
    return subprocess.run([str(exe), *argv], cwd=REPO, env=_env(), capture_output=True,
                          text=True, timeout=timeout, start_new_session=True)


def _signalled(target: str, signame: str, when: str, *argv: str
               ) -> subprocess.CompletedProcess[str]:
    """Run ``mecanum-mj argv`` signalling itself with ``signame`` when ``target``
    (``module:Class.method``) is called (``before``/``after`` the call, ``@n``: the n-th)."""
    return subprocess.run([sys.executable, "-c", SIGNAL_DRIVER, target, signame, when, *argv],
                          cwd=REPO, env=_env(), capture_output=True, text=True, timeout=180,
                          start_new_session=True)


class Finished:
    """What an in-process run of the command line returned and printed to stderr."""

    def __init__(self, returncode: int, stderr: str) -> None:
        self.returncode = returncode
        self.stderr = stderr


def _main(capsys, *argv: str) -> Finished:
    """Run ``mecanum-mj argv`` in this process (cheaper than a fresh one)."""
    from mecanum_mj.cli import main

    capsys.readouterr()
    code = main(list(argv))
    return Finished(code, capsys.readouterr().err)


_GL: list[bool] = []


def _gl_works() -> bool:
    """Whether a headless GL backend works, probed once in a separate process: probing
    terminates the EGL display, which would break renderers this process already holds."""
    if not _GL:
        probe = subprocess.run(
            [sys.executable, "-c", "from mecanum_mj.render import gl; b = gl.choice().backend; "
             "raise SystemExit(b not in gl.BACKENDS or gl.probe(b) is not None)"],
            cwd=REPO, env=_env(), capture_output=True, timeout=120)
        _GL.append(probe.returncode == 0)
    return _GL[0]


def assert_clean(folder: Path) -> None:
    """No temporary, partial or lock file in ``folder`` or its subfolders; every MCAP
    passes ``pymcap-cli doctor`` and a CRC-checked read of all its messages; every MP4 is
    whole."""
    from mcap.reader import make_reader

    from mecanum_mj.render.sinks import mp4_complete

    if not folder.exists():
        return
    for path in folder.rglob("*"):
        assert not TEMPORARY_NAME.fullmatch(path.name) and path.name != LOCK_FILE, path
    for video in folder.rglob("*.mp4"):
        assert mp4_complete(video), video
    for mcap in folder.rglob("*.mcap"):
        with open(mcap, "rb") as fh:
            reader = make_reader(fh, validate_crcs=True)
            assert reader.get_summary() is not None
            assert sum(1 for _ in reader.iter_messages()) > 0
        doctor = subprocess.run([str(Path(sys.executable).with_name("pymcap-cli")), "doctor",
                                 str(mcap)], capture_output=True, text=True, timeout=120)
        report = " ".join(doctor.stdout.split())  # the table wraps at the terminal width
        assert doctor.returncode == 0, doctor.stdout + doctor.stderr
        assert "passed MCAP doctor checks" in report, doctor.stdout
        assert not re.search(r"\b[1-9]\d* errors?\b", report), doctor.stdout


def assert_one_line(proc: subprocess.CompletedProcess[str] | Finished, status: int,
                    needle: str) -> None:
    """The exit status, no traceback, and the command's last stderr line holds ``needle``."""
    assert proc.returncode == status, proc.stderr
    assert "Traceback" not in proc.stderr, proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.startswith("mecanum-mj")]
    assert len(lines) == 1 and needle in lines[0], proc.stderr


@pytest.mark.parametrize(
    ("target", "when", "signame", "status"),
    [
        # During the contact model's run.
        ("mujoco:mj_step", "before@3", "SIGTERM",
         ExitStatus.TERMINATED),
        # While the MCAP is being written, its part file open.
        ("mecanum_mj.log.writer:McapRunWriter._write_rows", "before@5", "SIGINT",
         ExitStatus.INTERRUPTED),
        # While the MCAP is being finished (summary and index): held back until complete.
        ("mcap.writer:Writer.finish", "before", "SIGINT", ExitStatus.INTERRUPTED),
        ("mcap.writer:Writer.finish", "before", "SIGTERM", ExitStatus.TERMINATED),
        # While figure 7 is saved to its temporary name.
        ("matplotlib.figure:Figure.savefig", "after@2", "SIGTERM", ExitStatus.TERMINATED),
    ],
    ids=["contact-run-term", "mcap-rows-int", "mcap-finish-int", "mcap-finish-term",
         "plot-term"],
)
def test_signal_at_a_moment_cleans_up_and_exits_by_signal(tmp_path, target, when, signame,
                                                         status):
    out = tmp_path / "coast"
    proc = _signalled(target, signame, when, "coast", *SHORT, "--out", str(out))
    assert_one_line(proc, status, "interrupted by " + signame)
    assert_clean(out)
    assert not out.exists() or any(out.iterdir())  # created and left empty: removed


def test_signal_during_video_encoding_removes_the_video_temporaries(tmp_path):
    if not _gl_works():
        pytest.skip("no headless GL backend")
    out = tmp_path / "coast"
    proc = _signalled("mecanum_mj.render.sinks:VideoSink.add", "SIGTERM", "after@3",
                      "coast", *SHORT, "--video", "--out", str(out))
    assert_one_line(proc, ExitStatus.TERMINATED, "interrupted by SIGTERM")
    assert_clean(out)
    assert not list(out.glob("*.mp4")) if out.exists() else True


def test_sigkill_leftovers_are_removed_by_the_next_run(tmp_path, capsys):
    out = tmp_path / "coast"
    proc = _signalled("mecanum_mj.log.writer:McapRunWriter._write_rows", "SIGKILL", "before@5",
                      "coast", *SHORT, "--out", str(out))
    assert proc.returncode == -signal.SIGKILL
    assert (out / "run.mcap.part").exists()  # what SIGKILL leaves
    (out / ".figure7.0123abcd.png").write_bytes(b"half a png")  # as a killed plot leaves
    again = _main(capsys, "coast", *SHORT, "--out", str(out))
    assert again.returncode == 0, again.stderr
    assert_clean(out)
    assert (out / "run.mcap").exists() and (out / "summary.json").exists()


def test_a_locked_output_folder_is_refused_naming_the_holder(tmp_path, capsys):
    from mecanum_mj.files import FolderLock

    out = tmp_path / "coast"
    out.mkdir()
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys; from mecanum_mj.files import FolderLock; "
         f"lock = FolderLock({str(out)!r}); lock.acquire(); print('held', flush=True); "
         "sys.stdin.read()"],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, cwd=REPO)
    try:
        assert holder.stdout is not None and holder.stdout.readline() == "held\n"
        proc = _main(capsys, "coast", *SHORT, "--out", str(out))
        assert_one_line(proc, ExitStatus.BAD_INPUT, f"process {holder.pid}")
    finally:
        holder.communicate("", timeout=60)
    with FolderLock(out):  # free again once the holder has ended
        pass
    assert not any(out.iterdir())


def _no_space(monkeypatch, module: str, name: str) -> None:
    """Make ``module.name`` (a writer's write method) fail as a full disk does."""
    import importlib

    owner = importlib.import_module(module.partition(":")[0])
    for part in module.partition(":")[2].split("."):
        if part:
            owner = getattr(owner, part)

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(owner, name, full)


def test_a_full_disk_while_the_mcap_is_finished_leaves_no_part_file(tmp_path, monkeypatch,
                                                                    capsys):
    from mecanum_mj.cli import main

    _no_space(monkeypatch, "mcap.writer:Writer", "finish")
    out = tmp_path / "coast"
    assert main(["coast", *SHORT, "--out", str(out)]) == ExitStatus.FAILED
    err = capsys.readouterr().err
    assert "no space left on device" in err and "Traceback" not in err
    assert_clean(out)
    assert not (out / "run.mcap").exists()


@pytest.mark.parametrize(
    ("target", "argv"),
    [
        # The last file of one run (its summary.json), once run.npz, the MCAP and the
        # figures are complete.
        ("mecanum_mj.outputs:", ["modes", "--mode", "north", *SHORT]),
        # The summary of several runs, once every run's folder is complete.
        ("mecanum_mj.files:", ["modes", "--mode", "north", "east", *SHORT]),
        ("mecanum_mj.tracking.outputs:", ["track", "circle", "--plants", "lin_shih",
                                       "--duration", "0.2"]),
    ],
    ids=["modes-one", "modes-two", "track"],
)
def test_a_full_disk_at_the_last_file_leaves_no_output_at_all(tmp_path, monkeypatch, capsys,
                                                              target, argv):
    _no_space(monkeypatch, target, "write_json")
    out = tmp_path / "out"
    proc = _main(capsys, *argv, "--out", str(out))
    assert_one_line(proc, ExitStatus.FAILED, "no space left on device")
    assert not out.exists(), sorted(p.name for p in out.rglob("*"))  # all or nothing


def test_a_full_disk_at_the_gif_leaves_no_video_either(tmp_path, monkeypatch, capsys):
    if not _gl_works():
        pytest.skip("no headless GL backend")
    run = tmp_path / "coast"
    assert _main(capsys, "coast", *SHORT, "--out", str(run)).returncode == 0
    before = sorted(p.name for p in run.iterdir())
    _no_space(monkeypatch, "PIL.Image:Image", "save")  # the GIF is saved after the MP4
    proc = _main(capsys, "render", str(run), "--width", "32", "--height", "32", "--fps", "5",
                 "--video", str(run / "v.mp4"), "--gif", str(run / "v.gif"), "--png-dir",
                 str(tmp_path / "frames" / "png"))
    assert_one_line(proc, ExitStatus.FAILED, "no space left on device")
    assert sorted(p.name for p in run.iterdir()) == before
    assert not (tmp_path / "frames").exists()  # nor the folders made for the frames


def test_a_failed_run_into_the_default_folder_leaves_no_runs_folder(tmp_path, monkeypatch,
                                                                    capsys):
    from analytic.core.errors import SimulationError

    def diverge(*args, **kwargs):
        raise SimulationError("diverged at t = 0 s (injected)")

    import importlib

    monkeypatch.setattr(importlib.import_module("mecanum_mj.comparison"), "compare", diverge)
    monkeypatch.chdir(tmp_path)
    for argv in (["coast", *SHORT], ["modes", "--mode", "north", *SHORT, "--video"]):
        proc = _main(capsys, *argv)  # runs/coast and runs/modes by default
        assert_one_line(proc, ExitStatus.FAILED, "injected")
        assert not list(tmp_path.iterdir())


def _small_tmpfs(tmp_path: Path, size: str) -> Path:
    folder = tmp_path / "tmpfs"
    folder.mkdir()
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a tmpfs needs root")
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs",
                              str(folder)], capture_output=True)
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs: {mounted.stderr!r}")
    return folder


@pytest.mark.parametrize("video", [False, True], ids=["outputs", "video"])
def test_a_real_full_disk_is_named_and_leaves_no_partial_file(tmp_path, video):
    disk = _small_tmpfs(tmp_path, "160k")
    try:
        out = disk / "coast"
        proc = _cli("coast", *SHORT, "--out", str(out), *(["--video"] if video else []))
        assert_one_line(proc, ExitStatus.FAILED, "no space left on device")
        assert "Broken pipe" not in proc.stderr and "FFMPEG" not in proc.stderr
        assert_clean(out)
        assert not out.exists()  # no output of the failed run, nor the folder it made
    finally:
        subprocess.run(["umount", str(disk)], check=False)


SWEEP = ('[sweep]\nname = "faults"\nmetrics = ["*.headline"]\nbatch = 1\n'
         '[base]\nscenario.duration = 0.2\ncontact.timestep = 0.002\n'
         '[grid]\nscenario.mode = ["north", "east", "west", "south"]\n')


def _sweep_file(tmp_path: Path) -> Path:
    path = tmp_path / "faults.toml"
    path.write_text(SWEEP)
    return path


def _rows(out: Path) -> list[str]:
    from mecanum_mj.sweep.store import read_results

    return [r["point_id"] for r in read_results(out).rows]


def test_two_sweeps_on_one_folder_the_second_is_refused(tmp_path, capsys):
    sweep, out = _sweep_file(tmp_path), tmp_path / "out"
    first = subprocess.Popen(
        [sys.executable, "-c", SIGNAL_DRIVER, "mecanum_mj.sweep.store:ResultStore.write", "SIGSTOP",
         "after@1", "sweep-api", str(sweep), "--out", str(out), "--workers", "1",
         "--no-progress"], cwd=REPO, env=_env(), stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        # The first sweep stops itself after its first durable row: wait for that.
        os.waitpid(first.pid, os.WUNTRACED)
        second = _main(capsys, "sweep", str(sweep), "--out", str(out), "--workers", "1",
                       "--no-progress")
        assert_one_line(second, ExitStatus.BAD_INPUT, f"process {first.pid}")
        assert len(_rows(out)) == 1
    finally:
        os.kill(first.pid, signal.SIGCONT)
    _, err = first.communicate(timeout=180)
    assert first.returncode == 0, err
    rows = _rows(out)
    assert len(rows) == 4 == len(set(rows))
    assert_clean(out)


def _pids_of_children(pid: int) -> list[int]:
    tasks = Path(f"/proc/{pid}/task")
    children: list[int] = []
    for task in tasks.iterdir():
        text = (task / "children").read_text().split()
        children.extend(int(c) for c in text)
    return children


def _wait_gone(pids: list[int]) -> None:
    for pid in pids:
        # pidfd: wait for the exit of a process that is not our child, without polling.
        try:
            fd = os.pidfd_open(pid)
        except ProcessLookupError:
            continue
        try:
            import select

            ready, _, _ = select.select([fd], [], [], 60)
            assert ready, f"worker {pid} outlived its sweep"
        finally:
            os.close(fd)


@pytest.mark.parametrize("signame", ["SIGKILL", "SIGTERM", "SIGINT"])
def test_pool_workers_die_with_their_sweep_and_no_row_is_lost(tmp_path, capsys, signame):
    sweep, out = _sweep_file(tmp_path), tmp_path / "out"
    first = subprocess.Popen(
        [sys.executable, "-c", SIGNAL_DRIVER, "mecanum_mj.sweep.store:ResultStore.write", "SIGSTOP",
         "after@1", "sweep-api", str(sweep), "--out", str(out), "--workers", "2",
         "--no-progress"], cwd=REPO, env=_env(), stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, start_new_session=True)
    os.waitpid(first.pid, os.WUNTRACED)
    workers = _pids_of_children(first.pid)
    assert workers
    saved = _rows(out)
    if signame == "SIGINT":
        os.killpg(first.pid, signal.SIGINT)  # Ctrl-C reaches the whole process group
    else:
        os.kill(first.pid, getattr(signal, signame))  # as timeout or kill send it
    os.kill(first.pid, signal.SIGCONT)
    _, err = first.communicate(timeout=120)
    _wait_gone(workers)
    if signame == "SIGKILL":
        assert first.returncode == -signal.SIGKILL
    else:
        assert first.returncode == 128 + getattr(signal, signame), err
        assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert set(saved) <= set(_rows(out))  # no durable row lost
    again = _main(capsys, "sweep", str(sweep), "--out", str(out), "--workers", "1",
                  "--no-progress")
    assert again.returncode == 0, again.stderr
    rows = _rows(out)
    assert len(rows) == 4 == len(set(rows)) and set(saved) <= set(rows)
    assert_clean(out)


def test_a_sweep_killed_after_its_first_row_reuses_it_and_stores_every_point_once(tmp_path):
    from mecanum_mj.sweep.run import run_sweep
    from mecanum_mj.sweep.store import read_results

    sweep, out = _sweep_file(tmp_path), tmp_path / "out"
    # SIGKILL right after the first row is durable, two pool workers running.
    killed = subprocess.run(
        [sys.executable, "-c", SIGNAL_DRIVER, "mecanum_mj.sweep.store:ResultStore.write", "SIGKILL",
         "after@1", "sweep-api", str(sweep), "--out", str(out), "--workers", "2",
         "--no-progress"], cwd=REPO, env=_env(), capture_output=True, text=True,
        timeout=180, start_new_session=True)
    assert killed.returncode == -signal.SIGKILL, killed.stderr
    (saved,) = read_results(out).rows
    resumed = run_sweep(sweep, out, workers=2, progress=False)
    assert (resumed.reused, resumed.computed) == (1, 3)
    rows = read_results(out).rows
    assert sorted(r["point_id"] for r in rows) == sorted({r["point_id"] for r in rows})
    assert len(rows) == 4
    assert saved in rows  # reused as it was stored, not recomputed
    assert_clean(out)


def test_a_read_only_output_folder_is_named_exit_2(tmp_path, capsys):
    disk = tmp_path / "readonly"
    disk.mkdir()
    if os.geteuid() != 0:
        disk.chmod(0o555)
    else:
        mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs",
                                  str(disk)], capture_output=True)
        if mounted.returncode != 0:
            pytest.skip(f"cannot mount a read-only tmpfs: {mounted.stderr!r}")
    try:
        for argv in (["sweep", str(_sweep_file(tmp_path))], ["coast", *SHORT]):
            proc = _main(capsys, *argv, "--out", str(disk / "out"))
            assert_one_line(proc, ExitStatus.BAD_INPUT, "--out")
            assert "must be a writable folder" in proc.stderr
    finally:
        if os.geteuid() == 0:
            subprocess.run(["umount", str(disk)], check=False)


def test_a_bad_scheduler_address_leaves_nothing(tmp_path, capsys):
    from mecanum_mj.cli import main

    out = tmp_path / "out"
    code = main(["sweep", str(_sweep_file(tmp_path)), "--out", str(out), "--scheduler",
                 "notanaddress"])
    err = capsys.readouterr().err
    assert code == ExitStatus.BAD_INPUT and "--scheduler" in err and "Traceback" not in err
    assert not out.exists()


@pytest.fixture(scope="module")
def finished_sweep(tmp_path_factory):
    from mecanum_mj.sweep.run import run_sweep

    base = tmp_path_factory.mktemp("sweep")
    path = base / "faults.toml"
    path.write_text(SWEEP.replace('"west", "south"', ""))
    out = base / "out"
    run_sweep(path, out, workers=1, progress=False, report=False)
    return path, out


def _corrupt_results(text: str, case: str) -> str | bytes:
    lines = text.splitlines(keepends=True)
    cells = lines[1].rstrip("\n").split(",")
    if case == "binary":
        return b"\x00\xff\xfe" + text.encode()
    if case == "status":
        cells[2] = "exploded"
    elif case == "index":
        cells[1] = "1.5"
    elif case == "metric":
        cells[-1] = "fast"
    return lines[0] + ",".join(cells) + "\n" + "".join(lines[2:])


@pytest.mark.parametrize(
    ("file", "content", "needle"),
    [
        ("sweep.json", "{not json", "is not valid JSON"),
        ("sweep.json", "", "is not valid JSON"),
        ("sweep.json", "[1, 2]", "must be a JSON object, not list"),
        ("sweep.json", b"\x89PNG\x00\xff", "is not UTF-8 text"),
        ("results.csv", "binary", "is not UTF-8 text"),
        ("results.csv", "status", "status='exploded'"),
        ("results.csv", "index", "index='1.5'"),
        ("results.csv", "metric", "'fast' is invalid: must be a number"),
    ],
    ids=["json-corrupt", "json-empty", "json-list", "json-binary", "csv-binary",
         "csv-status", "csv-index", "csv-metric"],
)
def test_a_corrupt_sweep_folder_is_named_exit_2(tmp_path, finished_sweep, capsys, file,
                                                content, needle):
    from mecanum_mj.cli import main

    sweep, done = finished_sweep
    out = tmp_path / "out"
    shutil.copytree(done, out)
    target = out / file
    if file == "results.csv":
        content = _corrupt_results(target.read_text(), content)
    if isinstance(content, bytes):
        target.write_bytes(content)
    else:
        target.write_text(content)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    code = main(["sweep", str(sweep), "--out", str(out), "--workers", "1", "--no-progress"])
    err = capsys.readouterr().err
    assert code == ExitStatus.BAD_INPUT, err
    assert needle in err and file in err and "Traceback" not in err, err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # left as found


def test_a_truncated_run_is_named_exit_2(tmp_path, capsys):
    from mecanum_mj.cli import main

    run = tmp_path / "coast"
    assert main(["coast", *SHORT, "--out", str(run)]) == 0
    data = (run / "run.npz").read_bytes()
    (run / "run.npz").write_bytes(data[: len(data) // 2])
    capsys.readouterr()
    assert main(["render", str(run)]) == ExitStatus.BAD_INPUT
    err = capsys.readouterr().err
    assert "run.npz" in err and "Traceback" not in err
    assert not [p for p in run.iterdir() if p.suffix == ".mp4"]


def test_a_run_with_nan_or_a_hostile_name_is_refused_or_kept_in_its_folder(tmp_path, capsys):
    import io

    import numpy as np

    from mecanum_mj.cli import main

    run = tmp_path / "coast"
    assert main(["coast", *SHORT, "--out", str(run)]) == 0
    capsys.readouterr()
    with np.load(run / "run.npz") as stored:
        arrays = dict(stored)
    meta = json.loads(bytes(arrays["meta"]).decode())
    meta["scenario"]["name"] = "../../escaped"
    arrays["meta"] = np.frombuffer(json.dumps(meta).encode(), np.uint8)
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    (run / "run.npz").write_bytes(buffer.getvalue())
    if _gl_works():
        rendered = _cli("render", str(run), "--width", "32", "--height", "32", "--fps", "5")
        assert rendered.returncode == 0, rendered.stderr
        assert [p.name for p in run.glob("*.mp4")] == ["_.._escaped.mp4"]
        assert not list(tmp_path.rglob("escaped.mp4"))
    arrays["contact/q"] = arrays["contact/q"].copy()
    arrays["contact/q"][3, 0] = np.nan
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    (run / "run.npz").write_bytes(buffer.getvalue())
    capsys.readouterr()
    assert main(["render", str(run)]) == ExitStatus.BAD_INPUT
    err = capsys.readouterr().err
    assert "contact/q" in err and "NaN" in err and "Traceback" not in err
