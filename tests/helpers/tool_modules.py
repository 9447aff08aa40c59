"""The scripts of ``tools/`` imported as modules by the tests (``tools/`` is not a package)."""

from __future__ import annotations

import importlib.util
import pathlib
import sys
import types

TOOLS = pathlib.Path(__file__).resolve().parents[2] / "tools"
"""The folder of the tools."""


def load_tool(name: str) -> types.ModuleType:
    """Import ``tools/<name>.py`` as the module ``name`` (registered in ``sys.modules``, so
    its dataclasses and enums can look their module up)."""
    spec = importlib.util.spec_from_file_location(name, TOOLS / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module
