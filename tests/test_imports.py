"""How the packages import and what they export.

- Importing the package leaves MuJoCo's warning handler to the application: the package
  routes warnings only while its own runs step (``tests/mecanum_mj/render/test_gl.py``
  checks the GL side).
- The module graph, parsed from the sources (every import, under ``TYPE_CHECKING`` and
  inside functions included), has no cycle; ``analytic`` imports nothing of ``mecanum_mj``;
  within ``analytic`` the layers core <- reduced <- finite_rollers <- (modes, tracking)
  import only downward, and so do the parts of ``mecanum_mj``, from the MuJoCo model up to
  the command line.
- Each public name has one home: ``mecanum_mj`` re-exports nothing of ``analytic``, and no
  two packages side by side export the same object.
"""

from __future__ import annotations

import ast
import graphlib
import importlib
import itertools
import os
import subprocess
import sys
import types
from collections.abc import Mapping, Sequence
from pathlib import Path

import pytest

# A model with one free body and a tiny timestep; a NaN in its state makes MuJoCo warn.
_WARN = """
import mujoco, numpy as np
m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><body><freejoint/>'
                                   '<geom size=".1"/></body></worldbody></mujoco>')
d = mujoco.MjData(m)
d.qpos[0] = np.nan
mujoco.mj_step(m, d)
"""


def _run(code: str) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          timeout=120, check=False, cwd="/")


def test_unrelated_model_warnings_still_print_after_import() -> None:
    plain = _run(_WARN)
    after = _run("import mecanum_mj, mecanum_mj.sim\n" + _WARN)
    assert "WARNING" in plain.stderr  # MuJoCo's own handler prints to stderr
    assert after.stderr == plain.stderr


def test_our_runs_restore_the_previous_handler() -> None:
    code = (
        "import mujoco\n"
        "seen = []\n"
        "mujoco.set_mju_user_warning(seen.append)\n"
        "import mecanum_mj\n"
        "from analytic import TorqueProfile, VehicleParams\n"
        "mecanum_mj.simulate_contact(VehicleParams(), None, TorqueProfile.constant([0.0] * 4),"
        " 0.02)\n"
        + _WARN.replace("import mujoco, numpy as np", "import numpy as np")
        + "assert seen, 'the application handler got no warning'\n"
    )
    proc = _run(code)
    assert proc.returncode == 0, proc.stderr


# --- The module graph -------------------------------------------------------------------

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("analytic", "mecanum_mj")

ANALYTIC_LAYERS = {
    "analytic.core": 0,
    "analytic.reduced": 1,
    "analytic.finite_rollers": 2,
    "analytic.modes": 3,
    "analytic.tracking": 3,
    "analytic.fit": 4,
}
"""Layer of each part of ``analytic``: a module imports only from its own layer or lower
ones. The ``analytic`` namespace itself sits above every layer."""

MECANUM_MJ_LAYERS = {
    "mecanum_mj.lifecycle": 0, "mecanum_mj.files": 0, "mecanum_mj.style": 0,
    "mecanum_mj.model": 1,
    "mecanum_mj.scenarios": 2, "mecanum_mj.provenance": 2,
    "mecanum_mj.sim": 3, "mecanum_mj.records": 3,
    "mecanum_mj.comparison": 4, "mecanum_mj.log": 4, "mecanum_mj.plots": 4,
    "mecanum_mj.render": 5,
    "mecanum_mj.outputs": 6,
    "mecanum_mj.tracking": 7, "mecanum_mj.fit": 7,
    "mecanum_mj.sweep": 8,
    "mecanum_mj.cli": 9,
}
"""Layer of each part of ``mecanum_mj``, the way data flows: the model, the runs of it and
their records, what compares and logs them, the outputs, tracking and sweeps built on all of
that, and the command line on top. The ``mecanum_mj`` namespace sits above every layer."""


def _module_files(root: Path, packages: Sequence[str]) -> dict[str, Path]:
    """Dotted module name -> source file of every module of ``packages`` under ``root``; a
    package is its ``__init__.py``."""
    modules = {}
    for package in packages:
        for path in sorted((root / package).rglob("*.py")):
            rel = path.relative_to(root).with_suffix("")
            parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
            modules[".".join(parts)] = path
    return modules


def _parents(name: str) -> set[str]:
    """The packages above module ``name``: ``a.b.c`` -> {``a``, ``a.b``}."""
    parts = name.split(".")
    return {".".join(parts[:i]) for i in range(1, len(parts))}


