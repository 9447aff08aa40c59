"""The fidelity tool that produces the preset and energy tables of docs/contact_model.md runs
and books what it says: errors, halving change, difference from reference, dissipation, cost."""

from __future__ import annotations

import math
import pathlib

from contact_presets import FAST
from tool_modules import load_tool

from analytic import VehicleParams


def _tool():
    return load_tool("fidelity")


def test_fidelity_rows_and_tables() -> None:
    tool = _tool()
    slow = FAST.replace(timestep=0.001)
    (row,) = tool.measure(VehicleParams(), FAST, 0.5, t_end=0.3, modes=["rotate_ccw"],
                          reference=slow)
    assert row.rotation and row.speed > 0 and row.motor_work > 0
    assert abs(row.halving) < 1.0 and abs(row.vs_reference) < 1.0  # percent
    assert abs(row.residual) < 0.1 and math.isfinite(row.normal + row.tangential)
    assert row.step_us > 0
    table = tool.format_table([row], 0.5)
    assert "| rotate_ccw |" in table and "halving dt %" in table and "contact normal %" in table
    assert "x real time" in tool.format_cost([row], FAST.solver.timestep)


def test_sweep_spread_groups_by_mode_and_torque(tmp_path: pathlib.Path) -> None:
    tool = _tool()
    header = ("point_id,index,status,error,scenario.mode,scenario.torque,"
              "corrected_rollers.final_velocity_error_rel,"
              "corrected_rollers.final_yaw_rate_error_rel\n")
    rows = ["a,0,ok,,north,0.5,0.010,0.0\n", "b,1,ok,,north,0.5,0.013,0.0\n",
            "c,2,ok,,rotate_ccw,0.5,0.0,0.020\n", "d,3,failed,x,north,0.5,,\n"]
    (tmp_path / "results.csv").write_text(header + "".join(rows))
    text = tool.sweep_spread(str(tmp_path))
    assert "| north | 0.5 | 2 | 1.00 | 1.30 | 0.30 |" in text
    assert "| rotate_ccw | 0.5 | 1 | 2.00 | 2.00 | 0.00 |" in text
