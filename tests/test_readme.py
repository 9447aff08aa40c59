"""The code the README and ``docs/`` show works as printed: every python block runs, and every
shell command is one its program accepts (the named files exist, the options parse)."""

from __future__ import annotations

import contextlib
import dataclasses
import io
import os
import re
import shlex
import subprocess
import sys
import tomllib
from collections.abc import Callable, Sequence
from importlib.metadata import entry_points
from pathlib import Path

import pytest
from tool_modules import load_tool

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
PAGES = (README, *sorted((ROOT / "docs").glob("*.md")))
"""The pages whose code blocks are checked: the README and every file of docs/."""

SHELL = ("sh", "bash", "shell")
"""Info strings of the blocks whose lines are shell commands."""
NOT_RUN = ("text", "toml", "json")
"""Info strings of the blocks shown only (equations, schemas, file examples)."""


@dataclasses.dataclass(frozen=True)
class Block:
    """One fenced code block of a page.

    Attributes:
      page: The Markdown file.
      line: Line of the opening fence (1-based).
      language: The fence's info string (``python``, ``sh``, ...; "" when it has none).
      section: The last ``##`` heading above the block ("" before the first).
      code: The block's text, without the fences.
    """

    page: Path
    line: int
    language: str
    section: str
    code: str

    @property
    def name(self) -> str:
        """``<page>:<line>``, relative to the repository root."""
        return f"{self.page.relative_to(ROOT)}:{self.line}"


def _blocks(page: Path) -> list[Block]:
    """The fenced code blocks of ``page``, in order."""
    blocks: list[Block] = []
    section = ""
    lines = page.read_text().split("\n")
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("## "):
            section = line[3:].strip()
        if line.startswith("```"):
            start, body = i, []
            i += 1
            while not lines[i].startswith("```"):
                body.append(lines[i])
                i += 1
            blocks.append(Block(page, start + 1, line[3:].strip(), section,
                                "\n".join(body) + "\n"))
        i += 1
    return blocks


BLOCKS = [block for page in PAGES for block in _blocks(page)]
PYTHON = [block for block in BLOCKS if block.language == "python"]
COMMANDS = [(block, words) for block in BLOCKS if block.language in SHELL
            for line in block.code.splitlines()
            for words in [shlex.split(line, comments=True)] if words]


def _api_example() -> Block:
    """The python block of the README's "Python API" section."""
    found = [b for b in PYTHON if b.page == README and b.section == "Python API"]
    assert len(found) == 1, "the README's Python API section has no single python block"
    return found[0]


def test_every_block_names_its_language() -> None:
    # A block without a known info string would be neither run nor checked.
    unknown = [b.name for b in BLOCKS if b.language not in ("python", *SHELL, *NOT_RUN)]
    assert not unknown, f"code blocks of no known language: {unknown}"


def test_the_api_example_is_found() -> None:
    assert "mm.compare(" in _api_example().code


@pytest.mark.parametrize("block", PYTHON, ids=[b.name for b in PYTHON])
def test_python_block_runs(block: Block, tmp_path: Path) -> None:
    script = tmp_path / "example.py"
    script.write_text(block.code)
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, str(script)], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=600, check=False)
    assert proc.returncode == 0, proc.stderr
    if block == _api_example():
        assert "corrected_rollers: headline error" in proc.stdout
        assert (tmp_path / "north_east.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"  # a PNG


def _commands(words: list[str]) -> list[list[str]]:
    """A shell line split at ``&&`` into its commands."""
    out: list[list[str]] = [[]]
    for word in words:
        if word == "&&":
            out.append([])
        else:
            out[-1].append(word)
    return [c for c in out if c]


def _help_of(main: Callable[[list[str]], object], args: list[str]) -> str:
    """The help that ``main(args + ["--help"])`` prints. argparse converts and checks every
    argument before ``--help`` (choices, types, the subcommand) and exits 0 on it, so a
    misspelt value fails here; an unknown option is caught by the caller against the help."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), \
            pytest.raises(SystemExit) as exit_:
        main([*args, "--help"])
    assert exit_.value.code == 0, f"{shlex.join(args)}: {err.getvalue().strip()}"
    return out.getvalue()


def _check_options(args: Sequence[str], help_text: str) -> None:
    """Every ``--option`` of ``args`` is one that ``help_text`` lists."""
    for arg in args:
        if arg.startswith("--"):
            option = arg.split("=", 1)[0]
            assert re.search(rf"(?<![\w-]){re.escape(option)}(?![\w-])", help_text), \
                f"{option} is not an option of: {shlex.join(args)}"


def _check_mecanum_mj(args: list[str]) -> None:
    (script,) = entry_points(group="console_scripts", name="mecanum-mj")
    _check_options(args, _help_of(script.load(), args))


def _check_tool(args: list[str]) -> None:
    path = ROOT / args[0]
    assert path.parent == ROOT / "tools" and path.is_file(), f"no tool {args[0]}"
    _check_options(args[1:], _help_of(load_tool(path.stem).main, args[1:]))


def _check_pip(args: list[str]) -> None:
    assert args[0] == "install", args
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"][
        "optional-dependencies"]
    words = iter(args[1:])
    for word in words:
        if word == "-c":
            assert (ROOT / next(words)).is_file()
        elif word == "-e":
            spec = re.fullmatch(r"\.(?:\[([\w,]+)\])?", next(words))
            assert spec is not None, args
            assert set((spec.group(1) or "").split(",")) - {""} <= set(extras), args
        else:
            assert word == "-q", f"pip option with no check: {word}"


def _check_python(args: list[str]) -> None:
    if args[0].startswith("tools/"):
        _check_tool(args)
    elif args[:2] == ["-m", "pytest"]:
        assert all((ROOT / a).exists() for a in args[2:] if not a.startswith("-")), args
    else:
        pytest.fail(f"python command with no check: {shlex.join(args)}")


def _check_venv_tool(name: str) -> None:
    assert (Path(sys.executable).parent / name).is_file(), f"{name} is not installed"


def _check(command: list[str]) -> None:
    """Check one command of a shell block (see the module docstring)."""
    program, args = command[0], command[1:]
    if program == "python3.11":
        assert args[:2] == ["-m", "venv"] and len(args) == 3, command
    elif program == ".venv/bin/pip":
        _check_pip(args)
    elif program == ".venv/bin/python":
        _check_python(args)
    elif program == ".venv/bin/mecanum-mj":
        _check_mecanum_mj(args)
    elif program in (".venv/bin/ruff", ".venv/bin/mypy"):
        _check_venv_tool(Path(program).name)
    else:
        pytest.fail(f"a shell command with no check: {shlex.join(command)}")


@pytest.mark.parametrize(("block", "words"), COMMANDS,
                         ids=[f"{b.name}:{shlex.join(w)[:60]}" for b, w in COMMANDS])
def test_shell_command_is_accepted(block: Block, words: list[str]) -> None:
    for command in _commands(words):
        _check(command)
