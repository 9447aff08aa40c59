"""One look: each model has one colour in the plots, the MCAP scene and the video."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import trimesh
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap.reader import make_reader

from analytic.core.params import VehicleParams
from mecanum_mj import style
from mecanum_mj.log import McapRunWriter, ModelState
from mecanum_mj.model import names
from mecanum_mj.model.params import ContactParams
from mecanum_mj.model.spec import build_spec
from mecanum_mj.render.scene import add_ghost


def test_known_models_keep_their_colour_and_others_cycle() -> None:
    colors = style.model_colors(["contact", "custom_a", "corrected_rollers", "custom_b"])
    assert colors["contact"] == style.MODEL_COLORS["contact"]
    assert colors["corrected_rollers"] == style.MODEL_COLORS["corrected_rollers"]
    assert colors["custom_a"] == style.FALLBACK_COLORS[0]
    assert colors["custom_b"] == style.FALLBACK_COLORS[1]
    many = style.model_colors(f"form_{k}" for k in range(len(style.FALLBACK_COLORS) + 1))
    assert many[f"form_{len(style.FALLBACK_COLORS)}"] == style.FALLBACK_COLORS[0]
    assert len(set(style.MODEL_COLORS.values())) == len(style.MODEL_COLORS)


def test_style_imports_no_model_building_code() -> None:
    tree = ast.parse(Path(style.__file__).read_text())
    imported = {alias.name.split(".")[0] for node in ast.walk(tree)
                if isinstance(node, ast.Import) for alias in node.names}
    imported |= {(node.module or "").split(".")[0] for node in ast.walk(tree)
                 if isinstance(node, ast.ImportFrom)}
    assert imported <= {"__future__", "collections", "dataclasses"}


def test_mcap_ghosts_and_video_ghost_take_the_model_colour(tmp_path: Path) -> None:
    params = VehicleParams()
    models = ("contact", "lin_shih", "my_form")
    path = str(tmp_path / "run.mcap")
    state = ModelState(q=(0, 0, 0), qdot=(0, 0, 0), phi=(0,) * 4, phidot=(0,) * 4, tau=(0,) * 4)
    with McapRunWriter(path, models=models, params=params,
                       meshes={"chassis": trimesh.creation.box(extents=(0.4, 0.6, 0.08))}) as w:
        w.write_step(0.0, dict.fromkeys(models, state))
    with open(path, "rb") as fh:
        (scene,) = [m for _, ch, m in make_reader(fh).iter_messages() if ch.topic == "/scene"]
    colors = style.model_colors(models)
    ghosts = [e for e in SceneUpdate.FromString(scene.data).entities
              if e.frame_id.split("/")[0] != "contact"]
    # Every model other than the reference is drawn as a ghost, none left out.
    assert {e.frame_id.split("/")[0] for e in ghosts} == {"lin_shih", "my_form"}
    for entity in ghosts:
        color = entity.triangles[0].color
        np.testing.assert_allclose((color.r, color.g, color.b, color.a),
                                   (*colors[entity.frame_id.split("/")[0]], style.GHOST_ALPHA))
    contact = ContactParams()
    spec = add_ghost(build_spec(params, contact), params, contact, form="lin_shih")
    compiled = spec.compile()
    np.testing.assert_allclose(compiled.material(names.GHOST_MATERIAL).rgba,
                               style.ghost_rgba("lin_shih"), atol=1e-7)
