"""Outputs of small runs pinned by golden values: the package's layout may change, its
results may not.

Each case of ``tools/golden.py`` runs the command line in a subprocess into a temporary
folder and reads the file a user would read (``summary.json`` of a comparison,
``results.csv`` of a sweep): its structure (keys, list lengths, every value that is not a
float) must be the fixture's exactly, and each named number must be within its tolerance,
stated in ``tools/golden.py`` from what it measures (``RTOL``: rounding for the reduced
models, a fraction of the timestep-convergence error for the contact model; a floor from the
run's scale where a number is zero by symmetry). A failure names every number that moved,
from what to what and by how much against its tolerance. A deliberate change of behaviour
(new physics, new defaults) regenerates the fixture with ``tools/golden.py --write``,
committed with its reason.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from tool_modules import load_tool

golden = load_tool("golden")
FIXTURE = golden.load_fixture()


def test_the_fixture_has_every_case_and_its_versions() -> None:
    assert set(FIXTURE["cases"]) == set(golden.CASES)  # else: tools/golden.py --write
    for name, case in FIXTURE["cases"].items():
        assert {"mujoco", "numpy", "scipy", "python", "platform"} <= set(case["versions"])
        assert case["command"] == " ".join(golden.command(golden.CASES[name]))
        assert len(case["values"]) >= 16, name  # the numbers a user reads, not a token few


@pytest.mark.parametrize("case", sorted(golden.CASES))
def test_pinned_output(tmp_path: Path, case: str) -> None:
    seen = golden.run_case(golden.CASES[case], tmp_path)
    problems = golden.check(FIXTURE["cases"][case], seen)
    made = FIXTURE["cases"][case]["versions"]
    assert not problems, (f"{case}: {len(problems)} differences from the fixture (made with "
                          f"{made}; now {golden.versions()}):\n"
                          + "\n".join(problems))


def _case_with(values: dict[str, float]) -> dict[str, object]:
    return {"structure": ["/a: float"], "values": {
        name: {"value": v, "model": "contact", "unit": "m", "scale": 0.3}
        for name, v in values.items()}}


def test_a_moved_number_is_named_with_its_change_against_its_tolerance() -> None:
    expected = _case_with({"contact.final_y": 0.3, "contact.final_x": 0.0})
    tol = golden.RTOL[golden.Model.CONTACT] * 0.3  # the scale floors the zero's tolerance
    within = golden.Observed(("/a: float",), {
        "contact.final_y": golden.Golden(0.3 + 0.9 * tol, golden.Model.CONTACT,
                                         golden.Unit.LENGTH, 0.3),
        "contact.final_x": golden.Golden(-0.9 * tol, golden.Model.CONTACT,
                                         golden.Unit.LENGTH, 0.3)})
    assert golden.check(expected, within) == []
    moved = golden.Observed(("/a: float", "/b: float"), {
        "contact.final_y": golden.Golden(0.3 + 2 * tol, golden.Model.CONTACT,
                                         golden.Unit.LENGTH, 0.3),
        "contact.final_x": golden.Golden(0.0, golden.Model.CONTACT, golden.Unit.LENGTH, 0.3)})
    problems = golden.check(expected, moved)
    assert len(problems) == 2
    assert problems[0] == "structure: new '/b: float'"
    assert problems[1].startswith("contact.final_y moved from 0.3 to 0.30000")
    assert "2.00x its tolerance 3.00e-07" in problems[1]