def _imported(name: str, path: Path, modules: Mapping[str, Path]) -> set[str]:
    """The modules of ``modules`` that module ``name`` imports anywhere in its source.

    Every ``import`` and ``from ... import`` counts: at module level, inside functions and
    under ``if TYPE_CHECKING:``. ``from B import x`` imports ``B.x`` when that is a module,
    else ``B``. Importing a module also runs the ``__init__`` of every package above it, so
    those count too, except the packages that hold ``name`` itself: ``name`` is only ever
    imported through them, and a package's ``__init__`` importing its own submodules (which
    import their siblings) is how a package states its API, not a cycle.
    """
    tree = ast.parse(path.read_text(), filename=str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            targets = [f"{source}.{alias.name}" if f"{source}.{alias.name}" in modules
                       else source for alias in node.names]
        else:
            continue
        for target in targets:
            if target.split(".")[0] not in PACKAGES:
                continue
            assert target in modules, f"{name} imports {target}, which is no module of the tree"
            found |= {target} | (_parents(target) - _parents(name))
    found.discard(name)
    return found


def _import_graph(root: Path = ROOT,
                  packages: Sequence[str] = PACKAGES) -> dict[str, set[str]]:
    """Module -> the modules it imports, over every module of ``packages``."""
    modules = _module_files(root, packages)
    return {name: _imported(name, path, modules) for name, path in modules.items()}


def _cycle(graph: Mapping[str, set[str]]) -> list[str] | None:
    """One import cycle of ``graph`` as a path ``[a, b, ..., a]``, or None."""
    try:
        graphlib.TopologicalSorter(graph).prepare()
    except graphlib.CycleError as error:
        return list(error.args[1])
    return None


def _layer(name: str) -> int:
    """Layer of an ``analytic`` module (:data:`ANALYTIC_LAYERS`)."""
    if name == "analytic":
        return max(ANALYTIC_LAYERS.values()) + 1
    part = next(p for p in ANALYTIC_LAYERS if name == p or name.startswith(p + "."))
    return ANALYTIC_LAYERS[part]


def _mecanum_mj_layer(name: str) -> int:
    """Layer of a ``mecanum_mj`` module (:data:`MECANUM_MJ_LAYERS`)."""
    if name == "mecanum_mj":
        return max(MECANUM_MJ_LAYERS.values()) + 1
    part = next(p for p in MECANUM_MJ_LAYERS if name == p or name.startswith(p + "."))
    return MECANUM_MJ_LAYERS[part]


@pytest.fixture(scope="module")
def graph() -> dict[str, set[str]]:
    return _import_graph()


def test_the_parser_sees_every_kind_of_import(tmp_path: Path) -> None:
    # A tree whose only cycle goes through a TYPE_CHECKING import and a function-local one:
    # the graph must hold both edges and report the cycle.
    pkg = tmp_path / "analytic"
    (pkg / "core").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from analytic.core.a import A\n")
    (pkg / "core" / "__init__.py").write_text("from analytic.core.a import A\n")
    (pkg / "core" / "a.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from analytic.core.b import B\n"
        "class A: ...\n")
    (pkg / "core" / "b.py").write_text("def f():\n    from analytic.core import a\n    return a\n")
    (tmp_path / "mecanum_mj").mkdir()
    (tmp_path / "mecanum_mj" / "__init__.py").write_text("from . import x\n")
    (tmp_path / "mecanum_mj" / "x.py").write_text("import analytic.core.b\n")
    g = _import_graph(tmp_path)
    assert g == {
        "analytic": {"analytic.core", "analytic.core.a"},
        "analytic.core": {"analytic.core.a"},
        "analytic.core.a": {"analytic.core.b"},
        "analytic.core.b": {"analytic.core.a"},
        "mecanum_mj": {"mecanum_mj.x"},
        "mecanum_mj.x": {"analytic", "analytic.core", "analytic.core.b"},
    }
    cycle = _cycle(g)
    assert cycle is not None and set(cycle) == {"analytic.core.a", "analytic.core.b"}


def test_the_graph_covers_both_packages(graph: dict[str, set[str]]) -> None:
    # Every layer of analytic and the main packages of mecanum_mj are there, with imports.
    for name in (*ANALYTIC_LAYERS, "analytic", "mecanum_mj", "mecanum_mj.model",
                 "mecanum_mj.sim", "mecanum_mj.comparison", "mecanum_mj.tracking"):
        assert name in graph
    assert graph["mecanum_mj.sim.run"] >= {"mecanum_mj.model.params", "analytic.core.profiles"}


def test_no_import_cycle(graph: dict[str, set[str]]) -> None:
    cycle = _cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


def test_analytic_imports_nothing_from_mecanum_mj(graph: dict[str, set[str]]) -> None:
    upward = sorted(f"{a} -> {b}" for a, targets in graph.items() if a.startswith("analytic")
                    for b in targets if b.split(".")[0] == "mecanum_mj")
    assert not upward, upward


def test_analytic_layers_import_only_downward(graph: dict[str, set[str]]) -> None:
    analytic = [a for a in graph if a.split(".")[0] == "analytic"]
    assert len(analytic) > len(ANALYTIC_LAYERS)
    upward = sorted(f"{a} -> {b}" for a in analytic for b in graph[a]
                    if b.split(".")[0] == "analytic" and _layer(b) > _layer(a))
    assert not upward, upward


def test_mecanum_mj_layers_import_only_downward(graph: dict[str, set[str]]) -> None:
    modules = [a for a in graph if a.split(".")[0] == "mecanum_mj"]
    # every module belongs to a listed part (a new part must be placed in the order)
    assert {_mecanum_mj_layer(a) for a in modules} == {*MECANUM_MJ_LAYERS.values(), 10}
    upward = sorted(f"{a} -> {b}" for a in modules for b in graph[a]
                    if b.split(".")[0] == "mecanum_mj"
                    and _mecanum_mj_layer(b) > _mecanum_mj_layer(a))
    assert not upward, upward


def test_no_module_imports_its_top_level_namespace(graph: dict[str, set[str]]) -> None:
    # The top-level namespaces are the user's API, never a building block of the packages.
    upward = sorted(f"{a} -> {a.split('.')[0]}" for a, targets in graph.items()
                    if a not in PACKAGES and a.split(".")[0] in targets)
    assert not upward, upward


# --- The public API ---------------------------------------------------------------------


def _exports(name: str) -> dict[str, object]:
    """Exported name -> object of package ``name``'s ``__all__``."""
    module = importlib.import_module(name)
    return {export: getattr(module, export) for export in module.__all__}


def _home(obj: object) -> str:
    """The module that defines ``obj`` (a class, function or enum); "" for a constant."""
    module = getattr(obj, "__module__", "")
    return module if isinstance(obj, (type, types.FunctionType)) else ""


def _export_lists() -> dict[str, dict[str, object]]:
    """Every package of the tree with an ``__all__``, and its exports."""
    lists = {}
    for name, path in _module_files(ROOT, PACKAGES).items():
        if path.name == "__init__.py" and "__all__" in path.read_text():
            lists[name] = _exports(name)
    return lists


def test_top_level_exports_resolve_and_are_sorted() -> None:
    for package in PACKAGES:
        module = importlib.import_module(package)
        assert module.__all__, package
        assert sorted(module.__all__, key=lambda n: (not n.isupper(), n)) == module.__all__
        assert set(module.__all__) == {n for n in vars(module) if not n.startswith("_")
                                       and not isinstance(vars(module)[n], types.ModuleType)}


def test_mecanum_mj_reexports_nothing_of_analytic() -> None:
    ours, theirs = _exports("mecanum_mj"), _exports("analytic")
    assert not set(ours) & set(theirs)
    borrowed = sorted(n for n, obj in ours.items() if _home(obj).split(".")[0] == "analytic")
    assert not borrowed, borrowed


def test_each_name_has_one_home() -> None:
    # A package may re-export what the packages below it export (analytic.VehicleParams is
    # analytic.core.VehicleParams); two packages side by side exporting one object may not.
    exporters: dict[int, list[str]] = {}
    lists = _export_lists()
    assert {"analytic", "analytic.core", "analytic.reduced", "mecanum_mj.model"} <= set(lists)
    for package, exports in lists.items():
        for name, obj in exports.items():
            if _home(obj):
                exporters.setdefault(id(obj), []).append(f"{package}.{name}")
    shared = []
    for names in exporters.values():
        packages = [n.rpartition(".")[0] for n in names]
        for a, b in itertools.combinations(packages, 2):
            if not (a in _parents(b) or b in _parents(a)):
                shared.append((a, b, names))
    assert not shared, shared


def test_the_test_folders_do_not_stand_in_for_the_packages(tmp_path: Path) -> None:
    # The suite run through the ``pytest`` entry point, from another folder: the current
    # folder is then not on the import path, and a test folder on it (``tests/analytic``)
    # would be imported as a namespace package in place of the real ``analytic``.
    entry = Path(sys.executable).with_name("pytest")
    if not entry.exists():
        pytest.skip("no pytest entry point beside this interpreter")
    test = ROOT / "tests" / "analytic" / "core" / "test_errors.py"
    proc = subprocess.run([str(entry), "-q", "-p", "no:cacheprovider", str(test)],
                          cwd=tmp_path, capture_output=True, text=True, timeout=300,
                          check=False)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
