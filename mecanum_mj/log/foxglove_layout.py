"""The Foxglove layout shipped with the package, built with ``foxglove.layouts``.

One view of a comparison run (the tour's in particular): a 3D panel that follows the
contact model's chassis with every other model drawn as a ghost, the tracking camera's
image, plots of the pose errors and the wheel torques, and a State Transitions panel of the
scenario's phase (the tour's leg). Series take each model's colour from
:mod:`mecanum_mj.style`. ``foxglove_layout.json`` beside this module is
:func:`layout_json` of the default models; ``tools/build_layout.py`` regenerates it and
``--check`` compares.

Import it in the Foxglove app: Layouts (top bar) -> Import from file.
"""

from __future__ import annotations

import json
import pathlib
from collections.abc import Sequence

from foxglove import layouts as fl

from analytic.core.params import WHEEL_NAMES
from mecanum_mj import style
from mecanum_mj.log.frames import CHASSIS, WORLD_FRAME
from mecanum_mj.log.writer import ENERGY_TOPIC, PHASE_TOPIC

LAYOUT_FILE = pathlib.Path(__file__).with_name("foxglove_layout.json")
"""The shipped layout (``mecanum_mj/log/foxglove_layout.json``)."""
DEFAULT_MODELS = ("contact", "lin_shih", "corrected", "corrected_rollers", "roller_memory",
                  "finite_rollers")
"""The contact model and the models compared with it by default (``mecanum_mj.comparison``)."""
ENERGY_SERIES = (("motor_work", "motor work"), ("kinetic_energy_change", "kinetic energy"),
                 ("contact_normal", "contact normal"),
                 ("contact_tangential", "contact tangential"))
"""The fields of :data:`ENERGY_TOPIC` plotted, with their labels."""
IMAGE_TOPIC = "/camera/track"
"""The tracking camera's image topic (``mecanum_mj.render``, camera ``track``)."""
TORQUE_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd")
"""Colours of wheels 1..4 in torque plots (not models, so not from the model palette)."""


def _hex(rgb: Sequence[float]) -> str:
    return "#" + "".join(f"{round(255 * c):02x}" for c in rgb)


def topics(models: Sequence[str] = DEFAULT_MODELS) -> set[str]:
    """Every topic :func:`build_layout` reads (message paths cut at the first field)."""
    out = set()
    for path in _paths(models):
        out.add(path.split(".", 1)[0])
    return out | {"/tf", "/scene", IMAGE_TOPIC, *(f"/{m}/pose" for m in models)}


def _paths(models: Sequence[str]) -> list[str]:
    errors = [f"/errors.{m}_{e}" for m in models[1:] for e in ("dpos", "dtheta")]
    torques = [f"/torques.tau_{w}" for w in WHEEL_NAMES]
    energy = [f"{ENERGY_TOPIC}.{field}" for field, _ in ENERGY_SERIES]
    return [*errors, *torques, *energy, f"{PHASE_TOPIC}.name"]


def build_layout(models: Sequence[str] = DEFAULT_MODELS) -> fl.Layout:
    """The layout for a run of ``models`` (the first the reference)."""
    colors = {m: _hex(c) for m, c in style.model_colors(models).items()}
    reference = models[0]
    three_d = fl.ThreeDeePanel(title="vehicle", config=fl.ThreeDeeConfig(
        follow_tf=f"{reference}/{CHASSIS}", follow_mode="follow-position",
        fixed_frame=WORLD_FRAME,
        topics={"/scene": fl.BaseRendererSceneUpdateTopicSettings(visible=True),
                **{f"/{m}/pose": fl.BaseRendererPoseTopicSettings(
                    visible=False, color=colors[m]) for m in models}},
        camera_state=fl.ThreeDeeCameraState(distance=2.5, phi=55.0, theta_offset=45.0,
                                            perspective=True)))
    image = fl.ImagePanel(title="tracking camera", config=fl.ImageConfig(
        image_mode=fl.ImageModeConfig(image_topic=IMAGE_TOPIC,
                                      calibration_topic=f"{IMAGE_TOPIC}/calibration")))
    dpos = fl.PlotPanel(title="position error against the contact model [m]",
                        config=fl.PlotConfig(legend_display="top", paths=[
                            fl.PlotSeries(value=f"/errors.{m}_dpos", label=m, color=colors[m])
                            for m in models[1:]]))
    dtheta = fl.PlotPanel(title="heading error against the contact model [rad]",
                          config=fl.PlotConfig(legend_display="top", paths=[
                              fl.PlotSeries(value=f"/errors.{m}_dtheta", label=m,
                                            color=colors[m]) for m in models[1:]]))
    torques = fl.PlotPanel(title="wheel torques [N m]", config=fl.PlotConfig(
        legend_display="top", paths=[
            fl.PlotSeries(value=f"/torques.tau_{w}", label=w, color=c)
            for w, c in zip(WHEEL_NAMES, TORQUE_COLORS, strict=True)]))
    energy = fl.PlotPanel(title="contact model's energy since t = 0 [J]", config=fl.PlotConfig(
        legend_display="top", paths=[
            fl.PlotSeries(value=f"{ENERGY_TOPIC}.{field}", label=label, color=c)
            for (field, label), c in zip(ENERGY_SERIES, TORQUE_COLORS, strict=True)]))
    phase = fl.StateTransitionsPanel(title="tour leg", config=fl.StateTransitionsConfig(
        paths=[fl.StateTransitionsSeries(value=f"{PHASE_TOPIC}.name", label="leg")]))
    left = fl.SplitContainer(direction="column", items=[
        fl.SplitItem(proportion=0.65, content=three_d),
        fl.SplitItem(proportion=0.35, content=image)])
    right = fl.SplitContainer(direction="column", items=[
        fl.SplitItem(proportion=0.1, content=phase),
        fl.SplitItem(proportion=0.24, content=dpos),
        fl.SplitItem(proportion=0.22, content=dtheta),
        fl.SplitItem(proportion=0.22, content=torques),
        fl.SplitItem(proportion=0.22, content=energy)])
    return fl.Layout(content=fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=0.55, content=left),
        fl.SplitItem(proportion=0.45, content=right)]))


def layout_json(models: Sequence[str] = DEFAULT_MODELS) -> str:
    """:func:`build_layout` as the JSON text the app imports (indented, ends with a
    newline)."""
    return json.dumps(json.loads(build_layout(models).to_json()), indent=1) + "\n"


__all__ = ["DEFAULT_MODELS", "IMAGE_TOPIC", "LAYOUT_FILE", "build_layout", "layout_json",
           "topics"]
