"""The README's Python example runs as printed."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def _python_example() -> str:
    text = README.read_text()
    section = text.split("## Python API", 1)[1]
    match = re.search(r"```python\n(.*?)```", section, flags=re.S)
    assert match is not None, "the Python API section has no python block"
    return match.group(1)


def test_python_api_example_runs(tmp_path: Path) -> None:
    script = tmp_path / "example.py"
    script.write_text(_python_example())
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, str(script)], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=600, check=False)
    assert proc.returncode == 0, proc.stderr
    assert "corrected_rollers: headline error" in proc.stdout
    assert (tmp_path / "north_east.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"  # a PNG
