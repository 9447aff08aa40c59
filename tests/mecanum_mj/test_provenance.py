"""Every output names what produced it: package, commit, numerical libraries, platform and
the contact settings."""

from __future__ import annotations

import importlib.metadata
import json
from pathlib import Path

import mujoco
import numpy as np
import pytest
import scipy
from contact_presets import FAST

from analytic.core.params import VehicleParams
from mecanum_mj import scenarios
from mecanum_mj.comparison import Comparison, compare
from mecanum_mj.model.params import ContactParams, ContactPreset
from mecanum_mj.outputs import save_arrays
from mecanum_mj.provenance import (
    contact_provenance,
    git_commit,
    numerical_versions,
    provenance,
)


def test_versions_are_the_imported_libraries() -> None:
    record = provenance()
    assert record["versions"]["mujoco"] == mujoco.__version__
    assert record["versions"]["numpy"] == np.__version__
    assert record["versions"]["scipy"] == scipy.__version__
    assert record["versions"]["mecanum-mj"] == importlib.metadata.version("mecanum-mj")
    assert numerical_versions(record) == {p: record["versions"][p]
                                          for p in ("mecanum-mj", "mujoco", "numpy", "scipy")}
    assert record["python"] in record["platform"]


def test_git_commit_names_a_full_hash_or_nothing() -> None:
    commit = git_commit()
    if commit is not None:  # None only outside a checkout (an installed wheel)
        head = commit.removesuffix("-dirty")
        assert len(head) == 40 and all(c in "0123456789abcdef" for c in head)


@pytest.mark.parametrize("preset", list(ContactPreset))
def test_contact_names_the_preset_it_equals(preset: ContactPreset) -> None:
    record = contact_provenance(ContactParams.preset(preset))
    assert record["preset"] == preset.value
    assert record["settings"] == ContactParams.preset(preset).flat()


def test_contact_changed_from_a_preset_names_none() -> None:
    changed = ContactParams.preset("reference", damping=20.0)
    record = contact_provenance(changed)
    assert record["preset"] is None
    assert record["settings"]["damping"] == 20.0


@pytest.fixture(scope="module")
def comparison() -> Comparison:
    scenario = scenarios.mode_scenario("north", torque=0.5, duration=0.1)
    return compare(VehicleParams(n_rollers=10), FAST, scenario, models=["corrected"])


def test_summary_carries_provenance(comparison: Comparison) -> None:
    back = json.loads(json.dumps(comparison.summary()))
    assert back["provenance"]["versions"]["mujoco"] == mujoco.__version__
    assert back["provenance"]["contact"] == json.loads(json.dumps(contact_provenance(FAST)))


def test_run_arrays_carry_provenance(comparison: Comparison, tmp_path: Path) -> None:
    path = tmp_path / "run.npz"
    save_arrays(path, comparison)
    meta = json.loads(bytes(np.load(path)["meta"]).decode())
    assert meta["provenance"]["versions"]["numpy"] == np.__version__
    assert meta["provenance"]["contact"]["preset"] == "fast"


def test_mcap_contact_metadata_names_the_preset() -> None:
    from mecanum_mj.outputs import contact_metadata

    assert contact_metadata(FAST)["contact_preset"] == "fast"
    assert contact_metadata(FAST.replace(damping=20.0))["contact_preset"] == "none"
    assert contact_metadata(FAST)["contact_timestep"] == "0.002"
