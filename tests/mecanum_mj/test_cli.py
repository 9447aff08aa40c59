"""The command line as a user runs it: outputs, JSON, bad input, interruption."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from contact_presets import FAST_FLAGS

from mecanum_mj.cli import main

REPO = Path(__file__).resolve().parents[2]


_CONTACT_COMMANDS = ("tour", "modes", "coast", "csv")


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    """Run the command line in-process; contact-model commands get the fast preset unless
    the test names options of its own (``--reduced-only``, ``--contact-preset``)."""
    args = list(argv)
    if args and args[0] in _CONTACT_COMMANDS and not {"--reduced-only",
                                                     "--contact-preset"} & set(args):
        args += FAST_FLAGS
    with pytest.raises(SystemExit) as exc:
        code = main(args)
        raise SystemExit(code)
    out, err = capsys.readouterr()
    return int(exc.value.code or 0), out, err


def test_modes_reduced_only_json_records(capsys):
    code, out, _ = _run(capsys, "modes", "--reduced-only", "--json", "--duration", "0.5")
    assert code == 0
    records = json.loads(out)
    assert len(records) == 10 * 5  # ten modes, four default forms and finite_rollers
    assert [r["form"] for r in records[:5]] == ["lin_shih", "corrected", "corrected_rollers",
                                                "roller_memory", "finite_rollers"]
    for r in records:
        assert {"mode", "form", "t_end", "q", "qdot"} <= set(r)
        assert r["t_end"] == 0.5 and len(r["q"]) == 3 and len(r["qdot"]) == 3


def test_modes_table_with_contact_model(capsys):
    code, out, _ = _run(capsys, "modes", "--mode", "north", "rotate_ccw", "--duration", "0.5")
    assert code == 0
    assert "mode_north" in out and "mode_rotate_ccw" in out and "corrected_rollers" in out
    assert "all models move the way Eq. 1 predicts for the diamond layout" in out


def test_coast_writes_every_output(capsys, tmp_path):
    from mcap.reader import make_reader

    out_dir = tmp_path / "coast"
    code, out, _ = _run(capsys, "coast", "--duration", "1", "--out", str(out_dir))
    assert code == 0, out
    names = {p.name for p in out_dir.iterdir()}
    assert {"run.mcap", "summary.json", "figure6.png", "figure7.png", "errors.png",
            "run.npz"} <= names
    assert not [n for n in names if n.endswith(".part")]
    summary = json.loads((out_dir / "summary.json").read_text())
    assert set(summary["models"]) == {"contact", "lin_shih", "corrected", "corrected_rollers",
                                      "roller_memory", "finite_rollers"}
    with open(out_dir / "run.mcap", "rb") as fh:
        reader = make_reader(fh, validate_crcs=True)
        summary_record = reader.get_summary()
        assert summary_record is not None
        topics = {ch.topic for ch in summary_record.channels.values()}
        count = sum(1 for _ in reader.iter_messages())
    assert {"/tf", "/scene", "/contact/pose", "/corrected/pose", "/errors"} <= topics
    assert count > 100


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["nowhere"], "invalid choice"),
        (["modes", "--torque", "-1"], "--torque"),
        (["modes", "--torque", "nan"], "--torque"),
        (["modes", "--duration", "0"], "--duration"),
        (["modes", "--rollers", "2"], "n_rollers"),
        (["modes", "--mode", "up"], "invalid choice"),
        (["tour", "--collision", "cube"], "invalid choice"),
        (["render", "/nonexistent/run"], "run"),
        (["modes", "--reduced-only", "--timestep", "10"], "timestep"),
        (["modes", "--reduced-only", "--collision", "mesh"], "--reduced-only"),
        (["modes", "--reduced-only", "--contact-preset", "fast"], "--reduced-only"),
        (["modes", "--contact-preset", "slow"], "invalid choice"),
        (["sweep", "/nonexistent/sweep.toml", "--out", "/tmp/unused-sweep-out"], "error:"),
    ],
)
def test_bad_input_one_line_exit_2(capsys, argv, needle):
    code, _, err = _run(capsys, *argv)
    assert code == 2
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and needle in lines[0], err
    assert "Traceback" not in err


def test_malformed_csv_one_line_no_output(capsys, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,tau1,tau2,tau3,tau4\n0,0,0,0,0\n0,1,1,1,1\n")
    out_dir = tmp_path / "out"
    code, _, err = _run(capsys, "csv", str(bad), "--out", str(out_dir))
    assert code == 2 and "bad.csv:3 column 1 (t)" in err and len(err.strip().splitlines()) == 1
    assert not out_dir.exists() or not any(out_dir.iterdir())


def test_unwritable_output_folder(capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    code, _, err = _run(capsys, "coast", "--duration", "0.2", "--out", str(blocker / "sub"))
    assert code == 2 and "--out" in err and len(err.strip().splitlines()) == 1


def test_console_script_interrupt_leaves_no_partial_files(tmp_path):
    exe = Path(sys.executable).with_name("mecanum-mj")
    out_dir = tmp_path / "tour"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([str(exe), "tour", "--out", str(out_dir), *FAST_FLAGS], cwd=REPO,
                            env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stderr is not None
    # The progress bar's first output means the run has started: interrupt it then.
    first = proc.stderr.read(1)
    proc.send_signal(signal.SIGINT)
    _, rest = proc.communicate(timeout=120)
    err = (first + rest).decode(errors="replace")
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    left = list(out_dir.iterdir()) if out_dir.exists() else []
    assert not [p for p in left if p.name.endswith(".part") or p.name.startswith(".")]
    mcap = out_dir / "run.mcap"
    if mcap.exists():
        from mcap.reader import make_reader

        with open(mcap, "rb") as fh:
            reader = make_reader(fh, validate_crcs=True)
            list(reader.iter_messages())


def test_render_a_saved_run_to_frames_and_gif(capsys, tmp_path):
    from mecanum_mj.render import gl

    backend = gl.choice().backend
    problem = gl.probe(backend) if backend in gl.BACKENDS else None
    if problem is not None:
        pytest.skip(f"no headless GL backend: {backend}: {problem}")
    run_dir = tmp_path / "coast"
    code, _, _ = _run(capsys, "coast", "--duration", "0.5", "--out", str(run_dir))
    assert code == 0
    frames = tmp_path / "frames"
    code, _, err = _run(capsys, "render", str(run_dir), "--width", "64", "--height", "48",
                          "--fps", "10", "--png-dir", str(frames), "--gif",
                          str(tmp_path / "coast.gif"))
    assert code == 0, err
    # 0.5 s at 10 frames/s, both ends included.
    assert len(list(frames.glob("*.png"))) == 6
    assert (tmp_path / "coast.gif").read_bytes()[:6] == b"GIF89a"  # a GIF, animated
    code, _, err = _run(capsys, "render", str(run_dir), "--ghost", "nowhere")
    assert code == 2 and "--ghost" in err


def test_contact_preset_option_with_overrides_on_top():
    from mecanum_mj.cli import _contact, build_parser
    from mecanum_mj.model.params import ContactParams

    parser = build_parser()
    for command in ("tour", "modes", "coast", "csv"):
        extra = ["push.csv"] if command == "csv" else []
        assert _contact(parser.parse_args([command, *extra])) == ContactParams()
        fast = _contact(parser.parse_args([command, *extra, "--contact-preset", "fast"]))
        assert fast == ContactParams.preset("fast")
        over = _contact(parser.parse_args([command, *extra, "--contact-preset", "fast",
                                           "--timestep", "0.001"]))
        assert over == ContactParams.preset("fast", timestep=0.001)


def test_modes_json_records_the_preset_and_the_energy(capsys):
    code, out, _ = _run(capsys, "modes", "--mode", "north", "--duration", "0.2", "--json")
    assert code == 0
    (record,) = json.loads(out)
    assert record["contact_diagnostics"]["timestep_s"] == 0.002  # the fast preset
    books = record["energy"]["contact"]
    # 0.2 s from rest: the contacts' stored elastic energy still moves the fraction (-1.2 %)
    assert books["motor_work_J"] > 0 and abs(books["dissipated_fraction"]) < 0.1
    assert abs(books["residual_J"]) < 1e-3 * books["motor_work_J"]


def test_table_has_the_contact_dissipation_column(capsys):
    code, out, _ = _run(capsys, "modes", "--mode", "north", "--duration", "0.2")
    assert code == 0
    header = out.splitlines()[next(i for i, line in enumerate(out.splitlines())
                                   if line.startswith("scenario"))]
    assert header.rstrip().endswith("diss %")
@pytest.mark.parametrize("command", [["tour"], ["modes"], ["coast"], ["csv", "x.csv"]])
def test_every_comparison_command_offers_the_live_view(command):
    from mecanum_mj.cli import build_parser

    args = build_parser().parse_args(command)
    assert (args.live, args.live_host, args.live_port, args.live_speed) == (
        False, "127.0.0.1", 8765, 1.0)
    args = build_parser().parse_args([*command, "--live", "--live-port", "9000",
                                      "--live-speed", "4"])
    assert (args.live, args.live_port, args.live_speed) == (True, 9000, 4.0)


def test_live_coast_prints_the_app_link_and_writes_the_mcap(capsys, tmp_path):
    out = tmp_path / "live"
    code = main(["coast", "--duration", "0.2", "--timestep", "0.002", "--live",
                 "--live-port", "0", "--live-speed", "20", "--out", str(out)])
    assert code == 0
    err = capsys.readouterr().err
    assert "https://app.foxglove.dev?ds=foxglove-websocket&ds.url=ws%3A%2F%2F127.0.0.1" in err
    assert (out / "run.mcap").read_bytes()[:8] == b"\x89MCAP0\r\n"  # an MCAP, version 0
